#include "hough_mask/line_mask.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {

std::string LineMaskParams::validate() const {
  std::ostringstream err;
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!(std::isfinite(canny_low) && canny_low >= 0))
    err << "canny_low must be >= 0 (got " << canny_low << "); ";
  if (!(std::isfinite(canny_high) && canny_high >= canny_low))
    err << "canny_high must be >= canny_low (got " << canny_high << " < " << canny_low << "); ";
  if (canny_aperture != 3 && canny_aperture != 5 && canny_aperture != 7)
    err << "canny_aperture must be 3, 5 or 7 (got " << canny_aperture << "); ";
  if (!finite_pos(rho_px)) err << "rho_px must be > 0 (got " << rho_px << "); ";
  if (!(finite_pos(theta_deg) && theta_deg <= 180))
    err << "theta_deg must be in (0, 180] (got " << theta_deg << "); ";
  if (votes < 1) err << "votes must be >= 1 (got " << votes << "); ";
  if (!(std::isfinite(min_length_px) && min_length_px >= 0))
    err << "min_length_px must be >= 0 (got " << min_length_px << "); ";
  if (!(std::isfinite(max_gap_px) && max_gap_px >= 0))
    err << "max_gap_px must be >= 0 (got " << max_gap_px << "); ";
  if (thickness_px < 1 || thickness_px > 255)
    err << "thickness_px must be in [1, 255] (got " << thickness_px << "); ";
  if (!(min_alignment >= 0 && min_alignment <= 1))
    err << "min_alignment must be in [0, 1] (got " << min_alignment << "); ";
  if (!(alignment_tolerance_deg > 0 && alignment_tolerance_deg <= 90))
    err << "alignment_tolerance_deg must be in (0, 90] (got " << alignment_tolerance_deg << "); ";
  if (!(detect_scale > 0 && detect_scale <= 1))
    err << "detect_scale must be in (0, 1] (got " << detect_scale << "); ";
  std::string s = err.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

std::vector<cv::Vec4i> detect_lines(const cv::Mat& image, const LineMaskParams& params,
                                    LineMaskWorkspace& ws) {
  if (const std::string e = params.validate(); !e.empty())
    throw std::invalid_argument("hough_mask: invalid parameters: " + e);
  if (image.empty()) throw std::invalid_argument("hough_mask: the input image is empty");
  switch (image.type()) {
    case CV_8UC1:
      ws.grey = image;  // shares the buffer; Canny only reads it
      break;
    case CV_8UC3:
      cv::cvtColor(image, ws.grey, cv::COLOR_BGR2GRAY);
      break;
    case CV_8UC4:
      cv::cvtColor(image, ws.grey, cv::COLOR_BGRA2GRAY);
      break;
    default:
      throw std::invalid_argument(
          "hough_mask: the input image must be CV_8UC1, CV_8UC3 or CV_8UC4 (got type " +
          std::to_string(image.type()) + ")");
  }
  const double scale = params.detect_scale;
  const cv::Mat* grey = &ws.grey;
  if (scale < 1) {
    cv::resize(ws.grey, ws.grey_scaled, cv::Size(), scale, scale, cv::INTER_AREA);
    grey = &ws.grey_scaled;
  }
  cv::Canny(*grey, ws.edges, params.canny_low, params.canny_high, params.canny_aperture);
  std::vector<cv::Vec4i> lines;
  // The Hough transform's lengths and votes, given in full-resolution pixels, shrink with it.
  const int votes = std::max(1, static_cast<int>(std::lround(params.votes * scale)));
  cv::HoughLinesP(ws.edges, lines, params.rho_px, params.theta_deg * CV_PI / 180.0, votes,
                  params.min_length_px * scale, params.max_gap_px * scale);
  if (params.min_alignment > 0 && !lines.empty()) {
    // The same Sobel aperture as Canny's, so "edge" and "its gradient" agree.
    cv::Sobel(*grey, ws.gradient_x, CV_16S, 1, 0, params.canny_aperture);
    cv::Sobel(*grey, ws.gradient_y, CV_16S, 0, 1, params.canny_aperture);
    std::erase_if(lines, [&](const cv::Vec4i& l) {
      return edge_alignment(l, ws.edges, ws.gradient_x, ws.gradient_y,
                            params.alignment_tolerance_deg) < params.min_alignment;
    });
  }
  if (scale < 1) {
    // Pixel centres: full-resolution x = (scaled x + 0.5) / scale - 0.5.
    auto to_full = [&](int v) { return static_cast<int>(std::lround((v + 0.5) / scale - 0.5)); };
    for (cv::Vec4i& l : lines) l = {to_full(l[0]), to_full(l[1]), to_full(l[2]), to_full(l[3])};
  }
  // Drop the reference to the caller's image so the workspace does not keep it alive.
  if (image.type() == CV_8UC1) ws.grey = cv::Mat();
  return lines;
}

