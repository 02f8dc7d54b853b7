// Plugin `frame_debug_writer`: writes, for every n-th frame, one picture of what the detector saw
// and decided, so a person can see *why* a spot was (or was not) called dirt:
//
//   +------------------------------+------------------------------+----------------------+
//   | bird's-eye colour, labels    | D_s (dirt saliency) as a     | each map of          |
//   | (green), blobs (red), lines  | heat map, 0 ... 2 T_d        | `evidence` (optional)|
//   | removed (blue)               |                              | the same way         |
//   +------------------------------+------------------------------+----------------------+
//
// With `evidence` naming the evidence slots of a fused graph (e.g. saliency_evidence,
// colour_evidence), each is drawn beside D_s with its name, so a person sees which evidence
// called a spot.
//
// Slots read: birdseye, dirt_saliency, dirt_blobs; line_mask when a node writes it (drawn blue).
// Labels come from the scene (synthetic scenes, sequence folders with labels). The heat maps
// span 0 ... 2 T_d with the dirt_threshold node's T_d (the run value slots::kDirtThreshold), so
// they show what that node compared against.
//
// Parameters
//   folder          debug      sub-folder of the run's output folder
//   every           10         every n-th frame (frame index % every == 0)
//   evidence        []         further CV_32F evidence slots to draw, in the same units
//
// Graph node example (add it to any graph that has a threshold node):
//   - name: debug
//     plugin: frame_debug_writer
//     after: [threshold]
//     params: {every: 5}
#include <dirtflow/plugin.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "threshold/dirt_blobs.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

namespace fs = std::filesystem;

