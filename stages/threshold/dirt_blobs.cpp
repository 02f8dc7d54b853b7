#include "threshold/dirt_blobs.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {

std::string DirtThresholdParams::validate() const {
  std::ostringstream err;
  if (!(std::isfinite(dirt_threshold) && dirt_threshold >= 0.0 && dirt_threshold <= 1.0))
    err << "dirt_threshold must be in [0, 1] (got " << dirt_threshold << "); ";
  if (!(std::isfinite(extent_fraction) && extent_fraction > 0.0 && extent_fraction <= 1.0))
    err << "extent_fraction must be in (0, 1] (got " << extent_fraction << "); ";
  if (!(std::isfinite(min_area_px) && min_area_px >= 0.0))
    err << "min_area_px must be >= 0 (got " << min_area_px << "); ";
  if (!(std::isfinite(min_contrast_sigma) && min_contrast_sigma >= 0.0))
    err << "min_contrast_sigma must be >= 0 (got " << min_contrast_sigma << "); ";
  if (contrast_gap_px < 0) err << "contrast_gap_px must be >= 0 (got " << contrast_gap_px << "); ";
  if (contrast_ring_px < 1)
    err << "contrast_ring_px must be >= 1 (got " << contrast_ring_px << "); ";
  if (contrast_top_px < 1) err << "contrast_top_px must be >= 1 (got " << contrast_top_px << "); ";
  if (!(std::isfinite(contrast_min_std) && contrast_min_std > 0.0))
    err << "contrast_min_std must be > 0 (got " << contrast_min_std << "); ";
  if (spot_reach_px < 0) err << "spot_reach_px must be >= 0 (got " << spot_reach_px << "); ";
  if (!(std::isfinite(spot_like_fraction) && spot_like_fraction > 0.0 && spot_like_fraction <= 1.0))
    err << "spot_like_fraction must be in (0, 1] (got " << spot_like_fraction << "); ";
  if (!(std::isfinite(spot_min_difference) && spot_min_difference >= 0.0))
    err << "spot_min_difference must be >= 0 (got " << spot_min_difference << "); ";
  std::string s = err.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

DirtThresholdParams DirtThresholdParams::reference() {
  DirtThresholdParams p;
  p.dirt_threshold = 0.2;
  p.min_area_px = 0.0;
  p.include_holes = true;
  p.pixel_area_rect = false;
  return p;
}

namespace {

// The floor ring of one blob (see the header): `blob` is its mask inside `box` of the view
// `bgr`. Fills ws.blob_in_roi (the blob) and ws.ring (the valid floor around it) over the
// returned region of the view; false when the ring has too little valid floor to compare with.
bool floor_ring(const cv::Mat& blob, const cv::Rect& box, const cv::Mat& bgr, const cv::Mat& valid,
                const DirtThresholdParams& params, DirtThresholdWorkspace& ws, cv::Rect& roi) {
  const int reach = params.contrast_gap_px + params.contrast_ring_px;
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  roi =
      cv::Rect(box.x - reach, box.y - reach, box.width + 2 * reach, box.height + 2 * reach) & image;
  ws.blob_in_roi.create(roi.size(), CV_8UC1);
  ws.blob_in_roi.setTo(0);
  blob.copyTo(ws.blob_in_roi(box - roi.tl()));
  if (params.contrast_gap_px > 0)
    cv::dilate(ws.blob_in_roi, ws.inner, ws.gap_kernel);
  else
    ws.blob_in_roi.copyTo(ws.inner);
  cv::dilate(ws.blob_in_roi, ws.outer, ws.reach_kernel);  // reach >= contrast_ring_px >= 1
  cv::bitwise_not(ws.inner, ws.ring);
  cv::bitwise_and(ws.outer, ws.ring, ws.ring);
  if (!valid.empty()) cv::bitwise_and(ws.ring, valid(roi), ws.ring);
  return cv::countNonZero(ws.ring) >= params.contrast_ring_px;
}

// The spot's colour (see the header), over the ring floor_ring() made: in CIE L*a*b* (L*
// 0-100), the mean difference to the ring's mean colour of the contrast_top_px blob pixels that
// differ most from it. A blob of the saliency is wider than what made it (the saliency is
// blurred and at a quarter of the view's resolution); the mean over the whole blob would be
// mostly floor.
cv::Vec3f colour_difference(const cv::Rect& roi, const cv::Mat& bgr,
                            const DirtThresholdParams& params, DirtThresholdWorkspace& ws) {
  bgr(roi).convertTo(ws.bgr_float, CV_32F, 1.0 / 255.0);
  cv::cvtColor(ws.bgr_float, ws.lab_float, cv::COLOR_BGR2Lab);
  const cv::Scalar floor = cv::mean(ws.lab_float, ws.ring);
  const cv::Vec3f floor_colour(static_cast<float>(floor[0]), static_cast<float>(floor[1]),
                               static_cast<float>(floor[2]));
  std::vector<std::pair<float, cv::Vec3f>>& differences = ws.blob_differences;
  differences.clear();
  for (int r = 0; r < roi.height; ++r) {
    const std::uint8_t* in_blob = ws.blob_in_roi.ptr<std::uint8_t>(r);
    const cv::Vec3f* px = ws.lab_float.ptr<cv::Vec3f>(r);
    for (int x = 0; x < roi.width; ++x) {
      if (!in_blob[x]) continue;
      const cv::Vec3f d = px[x] - floor_colour;
      differences.emplace_back(d.dot(d), d);
    }
  }
  const size_t top = std::min(differences.size(), static_cast<size_t>(params.contrast_top_px));
  if (top == 0) return cv::Vec3f::all(std::numeric_limits<float>::quiet_NaN());
  std::partial_sort(differences.begin(), differences.begin() + static_cast<std::ptrdiff_t>(top),
                    differences.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  cv::Vec3f sum(0, 0, 0);
  for (size_t i = 0; i < top; ++i) sum += differences[i].second;
  return sum * (1.0f / static_cast<float>(top));
}

// The visible contrast of one blob (see the header), over the ring floor_ring() made. Only the
// blob's neighbourhood is converted to Lab: a frame has tens of blobs, and the evaluation
// thresholds each frame at many T_d.
double visible_contrast(const cv::Rect& roi, const cv::Mat& bgr, const DirtThresholdParams& params,
                        DirtThresholdWorkspace& ws) {
  // Lab (8-bit scale), box-smoothed so one noisy pixel is not a contrast.
  cv::cvtColor(bgr(roi), ws.lab, cv::COLOR_BGR2Lab);
  ws.lab.convertTo(ws.lab_float, CV_32F);
  cv::blur(ws.lab_float, ws.lab_float, {3, 3}, {-1, -1}, cv::BORDER_REPLICATE);
  const cv::Mat& lab = ws.lab_float;
  cv::Scalar mean, std_dev;
  cv::meanStdDev(lab, mean, std_dev, ws.ring);
  std::array<float, 3> inv_std{};
  for (int c = 0; c < 3; ++c)
    inv_std[c] = static_cast<float>(1.0 / std::max(std_dev[c], params.contrast_min_std));
  std::vector<float>& contrasts = ws.blob_contrasts;
  contrasts.clear();
  for (int r = 0; r < roi.height; ++r) {
    const std::uint8_t* in_blob = ws.blob_in_roi.ptr<std::uint8_t>(r);
    const cv::Vec3f* px = lab.ptr<cv::Vec3f>(r);
    for (int x = 0; x < roi.width; ++x) {
      if (!in_blob[x]) continue;
      float sum = 0.0f;
      for (int c = 0; c < 3; ++c) {
        const float z = (px[x][c] - static_cast<float>(mean[c])) * inv_std[c];
        sum += z * z;
      }
      contrasts.push_back(std::sqrt(sum));
    }
  }
  const size_t top = std::min(contrasts.size(), static_cast<size_t>(params.contrast_top_px));
  if (top == 0) return 0.0;
  std::partial_sort(contrasts.begin(), contrasts.begin() + static_cast<std::ptrdiff_t>(top),
                    contrasts.end(), std::greater<float>());
  double sum = 0.0;
  for (size_t i = 0; i < top; ++i) sum += contrasts[i];
  return sum / static_cast<double>(top);
}

// The bounded-spot test (see the header), over the ring floor_ring() made for the blob whose
// bounding box in the view is `box`: false when the spot reaches params.spot_reach_px beyond it.
bool spot_is_bounded(const cv::Rect& box, const cv::Rect& roi, const cv::Mat& bgr,
                     const cv::Mat& valid, const DirtThresholdParams& params,
                     DirtThresholdWorkspace& ws) {
  const cv::Scalar ring_mean = cv::mean(bgr(roi), ws.ring);
  const cv::Vec3f floor_colour(static_cast<float>(ring_mean[0]), static_cast<float>(ring_mean[1]),
                               static_cast<float>(ring_mean[2]));
  // The spot's core: the blob pixels most different from the floor, in view coordinates.
  std::vector<std::pair<float, cv::Point>>& core = ws.spot_core;
  core.clear();
  for (int r = 0; r < roi.height; ++r) {
    const std::uint8_t* in_blob = ws.blob_in_roi.ptr<std::uint8_t>(r);
    const cv::Vec3b* px = bgr.ptr<cv::Vec3b>(roi.y + r) + roi.x;
    for (int x = 0; x < roi.width; ++x) {
      if (!in_blob[x]) continue;
      const cv::Vec3f d = cv::Vec3f(px[x][0], px[x][1], px[x][2]) - floor_colour;
      core.emplace_back(d.dot(d), cv::Point(roi.x + x, roi.y + r));
    }
  }
  const size_t top = std::min(core.size(), static_cast<size_t>(params.contrast_top_px));
  if (top == 0) return true;
  std::partial_sort(core.begin(), core.begin() + static_cast<std::ptrdiff_t>(top), core.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  core.resize(top);
  cv::Vec3f spot(0, 0, 0);
  for (const auto& pixel : core) {
    const cv::Vec3b& c = bgr.at<cv::Vec3b>(pixel.second);
    spot += cv::Vec3f(c[0], c[1], c[2]);
  }
  const cv::Vec3f spot_difference = spot * (1.0f / static_cast<float>(top)) - floor_colour;
  const float spot_norm2 = spot_difference.dot(spot_difference);
  if (std::sqrt(spot_norm2) < params.spot_min_difference) return true;  // too faint to follow

  // Like the spot: the difference from the floor, projected on the spot's, reaches the share.
  const int reach = params.spot_reach_px;
  const cv::Rect unclipped(box.x - reach, box.y - reach, box.width + 2 * reach,
                           box.height + 2 * reach);
  const cv::Rect window = unclipped & cv::Rect(0, 0, bgr.cols, bgr.rows);
  const float like_from = static_cast<float>(params.spot_like_fraction) * spot_norm2;
  ws.like_spot.create(window.size(), CV_8UC1);
  for (int r = 0; r < window.height; ++r) {
    const cv::Vec3b* px = bgr.ptr<cv::Vec3b>(window.y + r) + window.x;
    const std::uint8_t* ok =
        valid.empty() ? nullptr : valid.ptr<std::uint8_t>(window.y + r) + window.x;
    std::uint8_t* like = ws.like_spot.ptr<std::uint8_t>(r);
    for (int x = 0; x < window.width; ++x) {
      const cv::Vec3f d = cv::Vec3f(px[x][0], px[x][1], px[x][2]) - floor_colour;
      like[x] = (ok == nullptr || ok[x]) && d.dot(spot_difference) >= like_from ? 255 : 0;
    }
  }
  cv::connectedComponentsWithStats(ws.like_spot, ws.spot_labels, ws.spot_stats, ws.spot_centroids,
                                   4, CV_32S);
  // A side of the window reached by the spot's region, where the view did not cut the window.
  for (const auto& pixel : core) {
    const int label = ws.spot_labels.at<int>(pixel.second - window.tl());
    if (label == 0) continue;  // a core pixel off the spot's direction
    const int* stat = ws.spot_stats.ptr<int>(label);
    const int left = window.x + stat[cv::CC_STAT_LEFT];
    const int top_row = window.y + stat[cv::CC_STAT_TOP];
    const int right = left + stat[cv::CC_STAT_WIDTH];
    const int bottom = top_row + stat[cv::CC_STAT_HEIGHT];
    if ((left == unclipped.x) || (top_row == unclipped.y) || (right == unclipped.br().x) ||
        (bottom == unclipped.br().y))
      return false;
  }
  return true;
}

}  // namespace

std::vector<DirtBlob> find_dirt_blobs(const cv::Mat& d, const cv::Mat& valid,
                                      const DirtThresholdParams& params, DirtThresholdWorkspace& ws,
                                      const cv::Mat& bgr) {
  if (const std::string e = params.validate(); !e.empty())
    throw std::invalid_argument("threshold: invalid parameters: " + e);
  if (d.empty()) throw std::invalid_argument("threshold: the normalised saliency is empty");
  if (d.type() != CV_32FC1)
    throw std::invalid_argument("threshold: the normalised saliency must be CV_32FC1 (got type " +
                                std::to_string(d.type()) + ")");
  if (!valid.empty()) {
    if (valid.size() != d.size())
      throw std::invalid_argument("threshold: valid mask (" + std::to_string(valid.cols) + "x" +
                                  std::to_string(valid.rows) + ") and saliency (" +
                                  std::to_string(d.cols) + "x" + std::to_string(d.rows) +
                                  ") differ in size");
    if (valid.type() != CV_8UC1)
      throw std::invalid_argument("threshold: valid mask must be CV_8UC1 (got type " +
                                  std::to_string(valid.type()) + ")");
  }

  const bool contrast_test = params.min_contrast_sigma > 0.0;
  const bool bounded_test = params.spot_reach_px > 0;
  const bool needs_ring = contrast_test || params.describe_colour || bounded_test;
  if (needs_ring) {
    if (bgr.type() != CV_8UC3 || bgr.size() != d.size())
      throw std::invalid_argument(
          "threshold: the visible-contrast test, describe_colour and the bounded-spot test need "
          "the bird's-eye colour image (CV_8UC3 of the saliency's size)");
    // The ring's disc kernels, made once for every blob of the frame (and kept while the
    // parameters stay the same).
    auto disc = [](cv::Mat& kernel, int radius) {
      const cv::Size size(2 * radius + 1, 2 * radius + 1);
      if (kernel.size() != size) kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, size);
    };
    disc(ws.gap_kernel, params.contrast_gap_px);
    disc(ws.reach_kernel, params.contrast_gap_px + params.contrast_ring_px);
  }

  // NaN > T_d is false, so NaN never becomes dirt. With hysteresis the blobs' extent comes
  // from the lower threshold and only those whose peak passes T_d are kept (below).
  const double extent_threshold = params.extent_fraction * params.dirt_threshold;
  cv::compare(d, extent_threshold, ws.binary, cv::CMP_GT);
  if (!valid.empty()) {
    // binary &= (valid != 0)
    cv::compare(valid, 0, ws.blob_mask, cv::CMP_NE);
    cv::bitwise_and(ws.binary, ws.blob_mask, ws.binary);
  }

  ws.contours.clear();
  ws.hierarchy.clear();
  // findContours (OpenCV >= 3.2) does not modify its input.
  cv::findContours(ws.binary, ws.contours, ws.hierarchy,
                   params.include_holes ? cv::RETR_CCOMP : cv::RETR_EXTERNAL,
                   cv::CHAIN_APPROX_NONE);

  std::vector<DirtBlob> blobs;
  blobs.reserve(ws.contours.size());
  for (size_t i = 0; i < ws.contours.size(); ++i) {
    const std::vector<cv::Point>& c = ws.contours[i];
    // RETR_CCOMP: top-level contours (parent < 0) are outer borders, the rest are holes.
    const bool hole = params.include_holes && ws.hierarchy[i][3] >= 0;
    const cv::Rect box = cv::boundingRect(c);
    ws.blob_mask.create(box.size(), CV_8UC1);
    ws.blob_mask.setTo(0);
    cv::drawContours(ws.blob_mask, ws.contours, static_cast<int>(i), cv::Scalar(255), cv::FILLED,
                     cv::LINE_8, cv::noArray(), 0, -box.tl());
    // Blob pixels: inside the contour and above the extent threshold (holes of an outer blob
    // excluded; for a hole contour these are the dirt pixels bordering the hole).
    cv::bitwise_and(ws.blob_mask, ws.binary(box), ws.blob_mask);
    const int count = cv::countNonZero(ws.blob_mask);
    if (count <= 0 || count < params.min_area_px) continue;
    double peak = 0.0;
    cv::minMaxLoc(d(box), nullptr, &peak, nullptr, nullptr, ws.blob_mask);
    if (!(peak > params.dirt_threshold)) continue;
    const double mean = cv::mean(d(box), ws.blob_mask)[0];
    cv::Rect roi;
    const bool has_ring = needs_ring && floor_ring(ws.blob_mask, box, bgr, valid, params, ws, roi);
    // A blob without enough floor around it passes the test: nothing to compare with.
    const double contrast = !contrast_test ? 0.0
                            : has_ring     ? visible_contrast(roi, bgr, params, ws)
                                           : std::numeric_limits<double>::infinity();
    if (contrast_test && contrast < params.min_contrast_sigma) continue;
    if (bounded_test && has_ring && !spot_is_bounded(box, roi, bgr, valid, params, ws)) continue;

    DirtBlob b;
    b.rect = cv::minAreaRect(c);
    if (params.pixel_area_rect) {
      b.rect.size.width += 1.0f;
      b.rect.size.height += 1.0f;
    }
    b.area_px = count;
    b.peak = peak;
    b.mean = mean;
    b.hole = hole;
    b.contrast = std::isfinite(contrast) ? contrast : 0.0;
    if (params.describe_colour && has_ring)
      b.colour_difference = colour_difference(roi, bgr, params, ws);
    blobs.push_back(b);
  }
  return blobs;
}

std::vector<DirtBlob> find_dirt_blobs(const cv::Mat& normalised, const cv::Mat& valid_mask,
                                      const DirtThresholdParams& params) {
  DirtThresholdWorkspace ws;
  return find_dirt_blobs(normalised, valid_mask, params, ws);
}

WorldDetection to_world(const DirtBlob& blob, const BirdseyeMapping& m) {
  if (!(std::isfinite(m.pixels_per_metre) && m.pixels_per_metre > 0))
    throw std::invalid_argument("threshold: mapping pixels_per_metre must be > 0");
  if (!m.world_from_camera.matrix().allFinite() || !m.plane_rotation.allFinite() ||
      !m.plane_origin.allFinite() || !m.view_centre.allFinite() || !m.image_to_birdseye.allFinite())
    throw std::invalid_argument("threshold: mapping or pose contains NaN or infinity");
  WorldDetection w;
  w.centre = m.pixel_to_world({blob.rect.center.x, blob.rect.center.y});
  cv::Point2f pts[4];
  blob.rect.points(pts);
  for (int k = 0; k < 4; ++k) w.corners[k] = m.pixel_to_world({pts[k].x, pts[k].y});
  if (!m.projective()) {
    w.area_m2 = blob.area_px / (m.pixels_per_metre * m.pixels_per_metre);
  } else {
    // Projective view (camera image): m^2 per pixel varies over the image. Use the mean over
    // the blob's rectangle: world area of its four corners / its pixel area; for a degenerate
    // rectangle (a single pixel, a 1-px line) the world area of the pixel square at the centre.
    const double rect_px = static_cast<double>(blob.rect.size.width) * blob.rect.size.height;
    auto quad_area = [](const std::array<Eigen::Vector3d, 4>& c) {
      return 0.5 * (c[2] - c[0]).cross(c[3] - c[1]).norm();
    };
    double per_px = 0.0;
    if (rect_px >= 1.0) {
      per_px = quad_area(w.corners) / rect_px;
    } else {
      const double cx = blob.rect.center.x, cy = blob.rect.center.y;
      const std::array<Eigen::Vector3d, 4> sq = {
          m.pixel_to_world({cx - 0.5, cy - 0.5}), m.pixel_to_world({cx + 0.5, cy - 0.5}),
          m.pixel_to_world({cx + 0.5, cy + 0.5}), m.pixel_to_world({cx - 0.5, cy + 0.5})};
      per_px = quad_area(sq);
    }
    // NaN when the blob reaches beyond the horizon (no floor there).
    w.area_m2 = blob.area_px * per_px;
  }
  w.score = blob.peak;
  w.mean_score = blob.mean;
  w.colour_difference = {blob.colour_difference[0], blob.colour_difference[1],
                         blob.colour_difference[2]};
  return w;
}

WorldDetections to_world(const std::vector<DirtBlob>& blobs, const BirdseyeMapping& mapping) {
  WorldDetections out;
  out.reserve(blobs.size());
  for (const DirtBlob& b : blobs) out.push_back(to_world(b, mapping));
  return out;
}

}  // namespace dirtflow::stages