double edge_alignment(const cv::Vec4i& segment, const cv::Mat& edges, const cv::Mat& gradient_x,
                      const cv::Mat& gradient_y, double tolerance_deg) {
  const double dx = segment[2] - segment[0], dy = segment[3] - segment[1];
  const double length = std::hypot(dx, dy);
  if (length == 0) return 0.0;
  const double ux = dx / length, uy = dy / length;  // along the segment
  // Aligned: the gradient's component along the segment is at most sin(tolerance) of it.
  const double max_along = std::sin(tolerance_deg * CV_PI / 180.0);
  // One step across the segment (the axis closest to its normal): the pixel beside it.
  const int across_x = std::abs(uy) >= std::abs(ux) ? 1 : 0, across_y = 1 - across_x;
  auto aligned_edge_at = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= edges.cols || y >= edges.rows || edges.at<uchar>(y, x) == 0)
      return false;
    const double gx = gradient_x.at<short>(y, x), gy = gradient_y.at<short>(y, x);
    const double magnitude = std::hypot(gx, gy);
    return magnitude > 0 && std::abs(gx * ux + gy * uy) <= max_along * magnitude;
  };
  cv::LineIterator it(edges, {segment[0], segment[1]}, {segment[2], segment[3]}, 8);
  int aligned = 0;
  for (int i = 0; i < it.count; ++i, ++it) {
    const cv::Point p = it.pos();
    if (aligned_edge_at(p.x, p.y) || aligned_edge_at(p.x + across_x, p.y + across_y) ||
        aligned_edge_at(p.x - across_x, p.y - across_y))
      ++aligned;
  }
  return it.count > 0 ? double(aligned) / it.count : 0.0;
}

namespace {
void draw_lines(cv::Mat& img, const std::vector<cv::Vec4i>& lines, int thickness,
                const cv::Scalar& value) {
  for (const cv::Vec4i& l : lines)
    cv::line(img, {l[0], l[1]}, {l[2], l[3]}, value, thickness, cv::LINE_8);
}
void check_thickness(int thickness_px) {
  if (thickness_px < 1 || thickness_px > 255)
    throw std::invalid_argument("hough_mask: thickness_px must be in [1, 255] (got " +
                                std::to_string(thickness_px) + ")");
}
}  // namespace

void paint_out_lines(cv::Mat& saliency, const std::vector<cv::Vec4i>& lines, int thickness_px) {
  if (saliency.empty()) throw std::invalid_argument("hough_mask: the saliency image is empty");
  if (saliency.type() != CV_32FC1)
    throw std::invalid_argument("hough_mask: the saliency image must be CV_32FC1 (got type " +
                                std::to_string(saliency.type()) + ")");
  check_thickness(thickness_px);
  draw_lines(saliency, lines, thickness_px, cv::Scalar(0.0));
}

void line_mask(cv::Size size, const std::vector<cv::Vec4i>& lines, int thickness_px,
               cv::Mat& mask) {
  if (size.width <= 0 || size.height <= 0)
    throw std::invalid_argument("hough_mask: line mask size must be positive");
  check_thickness(thickness_px);
  mask.create(size, CV_8UC1);
  mask.setTo(0);
  draw_lines(mask, lines, thickness_px, cv::Scalar(255));
}

cv::Mat line_mask(cv::Size size, const std::vector<cv::Vec4i>& lines, int thickness_px) {
  cv::Mat m;
  line_mask(size, lines, thickness_px, m);
  return m;
}

std::vector<cv::Vec4i> remove_lines(const cv::Mat& image, cv::Mat& saliency,
                                    const LineMaskParams& params, LineMaskWorkspace& ws) {
  if (!image.empty() && !saliency.empty() && image.size() != saliency.size())
    throw std::invalid_argument("hough_mask: image (" + std::to_string(image.cols) + "x" +
                                std::to_string(image.rows) + ") and saliency (" +
                                std::to_string(saliency.cols) + "x" +
                                std::to_string(saliency.rows) + ") differ in size");
  std::vector<cv::Vec4i> lines = detect_lines(image, params, ws);
  paint_out_lines(saliency, lines, params.thickness_px);
  return lines;
}

}  // namespace dirtflow::stages
