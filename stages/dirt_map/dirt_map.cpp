#include "dirt_map/dirt_map.h"

#include <dirtflow/rgbd.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {

std::optional<Footprint> parse_footprint(std::string_view s) {
  if (s == "filled") return Footprint::filled;
  if (s == "cross") return Footprint::cross;
  return std::nullopt;
}
std::string to_string(Footprint f) { return f == Footprint::filled ? "filled" : "cross"; }

std::optional<ObservationRule> parse_observation_rule(std::string_view s) {
  if (s == "visible_view") return ObservationRule::visible_view;
  if (s == "floor_inliers") return ObservationRule::floor_inliers;
  return std::nullopt;
}
std::string to_string(ObservationRule r) {
  return r == ObservationRule::visible_view ? "visible_view" : "floor_inliers";
}

std::string DirtMapParams::validate() const {
  std::ostringstream err;
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!grow_to_fit && grid.empty())
    err << "grid must have cols > 0 and rows > 0 when grow_to_fit is false; ";
  if (!grid.empty() && (!finite_pos(grid.cell) || !grid.origin.allFinite()))
    err << "grid.cell must be > 0 and grid.origin finite; ";
  if (grid.empty() && !finite_pos(cell)) err << "cell must be > 0 m (got " << cell << "); ";
  if (!(std::isfinite(grow_margin_m) && grow_margin_m >= 0))
    err << "grow_margin_m must be >= 0 (got " << grow_margin_m << "); ";
  if (!finite_pos(max_extent_m)) err << "max_extent_m must be > 0 (got " << max_extent_m << "); ";
  if (!(std::isfinite(dirty_ratio) && dirty_ratio > 0 && dirty_ratio <= 1))
    err << "dirty_ratio must be in (0, 1] (got " << dirty_ratio << "); ";
  if (min_observations < 1)
    err << "min_observations must be >= 1 (got " << min_observations << "); ";
  if (!(std::isfinite(view_margin) && view_margin >= 0))
    err << "view_margin must be >= 0 m (got " << view_margin << "); ";
  if (view_margin > 0 && observations != ObservationRule::visible_view)
    err << "view_margin needs observations: visible_view; ";
  if (history_frames < 0 || history_frames > 64)
    err << "history_frames must be in [0, 64] (got " << history_frames << "); ";
  if (!(std::isfinite(history_dirty_fraction) && history_dirty_fraction >= 0 &&
        history_dirty_fraction < 1))
    err << "history_dirty_fraction must be in [0, 1) (got " << history_dirty_fraction << "); ";
  if (!(std::isfinite(common_spot_density) && common_spot_density >= 0))
    err << "common_spot_density must be >= 0 per m^2 (got " << common_spot_density << "); ";
  if (!finite_pos(spot_colour_distance))
    err << "spot_colour_distance must be > 0 (got " << spot_colour_distance << "); ";
  if (!(std::isfinite(spot_separation_m) && spot_separation_m >= 0))
    err << "spot_separation_m must be >= 0 m (got " << spot_separation_m << "); ";
  if (!(std::isfinite(spot_area_ratio) && spot_area_ratio >= 0))
    err << "spot_area_ratio must be >= 0 (got " << spot_area_ratio << "); ";
  std::string s = err.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

DirtMapParams DirtMapParams::reference() {
  DirtMapParams p;
  p.cell = 0.05;
  p.footprint = Footprint::cross;
  p.observations = ObservationRule::floor_inliers;
  return p;
}

DirtMap::DirtMap(const DirtMapParams& params) : params_(params) {
  if (const std::string e = params_.validate(); !e.empty())
    throw std::invalid_argument("dirt_map: invalid parameters: " + e);
  reset();
}

void DirtMap::reset() {
  frames_ = 0;
  GridSpec g = params_.grid;
  if (g.empty()) {
    g = GridSpec{};
    g.cell = params_.cell;
  }
  allocate(g);
}

