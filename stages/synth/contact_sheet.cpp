#include "synth/contact_sheet.h"

#include "synth/synthetic_scene.h"

#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <stdexcept>

namespace dirtflow::stages {

std::string ContactSheetOptions::validate() const {
  if (frames_per_floor < 1 || frames_per_floor > 16)
    return "contact sheet: frames_per_floor must be 1 .. 16";
  if (thumb_width < 64 || thumb_width > 1280)
    return "contact sheet: thumb_width must be 64 .. 1280 px";
  if (!groups.empty() && groups.size() != 5)
    return "contact sheet: groups needs 5 entries (one per floor) or none";
  return {};
}

void draw_label_outlines(cv::Mat& bgr, const SyntheticScene& scene, int frame_index,
                         const cv::Scalar& colour) {
  const Pose cw = scene.pose(frame_index).inverse();
  const CameraIntrinsics in = scene.intrinsics();
  const double sx = static_cast<double>(bgr.cols) / in.width,
               sy = static_cast<double>(bgr.rows) / in.height;
  for (const DirtLabel& l : scene.labels()) {
    std::vector<cv::Point> pts;
    bool ok = true;
    for (const auto& c : l.corners()) {
      const Eigen::Vector3d p = cw * c;
      if (p.z() < 0.1) {
        ok = false;
        break;
      }
      pts.emplace_back(cvRound((in.fx * p.x() / p.z() + in.cx) * sx * 16),
                       cvRound((in.fy * p.y() / p.z() + in.cy) * sy * 16));
    }
    if (ok)
      cv::polylines(bgr, std::vector<std::vector<cv::Point>>{pts}, true, colour, 1, cv::LINE_AA, 4);
  }
}

cv::Mat render_contact_sheet(const SynthParams& base, const ContactSheetOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw std::invalid_argument(e);
  const std::vector<DirtGroup> groups =
      options.groups.empty()
          ? std::vector<DirtGroup>{DirtGroup::kPaper2, DirtGroup::kFuzz, DirtGroup::kFood,
                                   DirtGroup::kStones, DirtGroup::kOffice}
          : options.groups;
  const int tw = options.thumb_width, th = tw * base.height / base.width;
  const int caption = 18, cols = options.frames_per_floor + (options.depth_thumbnail ? 1 : 0);
  cv::Mat sheet(5 * (th + caption), cols * tw, CV_8UC3, cv::Scalar(32, 32, 32));
  SyntheticFrame frame;
  SynthWorkspace ws;
  for (int row = 0; row < 5; ++row) {
    SynthParams p = base;
    p.floor = kAllFloorTypes[row];
    p.dirt = groups[row];
    const SyntheticScene scene(p);
    const int n = scene.frame_count();
    for (int c = 0; c < cols; ++c) {
      const bool depth = options.depth_thumbnail && c == options.frames_per_floor;
      // frames spread over the drive into the dirty area and the turn (10 % .. 60 %)
      const double f =
          depth ? 0.3
                : 0.1 + 0.5 * (options.frames_per_floor == 1
                                   ? 0.5
                                   : static_cast<double>(c) / (options.frames_per_floor - 1));
      const int k = std::clamp(static_cast<int>(f * (n - 1)), 0, n - 1);
      scene.render(k, frame, ws);
      cv::Mat thumb;
      if (depth) {
        cv::Mat d8;
        frame.depth.convertTo(d8, CV_8U, 255.0 / (p.max_range_m * kTumDepthScale));
        cv::applyColorMap(d8, thumb, cv::COLORMAP_TURBO);
        thumb.setTo(cv::Scalar(0, 0, 0), frame.depth == 0);
        cv::resize(thumb, thumb, cv::Size(tw, th), 0, 0, cv::INTER_NEAREST);
      } else {
        cv::resize(frame.cloud.colour, thumb, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
        if (options.outline_labels) draw_label_outlines(thumb, scene, k);
      }
      const cv::Rect cell(c * tw, row * (th + caption) + caption, tw, th);
      thumb.copyTo(sheet(cell));
      char text[160];
      std::snprintf(
          text, sizeof text, "%s %s #%d t=%.2fs%s", scene.scene_name().c_str(),
          depth ? "depth" : "", k, frame.timestamp,
          (!depth && c == 0) ? (" items=" + std::to_string(scene.labels().size())).c_str() : "");
      cv::putText(sheet, text, cv::Point(c * tw + 4, row * (th + caption) + 13),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
    }
  }
  return sheet;
}

}  // namespace dirtflow::stages
