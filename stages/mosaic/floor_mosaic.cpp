#include "mosaic/floor_mosaic.h"

#include <dirtflow/rgbd.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {

std::optional<MosaicBlend> parse_mosaic_blend(std::string_view s) {
  if (s == "latest") return MosaicBlend::latest;
  if (s == "average") return MosaicBlend::average;
  return std::nullopt;
}
std::string to_string(MosaicBlend b) { return b == MosaicBlend::latest ? "latest" : "average"; }

std::string FloorMosaicParams::validate() const {
  std::ostringstream err;
  if (!(std::isfinite(pixels_per_metre) && pixels_per_metre > 0 && pixels_per_metre <= 1000))
    err << "pixels_per_metre must be in (0, 1000] (got " << pixels_per_metre << "); ";
  if (!grow_to_fit && extent.empty()) err << "extent must be non-empty when grow_to_fit is false; ";
  if (!extent.empty() &&
      !(std::isfinite(extent.cell) && extent.cell > 0 && extent.origin.allFinite()))
    err << "extent.cell must be > 0 and extent.origin finite; ";
  if (!(std::isfinite(grow_margin_m) && grow_margin_m >= 0))
    err << "grow_margin_m must be >= 0 (got " << grow_margin_m << "); ";
  if (!(std::isfinite(max_extent_m) && max_extent_m > 0))
    err << "max_extent_m must be > 0 (got " << max_extent_m << "); ";
  std::string s = err.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

FloorMosaic::FloorMosaic(const FloorMosaicParams& params) : params_(params) {
  if (const std::string e = params_.validate(); !e.empty())
    throw std::invalid_argument("mosaic: invalid parameters: " + e);
  if (!params_.extent.empty()) {
    const double ppm = params_.pixels_per_metre;
    reallocate(
        params_.extent.origin,
        cv::Size(static_cast<int>(std::ceil(params_.extent.cols * params_.extent.cell * ppm)),
                 static_cast<int>(std::ceil(params_.extent.rows * params_.extent.cell * ppm))),
        0, 0);
  }
}

void FloorMosaic::reallocate(const Eigen::Vector2d& origin, cv::Size size, int su, int sv) {
  const cv::Mat old_latest = latest_, old_sum = sum_, old_count = count_, old_cov = coverage_;
  origin_ = origin;
  coverage_ = cv::Mat::zeros(size, CV_8UC1);
  if (params_.blend == MosaicBlend::latest) {
    latest_ = cv::Mat::zeros(size, CV_8UC3);
  } else {
    sum_ = cv::Mat::zeros(size, CV_32FC3);
    count_ = cv::Mat::zeros(size, CV_32FC1);
  }
  if (old_cov.empty()) return;
  const cv::Rect roi(su, sv, old_cov.cols, old_cov.rows);
  old_cov.copyTo(coverage_(roi));
  if (params_.blend == MosaicBlend::latest) {
    old_latest.copyTo(latest_(roi));
  } else {
    old_sum.copyTo(sum_(roi));
    old_count.copyTo(count_(roi));
  }
}

bool FloorMosaic::include(double minx, double miny, double maxx, double maxy) {
  if (!params_.grow_to_fit) return true;
  const double ppm = params_.pixels_per_metre, m = params_.grow_margin_m;
  Eigen::Vector2d origin;
  cv::Size size;
  int su = 0, sv = 0;
  if (coverage_.empty()) {
    origin = {std::floor((minx - m) * ppm) / ppm, std::floor((miny - m) * ppm) / ppm};
    size = {static_cast<int>(std::ceil((maxx + m - origin.x()) * ppm)),
            static_cast<int>(std::ceil((maxy + m - origin.y()) * ppm))};
  } else {
    const double x1 = origin_.x() + coverage_.cols / ppm, y1 = origin_.y() + coverage_.rows / ppm;
    if (minx >= origin_.x() && miny >= origin_.y() && maxx <= x1 && maxy <= y1) return true;
    if (minx < origin_.x()) su = static_cast<int>(std::ceil((origin_.x() - (minx - m)) * ppm));
    if (miny < origin_.y()) sv = static_cast<int>(std::ceil((origin_.y() - (miny - m)) * ppm));
    const int eu = maxx > x1 ? static_cast<int>(std::ceil((maxx + m - x1) * ppm)) : 0;
    const int ev = maxy > y1 ? static_cast<int>(std::ceil((maxy + m - y1) * ppm)) : 0;
    origin = origin_ - Eigen::Vector2d(su, sv) / ppm;
    size = {coverage_.cols + su + eu, coverage_.rows + sv + ev};
  }
  if (size.width / ppm > params_.max_extent_m || size.height / ppm > params_.max_extent_m)
    return false;
  reallocate(origin, size, su, sv);
  return true;
}

std::string FloorMosaic::add(const cv::Mat& bgr, const cv::Mat& valid, const BirdseyeMapping& m) {
  if (bgr.empty()) return "mosaic: the bird's-eye image is empty; frame ignored";
  if (bgr.type() != CV_8UC3) return "mosaic: the bird's-eye image must be CV_8UC3; frame ignored";
  if (bgr.size() != m.size)
    return "mosaic: bird's-eye image size differs from the mapping; frame ignored";
  if (!valid.empty() && (valid.type() != CV_8UC1 || valid.size() != bgr.size()))
    return "mosaic: valid mask must be CV_8UC1 of the image size; frame ignored";
  if (!is_valid_pose(m.world_from_camera) || !m.plane_rotation.allFinite() ||
      !m.plane_origin.allFinite() || !m.view_centre.allFinite() ||
      !(std::isfinite(m.pixels_per_metre) && m.pixels_per_metre > 0))
    return "mosaic: mapping or pose is not finite; frame ignored";
  const Eigen::Vector3d n_w = m.world_from_camera.linear() * m.plane_rotation.col(2);
  const Eigen::Vector3d p0 = m.world_from_camera * m.plane_origin;
  if (std::abs(n_w.z()) < 0.1) return "mosaic: the floor plane is nearly vertical; frame ignored";

  // World box of the view.
  double minx = std::numeric_limits<double>::infinity(), miny = minx, maxx = -minx, maxy = -minx;
  const double w = m.size.width - 0.5, h = m.size.height - 0.5;
  for (const auto& px : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(w, -0.5),
                         Eigen::Vector2d(w, h), Eigen::Vector2d(-0.5, h)}) {
    const Eigen::Vector3d p = m.pixel_to_world(px);
    minx = std::min(minx, p.x());
    maxx = std::max(maxx, p.x());
    miny = std::min(miny, p.y());
    maxy = std::max(maxy, p.y());
  }
  if (!include(minx, miny, maxx, maxy))
    return "mosaic: the mosaic would grow beyond max_extent_m; frame ignored";

  const double ppm = params_.pixels_per_metre;
  const int u0 = std::max(0, static_cast<int>(std::floor((minx - origin_.x()) * ppm)));
  const int v0 = std::max(0, static_cast<int>(std::floor((miny - origin_.y()) * ppm)));
  const int u1 =
      std::min(coverage_.cols, static_cast<int>(std::ceil((maxx - origin_.x()) * ppm)) + 1);
  const int v1 =
      std::min(coverage_.rows, static_cast<int>(std::ceil((maxy - origin_.y()) * ppm)) + 1);
  if (u1 <= u0 || v1 <= v0) return {};  // view outside a fixed mosaic
  const cv::Rect roi(u0, v0, u1 - u0, v1 - v0);

  // Mosaic px (u, v) of the ROI -> world (x, y) -> floor z -> bird's-eye px: affine.
  auto to_px = [&](double u, double v) {
    const double x = origin_.x() + (u0 + u + 0.5) / ppm, y = origin_.y() + (v0 + v + 0.5) / ppm;
    const double z = p0.z() - (n_w.x() * (x - p0.x()) + n_w.y() * (y - p0.y())) / n_w.z();
    return m.world_to_pixel(Eigen::Vector3d(x, y, z));
  };
  const Eigen::Vector2d a = to_px(0, 0), du = to_px(1, 0) - a, dv = to_px(0, 1) - a;
  const cv::Matx23d M(du.x(), dv.x(), a.x(), du.y(), dv.y(), a.y());

  cv::warpAffine(bgr, warped_, M, roi.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT);
  if (valid.empty()) {
    valid_u8_.create(bgr.size(), CV_8UC1);
    valid_u8_.setTo(255);
  } else {
    cv::compare(valid, 0, valid_u8_, cv::CMP_NE);  // 0 / 255
  }
  cv::warpAffine(valid_u8_, warped_mask_, M, roi.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar(0));
  // Fully inside the valid floor only.
  cv::compare(warped_mask_, 255, warped_mask_, cv::CMP_EQ);

  if (params_.blend == MosaicBlend::latest) {
    cv::Mat dst = latest_(roi);
    warped_.copyTo(dst, warped_mask_);
  } else {
    cv::Mat s = sum_(roi), c = count_(roi);
    cv::accumulate(warped_, s, warped_mask_);
    cv::add(c, cv::Scalar(1.0), c, warped_mask_);
  }
  cv::Mat cov = coverage_(roi);
  cov.setTo(255, warped_mask_);
  return {};
}

cv::Mat FloorMosaic::image() const {
  if (params_.blend == MosaicBlend::latest) return latest_;
  cv::Mat out = cv::Mat::zeros(coverage_.size(), CV_8UC3);
  for (int r = 0; r < out.rows; ++r) {
    const cv::Vec3f* s = sum_.ptr<cv::Vec3f>(r);
    const float* c = count_.ptr<float>(r);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(r);
    for (int k = 0; k < out.cols; ++k)
      if (c[k] > 0)
        o[k] = cv::Vec3b(cv::saturate_cast<uchar>(s[k][0] / c[k]),
                         cv::saturate_cast<uchar>(s[k][1] / c[k]),
                         cv::saturate_cast<uchar>(s[k][2] / c[k]));
  }
  return out;
}

}  // namespace dirtflow::stages