void DirtMap::allocate(const GridSpec& g) {
  grid_ = g;
  const int rows = std::max(g.rows, 0), cols = std::max(g.cols, 0);
  detections_ = cv::Mat::zeros(rows, cols, CV_32S);
  observations_ = cv::Mat::zeros(rows, cols, CV_32S);
  spot_sum_ = cv::Mat::zeros(rows, cols, CV_32FC4);
  spot_count_ = cv::Mat::zeros(rows, cols, CV_32S);
  const size_t n = static_cast<size_t>(rows) * cols;
  history_bits_.assign(params_.history_frames > 0 ? n : 0, 0);
  history_len_.assign(params_.history_frames > 0 ? n : 0, 0);
  observed_stamp_.assign(n, -1);
  detected_stamp_.assign(n, -1);
}

namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Interval overlap on one axis: the footprint [a0, a1] against the cell [b0, b1) (half-open,
// like GridSpec::cell_of); a degenerate footprint interval is a point.
bool overlaps_half_open(double a0, double a1, double b0, double b1) {
  if (a1 <= a0) return a0 >= b0 && a0 < b1;
  return a0 < b1 && a1 > b0;
}

}  // namespace

std::vector<Eigen::Vector2i> DirtMap::footprint_cells(const WorldDetection& d) const {
  std::vector<Eigen::Vector2i> cells;
  if (grid_.empty()) return cells;
  std::array<Eigen::Vector2d, 4> c;
  for (int k = 0; k < 4; ++k) c[k] = d.corners[k].head<2>();
  const Eigen::Vector2d centre = d.centre.head<2>();

  if (params_.footprint == Footprint::cross) {
    // Half-axes from the midpoints of opposite edges.
    const Eigen::Vector2d u = ((c[1] + c[2]) - (c[0] + c[3])) / 4.0;
    const Eigen::Vector2d v = ((c[2] + c[3]) - (c[0] + c[1])) / 4.0;
    auto add = [&](const Eigen::Vector2d& p) {
      if (auto cell = grid_.cell_of(p)) {
        if (std::find(cells.begin(), cells.end(), *cell) == cells.end()) cells.push_back(*cell);
      }
    };
    for (int k = 0; k <= 10; ++k) {
      const double t = -1.0 + k / 5.0;
      add(centre + t * u);
      if (k != 5) add(centre + t * v);
    }
    return cells;
  }

  // Filled: separating-axis test of the rectangle against each cell square in its bounding box.
  double minx = c[0].x(), maxx = minx, miny = c[0].y(), maxy = miny;
  for (const auto& p : c) {
    minx = std::min(minx, p.x());
    maxx = std::max(maxx, p.x());
    miny = std::min(miny, p.y());
    maxy = std::max(maxy, p.y());
  }
  const double cs = grid_.cell;
  const int c0 = std::max(0, static_cast<int>(std::floor((minx - grid_.origin.x()) / cs)));
  const int c1 =
      std::min(grid_.cols - 1, static_cast<int>(std::floor((maxx - grid_.origin.x()) / cs)));
  const int r0 = std::max(0, static_cast<int>(std::floor((miny - grid_.origin.y()) / cs)));
  const int r1 =
      std::min(grid_.rows - 1, static_cast<int>(std::floor((maxy - grid_.origin.y()) / cs)));
  // Edge normals of the rectangle (two distinct directions).
  std::array<Eigen::Vector2d, 2> axes;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d e = c[k + 1] - c[k];
    axes[k] = Eigen::Vector2d(-e.y(), e.x());
  }
  std::array<std::pair<double, double>, 2> rect_proj;
  for (int k = 0; k < 2; ++k) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : c) {
      const double s = axes[k].dot(p);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    rect_proj[k] = {lo, hi};
  }
  for (int row = r0; row <= r1; ++row) {
    const double y0 = grid_.origin.y() + row * cs, y1 = y0 + cs;
    if (!overlaps_half_open(miny, maxy, y0, y1)) continue;
    for (int col = c0; col <= c1; ++col) {
      const double x0 = grid_.origin.x() + col * cs, x1 = x0 + cs;
      if (!overlaps_half_open(minx, maxx, x0, x1)) continue;
      bool separated = false;
      for (int k = 0; k < 2 && !separated; ++k) {
        if (axes[k].squaredNorm() == 0) continue;  // degenerate edge: x/y tests suffice
        const Eigen::Vector2d sq[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const auto& p : sq) {
          const double s = axes[k].dot(p);
          lo = std::min(lo, s);
          hi = std::max(hi, s);
        }
        if (rect_proj[k].second < lo || hi < rect_proj[k].first) separated = true;
      }
      if (!separated) cells.emplace_back(col, row);
    }
  }
  return cells;
}