void draw_labels(cv::Mat& image, const stages::BirdseyeMapping& mapping,
                 const stages::DirtLabels& labels) {
  for (const stages::DirtLabel& label : labels) {
    std::vector<cv::Point> polygon;
    bool inside = false, finite = true;
    for (const Eigen::Vector3d& corner : label.corners()) {
      const Eigen::Vector2d px = mapping.world_to_pixel(corner);
      finite = finite && px.allFinite();  // NaN behind the camera in a projective view
      if (!finite) break;
      polygon.emplace_back(static_cast<int>(std::lround(px.x())),
                           static_cast<int>(std::lround(px.y())));
      inside |= px.x() >= 0 && px.y() >= 0 && px.x() < image.cols && px.y() < image.rows;
    }
    if (!finite || !inside) continue;
    cv::polylines(image, polygon, true, cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
    cv::putText(image, label.text, polygon[2] + cv::Point(3, 0), cv::FONT_HERSHEY_PLAIN, 0.8,
                cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
  }
}

// A CV_32F map as a heat map 0 ... 2 T_d, black off the floor, the T_d contour in white.
cv::Mat heat_map(const cv::Mat& map, const cv::Mat& valid_mask, double threshold) {
  cv::Mat heat8;
  // T_d = 0 (every saliency is dirt) still gets a finite scale.
  map.convertTo(heat8, CV_8U, 255.0 / (2.0 * std::max(threshold, 1e-6)));
  cv::Mat heat;
  cv::applyColorMap(heat8, heat, cv::COLORMAP_JET);
  heat.setTo(cv::Scalar::all(0), valid_mask == 0);
  cv::Mat above = map > threshold;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(above, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(heat, contours, -1, cv::Scalar::all(255), 1);
  return heat;
}

void caption(cv::Mat& image, const std::string& text) {
  cv::putText(image, text, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar::all(255), 1,
              cv::LINE_AA);
}

struct FrameDebugParams {
  std::string folder = "debug";  // under the run's output folder
  std::int64_t every = 10;
  std::vector<std::string> evidence;  // slot names
};

const ParamTable<FrameDebugParams>& param_table() {
  static const auto table = [] {
    using S = FrameDebugParams;
    ParamTable<S> t;
    t.string("folder", &S::folder).doc("sub-folder of the output folder");
    t.integer("every", &S::every).range(1, 1000000).doc("every n-th frame");
    t.strings("evidence", &S::evidence)
        .doc(
            "further evidence slots (CV_32F, D_s units) drawn beside D_s, e.g. [saliency_evidence, colour_evidence]");
    return t;
  }();
  return table;
}

class FrameDebugWriter : public Node {
 public:
  explicit FrameDebugWriter(const NodeContext& ctx)
      : run_(ctx.run),
        log_(ctx.log),
        params_(param_table().read(ctx.params)),
        folder_(ctx.run.output_dir / params_.folder),
        threshold_(ctx.run.scene.get(slots::kDirtThreshold)) {
    std::error_code ec;
    fs::create_directories(folder_, ec);
    if (ec)
      throw std::runtime_error(ctx.node_name + ": cannot create the picture folder '" +
                               folder_.string() + "': " + ec.message());
  }

  void process(Frame& frame) override {
    if (frame.index % static_cast<std::uint64_t>(params_.every) != 0) return;
    const auto& view = frame.get(slots::kBirdseye);
    const auto& saliency = frame.get(slots::kDirtSaliency);
    const auto& blobs = frame.get(slots::kDirtBlobs);

    cv::Mat left = view.image.clone();
    if (const cv::Mat* lines = frame.find(slots::kLineMask); lines && !lines->empty())
      left.setTo(cv::Scalar(255, 0, 0), *lines);
    if (const auto* scene = run_.scene.find(slots::kScene))
      draw_labels(left, view.mapping, scene->labels);
    for (const stages::DirtBlob& blob : blobs) {
      cv::Point2f corners[4];
      blob.rect.points(corners);
      for (int i = 0; i < 4; ++i)
        cv::line(left, corners[i], corners[(i + 1) % 4], cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
    }

    std::vector<cv::Mat> panels{left, heat_map(saliency, view.valid_mask, threshold_)};
    if (!params_.evidence.empty()) caption(panels.back(), slots::kDirtSaliency.name);
    for (const std::string& name : params_.evidence) {
      panels.push_back(
          heat_map(frame.get(Slot<cv::Mat>{name.c_str()}), view.valid_mask, threshold_));
      caption(panels.back(), name);
    }
    cv::Mat panel;
    cv::hconcat(panels, panel);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06llu.png",
                  static_cast<unsigned long long>(frame.index));
    if (!cv::imwrite((folder_ / name).string(), panel))
      log_->warn("could not write {}", (folder_ / name).string());
  }

 private:
  RunContext& run_;
  std::shared_ptr<spdlog::logger> log_;
  FrameDebugParams params_;  // owns the evidence slot names for the lifetime of the node
  fs::path folder_;
  double threshold_;
};

void register_plugins(Registry& registry) {
  PluginSpec spec;
  spec.name = "frame_debug_writer";
  spec.description =
      "Writes a picture per n-th frame: bird's-eye view with labels, blobs and removed lines, "
      "beside the dirt saliency as a heat map.";
  spec.params = param_table().schema();
  spec.contract = [](const Params& p) {
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye), SlotUse::of(slots::kDirtSaliency),
               SlotUse::of(slots::kDirtBlobs)};
    for (const std::string& name : param_table().read(p).evidence)
      c.reads.push_back(SlotUse::named<cv::Mat>(name));
    c.scene_reads = {SlotUse::of(slots::kDirtThreshold)};
    return c;
  };
  spec.retired_params = {
      {"dirt_threshold",
       "the heat map takes T_d from the graph's dirt_threshold node (its parameter "
       "dirt_threshold), so set it there only"}};
  spec.slots = spec.contract(Params::defaults(spec.params));
  spec.example =
      "- name: debug\n"
      "  plugin: frame_debug_writer\n"
      "  after: [threshold]\n"
      "  params: {every: 5}\n";
  spec.output_files = [](const Params& p) {
    return std::vector<std::string>{param_table().read(p).folder + "/"};
  };
  spec.create_node = [](const NodeContext& ctx) { return std::make_unique<FrameDebugWriter>(ctx); };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("debug", "Debug pictures", dirtflow::plugins::register_plugins)