bool DirtMap::ensure_contains(double minx, double miny, double maxx, double maxy,
                              DirtMapUpdate& update) {
  if (!params_.grow_to_fit) return true;
  const double cs = grid_.cell, m = params_.grow_margin_m;
  GridSpec g;
  g.cell = cs;
  int shift_c = 0, shift_r = 0;
  if (grid_.empty()) {
    g.origin = {std::floor((minx - m) / cs) * cs, std::floor((miny - m) / cs) * cs};
    g.cols = static_cast<int>(std::ceil((maxx + m - g.origin.x()) / cs));
    g.rows = static_cast<int>(std::ceil((maxy + m - g.origin.y()) / cs));
  } else {
    const double gx1 = grid_.origin.x() + grid_.cols * cs, gy1 = grid_.origin.y() + grid_.rows * cs;
    // Within the grid (cell_of is half-open: a point on the far border needs one more cell).
    if (minx >= grid_.origin.x() && miny >= grid_.origin.y() && maxx < gx1 && maxy < gy1)
      return true;
    if (minx < grid_.origin.x())
      shift_c = static_cast<int>(std::ceil((grid_.origin.x() - (minx - m)) / cs));
    if (miny < grid_.origin.y())
      shift_r = static_cast<int>(std::ceil((grid_.origin.y() - (miny - m)) / cs));
    const int extra_c = maxx >= gx1 ? static_cast<int>(std::ceil((maxx + m - gx1) / cs)) : 0;
    const int extra_r = maxy >= gy1 ? static_cast<int>(std::ceil((maxy + m - gy1) / cs)) : 0;
    g.origin = grid_.origin - cs * Eigen::Vector2d(shift_c, shift_r);
    g.cols = grid_.cols + shift_c + extra_c;
    g.rows = grid_.rows + shift_r + extra_r;
  }
  if (g.cols * cs > params_.max_extent_m || g.rows * cs > params_.max_extent_m) {
    update.ok = false;
    update.reason = "dirt_map: the grid would grow to " + fmt(g.cols * cs) + " m x " +
                    fmt(g.rows * cs) + " m, beyond max_extent_m = " + fmt(params_.max_extent_m) +
                    " m (pose or mapping suspect); frame ignored";
    return false;
  }
  const GridSpec old = grid_;
  const cv::Mat old_det = detections_, old_obs = observations_;
  const cv::Mat old_spot_sum = spot_sum_, old_spot_count = spot_count_;
  const std::vector<std::uint64_t> old_bits = history_bits_;
  const std::vector<std::uint8_t> old_len = history_len_;
  allocate(g);
  if (!old.empty()) {
    const cv::Rect roi(shift_c, shift_r, old.cols, old.rows);
    old_det.copyTo(detections_(roi));
    old_obs.copyTo(observations_(roi));
    old_spot_sum.copyTo(spot_sum_(roi));
    old_spot_count.copyTo(spot_count_(roi));
    if (params_.history_frames > 0) {
      for (int r = 0; r < old.rows; ++r) {
        const size_t src = static_cast<size_t>(r) * old.cols;
        const size_t dst = static_cast<size_t>(r + shift_r) * g.cols + shift_c;
        std::copy_n(old_bits.begin() + src, old.cols, history_bits_.begin() + dst);
        std::copy_n(old_len.begin() + src, old.cols, history_len_.begin() + dst);
      }
    }
  }
  update.grid_grew = true;
  return true;
}

void DirtMap::push_history(int idx, bool detected) {
  const int n = params_.history_frames;
  const std::uint64_t mask = n >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << n) - 1);
  history_bits_[idx] = ((history_bits_[idx] << 1) | (detected ? 1u : 0u)) & mask;
  if (history_len_[idx] < n) ++history_len_[idx];
}

DirtMapUpdate DirtMap::add_frame(const WorldDetections& detections, const BirdseyeMapping& m,
                                 const cv::Mat& valid, const cv::Mat& floor_points,
                                 const cv::Mat& floor_mask) {
  DirtMapUpdate up;
  auto fail = [&](std::string why) {
    up.ok = false;
    up.reason = "dirt_map: " + std::move(why) + "; frame ignored";
    return up;
  };
  // ---- check the frame ---------------------------------------------------------------
  if (!is_valid_pose(m.world_from_camera)) return fail("camera pose is not finite or not rigid");
  if (!(std::isfinite(m.pixels_per_metre) && m.pixels_per_metre > 0))
    return fail("mapping pixels_per_metre must be > 0");
  if (m.size.width <= 0 || m.size.height <= 0) return fail("mapping size must be positive");
  if (!m.plane_rotation.allFinite() || !m.plane_origin.allFinite() || !m.view_centre.allFinite() ||
      (m.plane_rotation * m.plane_rotation.transpose() - Eigen::Matrix3d::Identity())
              .cwiseAbs()
              .maxCoeff() > 1e-3)
    return fail("mapping plane frame is not finite or not a rotation");
  const bool visible_rule = params_.observations == ObservationRule::visible_view;
  if (visible_rule) {
    if (valid.empty()) return fail("the visible_view rule needs the bird's-eye valid mask");
    if (valid.type() != CV_8UC1) return fail("the bird's-eye valid mask must be CV_8UC1");
    if (valid.size() != m.size)
      return fail("the bird's-eye valid mask (" + std::to_string(valid.cols) + "x" +
                  std::to_string(valid.rows) + ") differs from the mapping size (" +
                  std::to_string(m.size.width) + "x" + std::to_string(m.size.height) + ")");
  } else {
    if (floor_points.empty()) return fail("the floor_inliers rule needs the floor points");
    if (floor_points.type() != CV_32FC3) return fail("floor points must be CV_32FC3");
    if (!floor_mask.empty() &&
        (floor_mask.type() != CV_8UC1 || floor_mask.size() != floor_points.size()))
      return fail("floor mask must be CV_8UC1 of the floor points' size");
  }
  // Floor plane in the world; cells are dropped vertically onto it.
  const Eigen::Vector3d n_w = m.world_from_camera.linear() * m.plane_rotation.col(2);
  const Eigen::Vector3d p0_w = m.world_from_camera * m.plane_origin;
  if (std::abs(n_w.z()) < 0.1) return fail("the floor plane is nearly vertical in the world");

  // ---- extent of what this frame touches ---------------------------------------------
  double minx = std::numeric_limits<double>::infinity(), miny = minx, maxx = -minx, maxy = -minx;
  auto extend = [&](const Eigen::Vector3d& p) {
    minx = std::min(minx, p.x());
    maxx = std::max(maxx, p.x());
    miny = std::min(miny, p.y());
    maxy = std::max(maxy, p.y());
  };
  std::vector<Eigen::Vector3d> floor_world;
  if (visible_rule) {
    const double w = m.size.width - 0.5, h = m.size.height - 0.5;
    for (const auto& px : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(w, -0.5),
                           Eigen::Vector2d(w, h), Eigen::Vector2d(-0.5, h)})
      extend(m.pixel_to_world(px));
  } else {
    floor_world.reserve(floor_points.total());
    for (int r = 0; r < floor_points.rows; ++r) {
      const cv::Vec3f* p = floor_points.ptr<cv::Vec3f>(r);
      const std::uint8_t* fm = floor_mask.empty() ? nullptr : floor_mask.ptr<std::uint8_t>(r);
      for (int c = 0; c < floor_points.cols; ++c) {
        if (fm && !fm[c]) continue;
        if (!std::isfinite(p[c][0]) || !std::isfinite(p[c][1]) || !std::isfinite(p[c][2])) continue;
        floor_world.push_back(m.world_from_camera * Eigen::Vector3d(p[c][0], p[c][1], p[c][2]));
        extend(floor_world.back());
      }
    }
  }
  std::vector<bool> det_ok(detections.size(), false);
  for (size_t i = 0; i < detections.size(); ++i) {
    const WorldDetection& d = detections[i];
    bool finite = d.centre.allFinite();
    for (const auto& c : d.corners) finite = finite && c.allFinite();
    det_ok[i] = finite;
    if (!finite) continue;
    for (const auto& c : d.corners) extend(c);
    extend(d.centre);
  }
  if (std::isfinite(minx) && !ensure_contains(minx, miny, maxx, maxy, up)) return up;

  const int stamp = frames_;
  touched_.clear();
  // ---- observations --------------------------------------------------------------------
  auto observe = [&](int col, int row) {
    const int idx = row * grid_.cols + col;
    if (observed_stamp_[idx] == stamp) return;
    observed_stamp_[idx] = stamp;
    ++observations_.at<int>(row, col);
    ++up.cells_observed;
    touched_.push_back(idx);
  };
  // The view's core: the valid mask eroded by view_margin, with everything outside the image
  // counted as not valid (so the image's own edges are a view edge too).
  const int margin_px = static_cast<int>(std::lround(params_.view_margin * m.pixels_per_metre));
  const cv::Mat* observed_view = &valid;
  if (visible_rule && margin_px > 0) {
    const cv::Mat square =
        cv::getStructuringElement(cv::MORPH_RECT, {2 * margin_px + 1, 2 * margin_px + 1});
    cv::erode(valid, view_core_, square, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    observed_view = &view_core_;
  }
  if (visible_rule && !grid_.empty() && std::isfinite(minx)) {
    // World (x, y) -> floor point below/above it -> bird's-eye pixel: affine in (x, y).
    auto to_px = [&](double x, double y) {
      const double z = p0_w.z() - (n_w.x() * (x - p0_w.x()) + n_w.y() * (y - p0_w.y())) / n_w.z();
      return m.world_to_pixel(Eigen::Vector3d(x, y, z));
    };
    const Eigen::Vector2d o = grid_.centre_of(0, 0);
    const Eigen::Vector2d p00 = to_px(o.x(), o.y());
    const Eigen::Vector2d dc = to_px(o.x() + grid_.cell, o.y()) - p00;
    const Eigen::Vector2d dr = to_px(o.x(), o.y() + grid_.cell) - p00;
    const double cs = grid_.cell;
    const int c0 = std::max(0, static_cast<int>(std::floor((minx - grid_.origin.x()) / cs)));
    const int c1 =
        std::min(grid_.cols - 1, static_cast<int>(std::floor((maxx - grid_.origin.x()) / cs)));
    const int r0 = std::max(0, static_cast<int>(std::floor((miny - grid_.origin.y()) / cs)));
    const int r1 =
        std::min(grid_.rows - 1, static_cast<int>(std::floor((maxy - grid_.origin.y()) / cs)));
    for (int row = r0; row <= r1; ++row) {
      for (int col = c0; col <= c1; ++col) {
        const Eigen::Vector2d px = p00 + col * dc + row * dr;
        const int u = static_cast<int>(std::lround(px.x())),
                  v = static_cast<int>(std::lround(px.y()));
        if (u < 0 || v < 0 || u >= valid.cols || v >= valid.rows) continue;
        if (observed_view->at<std::uint8_t>(v, u)) observe(col, row);
      }
    }
  } else if (!visible_rule) {
    for (const auto& p : floor_world)
      if (auto cell = grid_.cell_of(p.head<2>())) observe(cell->x(), cell->y());
  }
  const size_t n_observed = touched_.size();

  // ---- detections ----------------------------------------------------------------------
  // Outside the view's core a frame has no say: its detections there are dropped as well.
  const bool detections_need_observation = params_.detections_need_observation || margin_px > 0;
  for (size_t i = 0; i < detections.size(); ++i) {
    if (!det_ok[i]) {
      ++up.detections_ignored;
      continue;
    }
    const auto cells = footprint_cells(detections[i]);
    if (cells.empty()) {
      ++up.detections_ignored;
      continue;
    }
    ++up.detections_used;
    const Eigen::Vector3f& colour = detections[i].colour_difference;
    const auto centre_cell = grid_.cell_of(detections[i].centre.head<2>());
    if (colour.allFinite() && centre_cell &&
        (!detections_need_observation ||
         observed_stamp_[centre_cell->y() * grid_.cols + centre_cell->x()] == stamp)) {
      spot_sum_.at<cv::Vec4f>(centre_cell->y(), centre_cell->x()) +=
          cv::Vec4f(colour.x(), colour.y(), colour.z(), float(detections[i].area_m2));
      ++spot_count_.at<int>(centre_cell->y(), centre_cell->x());
    }
    for (const auto& c : cells) {
      const int idx = c.y() * grid_.cols + c.x();
      if (detections_need_observation && observed_stamp_[idx] != stamp) continue;
      ++detections_.at<int>(c.y(), c.x());
      if (detected_stamp_[idx] != stamp && observed_stamp_[idx] != stamp) touched_.push_back(idx);
      detected_stamp_[idx] = stamp;
    }
  }
  (void)n_observed;

  // ---- history -------------------------------------------------------------------------
  if (params_.history_frames > 0)
    for (int idx : touched_) push_history(idx, detected_stamp_[idx] == stamp);

  if (up.detections_ignored > 0)
    up.reason = "dirt_map: " + std::to_string(up.detections_ignored) +
                " detection(s) ignored (non-finite or outside the grid)";
  ++frames_;
  return up;
}

cv::Mat DirtMap::decided_observations() const {
  if (params_.min_observations <= 1) return observations_.clone();
  cv::Mat decided = observations_.clone();
  decided.setTo(0, observations_ < params_.min_observations);
  return decided;
}

cv::Mat DirtMap::common_spots() const {
  cv::Mat common = cv::Mat::zeros(detections_.size(), CV_8U);
  if (params_.common_spot_density <= 0 || detections_.empty()) return common;
  // Each cell's spot: the colours and areas centred within two cells of it, averaged (a
  // detection's footprint reaches a few cells beyond the cell of its centre).
  cv::Mat near_sum, near_count;
  spot_count_.convertTo(near_count, CV_32F);
  cv::boxFilter(spot_sum_, near_sum, -1, {5, 5}, {-1, -1}, false, cv::BORDER_CONSTANT);
  cv::boxFilter(near_count, near_count, -1, {5, 5}, {-1, -1}, false, cv::BORDER_CONSTANT);
  struct Spot {
    int col, row;
    cv::Vec3f colour;
    float area_m2;
  };
  std::vector<Spot> spots;  // the cells with a spot of their own
  for (int row = 0; row < detections_.rows; ++row)
    for (int col = 0; col < detections_.cols; ++col) {
      const int n = spot_count_.at<int>(row, col);
      if (n <= 0) continue;
      const cv::Vec4f mean = spot_sum_.at<cv::Vec4f>(row, col) * (1.0f / n);
      spots.push_back({col, row, {mean[0], mean[1], mean[2]}, mean[3]});
    }
  const cv::Mat decided = decided_observations();
  const double floor_m2 = cv::countNonZero(decided) * grid_.cell * grid_.cell;
  const double needed = params_.common_spot_density * floor_m2;
  if (spots.empty() || needed <= 0) return common;
  const double separation_cells = params_.spot_separation_m / grid_.cell;
  const double separation2 = separation_cells * separation_cells;
  const float distance2 =
      static_cast<float>(params_.spot_colour_distance * params_.spot_colour_distance);
  const auto area_ratio = static_cast<float>(params_.spot_area_ratio);
  for (int row = 0; row < detections_.rows; ++row)
    for (int col = 0; col < detections_.cols; ++col) {
      const float n = near_count.at<float>(row, col);
      if (detections_.at<int>(row, col) == 0 || n <= 0) continue;
      const cv::Vec4f mean = near_sum.at<cv::Vec4f>(row, col) * (1.0f / n);
      const cv::Vec3f colour(mean[0], mean[1], mean[2]);
      const float smallest_similar_area = area_ratio * mean[3];
      int similar = 0;
      for (const Spot& s : spots) {
        const double dc = s.col - col, dr = s.row - row;
        if (dc * dc + dr * dr <= separation2 || s.area_m2 < smallest_similar_area) continue;
        const cv::Vec3f d = s.colour - colour;
        if (d.dot(d) <= distance2 && ++similar >= needed) break;
      }
      if (similar >= needed) common.at<std::uint8_t>(row, col) = 255;
    }
  return common;
}

cv::Mat DirtMap::dirt_detections() const {
  if (params_.common_spot_density <= 0) return detections_.clone();
  cv::Mat counted = detections_.clone();
  counted.setTo(0, common_spots());
  return counted;
}

cv::Mat DirtMap::ratio() const {
  const cv::Mat counted = dirt_detections();
  cv::Mat r(detections_.size(), CV_32F);
  for (int row = 0; row < r.rows; ++row)
    for (int col = 0; col < r.cols; ++col) {
      const int o = observations_.at<int>(row, col);
      r.at<float>(row, col) = o > 0 && o >= params_.min_observations
                                  ? static_cast<float>(counted.at<int>(row, col)) / o
                                  : std::numeric_limits<float>::quiet_NaN();
    }
  return r;
}

cv::Mat DirtMap::history_fraction() const {
  if (params_.history_frames <= 0) return {};
  cv::Mat f(detections_.size(), CV_32F);
  for (int row = 0; row < f.rows; ++row)
    for (int col = 0; col < f.cols; ++col) {
      const size_t idx = static_cast<size_t>(row) * grid_.cols + col;
      const int len = history_len_[idx];
      f.at<float>(row, col) =
          len > 0 ? static_cast<float>(__builtin_popcountll(history_bits_[idx])) / len
                  : std::numeric_limits<float>::quiet_NaN();
    }
  return f;
}

cv::Mat DirtMap::dirty() const {
  cv::Mat d = cv::Mat::zeros(detections_.size(), CV_8U);
  if (params_.history_frames > 0) {
    const cv::Mat f = history_fraction();
    for (int row = 0; row < d.rows; ++row)
      for (int col = 0; col < d.cols; ++col) {
        const float v = f.at<float>(row, col);
        if (v == v && v > params_.history_dirty_fraction) d.at<std::uint8_t>(row, col) = 255;
      }
    return d;
  }
  const cv::Mat counted = dirt_detections();
  for (int row = 0; row < d.rows; ++row)
    for (int col = 0; col < d.cols; ++col) {
      const int o = observations_.at<int>(row, col);
      if (o > 0 && o >= params_.min_observations &&
          counted.at<int>(row, col) >= params_.dirty_ratio * o)
        d.at<std::uint8_t>(row, col) = 255;
    }
  return d;
}

}  // namespace dirtflow::stages
