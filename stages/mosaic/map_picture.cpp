#include "mosaic/map_picture.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace dirtflow::stages {

cv::Point2d picture_pixel(const GridSpec& g, double ppm, double x, double y) {
  return {(x - g.origin.x()) * ppm - 0.5, (y - g.origin.y()) * ppm - 0.5};
}

namespace {

// Blend `colour` into img where mask != 0 with weight alpha.
void blend_where(cv::Mat& img, const cv::Mat& mask, const cv::Scalar& colour, double alpha) {
  for (int r = 0; r < img.rows; ++r) {
    cv::Vec3b* p = img.ptr<cv::Vec3b>(r);
    const uchar* m = mask.ptr<uchar>(r);
    for (int c = 0; c < img.cols; ++c)
      if (m[c])
        for (int k = 0; k < 3; ++k)
          p[c][k] = cv::saturate_cast<uchar>((1 - alpha) * p[c][k] + alpha * colour[k]);
  }
}

}  // namespace

cv::Mat render_map_picture(const FloorMosaic* mosaic, const MapLayers& L, const DirtLabels& labels,
                           const MapPictureOptions& o) {
  if (L.grid.empty()) throw std::invalid_argument("map_picture: the grid is empty");
  if (!(std::isfinite(o.pixels_per_metre) && o.pixels_per_metre > 0 && o.pixels_per_metre <= 1000))
    throw std::invalid_argument("map_picture: pixels_per_metre must be in (0, 1000]");
  const cv::Size cells(L.grid.cols, L.grid.rows);
  if (L.observations.size() != cells || L.observations.type() != CV_32S)
    throw std::invalid_argument("map_picture: observations must be CV_32S of the grid size");
  if (L.dirty.size() != cells || L.dirty.type() != CV_8U)
    throw std::invalid_argument("map_picture: dirty must be CV_8U of the grid size");
  const double ppm = o.pixels_per_metre;
  const cv::Size area(static_cast<int>(std::lround(L.grid.cols * L.grid.cell * ppm)),
                      static_cast<int>(std::lround(L.grid.rows * L.grid.cell * ppm)));
  if (area.width <= 0 || area.height <= 0 || area.area() > 100'000'000)
    throw std::invalid_argument("map_picture: picture size out of range; change pixels_per_metre");

  cv::Mat map(area, CV_8UC3, o.background);
  // 1. The floor mosaic, resampled into the grid's extent.
  if (mosaic && !mosaic->empty()) {
    const double s = mosaic->pixels_per_metre() / ppm;
    // picture px (u, v) centre -> world -> mosaic px.
    const double tx =
        (L.grid.origin.x() - mosaic->origin().x()) * mosaic->pixels_per_metre() + 0.5 * s - 0.5;
    const double ty =
        (L.grid.origin.y() - mosaic->origin().y()) * mosaic->pixels_per_metre() + 0.5 * s - 0.5;
    const cv::Matx23d M(s, 0, tx, 0, s, ty);
    cv::Mat img, cov;
    cv::warpAffine(mosaic->image(), img, M, area, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT);
    cv::warpAffine(mosaic->coverage(), cov, M, area, cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar(0));
    img.copyTo(map, cov);
  }
  // 2. Never observed cells greyed, 3. dirty cells red.
  cv::Mat unobserved, unobserved_px, dirty_px;
  cv::compare(L.observations, 0, unobserved, cv::CMP_LE);
  cv::resize(unobserved, unobserved_px, area, 0, 0, cv::INTER_NEAREST);
  blend_where(map, unobserved_px, o.unobserved_colour, o.unobserved_blend);
  cv::Mat dirty_bin;
  cv::compare(L.dirty, 0, dirty_bin, cv::CMP_NE);
  cv::resize(dirty_bin, dirty_px, area, 0, 0, cv::INTER_NEAREST);
  blend_where(map, dirty_px, o.dirty_colour, o.dirty_alpha);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(dirty_px, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(map, contours, -1, o.dirty_colour, 2, cv::LINE_8);
  // 4. Ground truth.
  for (const DirtLabel& l : labels) {
    std::vector<cv::Point> poly;
    for (const auto& c : l.corners()) {
      const cv::Point2d p = picture_pixel(L.grid, ppm, c.x(), c.y());
      poly.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    }
    cv::polylines(map, poly, true, o.label_colour, 2, cv::LINE_8);
  }
  if (o.north_up) cv::flip(map, map, 0);
  if (!o.legend) return map;

  // 5. Footer: legend and scale bar.
  const int width = std::max(area.width, 440);
  cv::Mat out(area.height + o.footer_px, width, CV_8UC3, cv::Scalar(255, 255, 255));
  map.copyTo(out(cv::Rect(0, 0, area.width, area.height)));
  const int y = area.height + 20, font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0);
  auto swatch = [&](int x, const cv::Scalar& fill, const cv::Scalar& edge, const char* text) {
    cv::rectangle(out, cv::Rect(x, y - 10, 14, 14), fill, cv::FILLED);
    cv::rectangle(out, cv::Rect(x, y - 10, 14, 14), edge, 2);
    cv::putText(out, text, {x + 20, y + 2}, font, 0.45, black, 1, cv::LINE_AA);
  };
  swatch(8, o.dirty_colour, o.dirty_colour, "dirty");
  swatch(90, cv::Scalar(255, 255, 255), o.label_colour, "ground truth");
  swatch(220, o.unobserved_colour, o.unobserved_colour, "never observed");
  // Scale bar: the largest of 1-2-5 x 10^k metres not wider than a quarter of the picture.
  double len = 0.01;
  for (double base = 0.01; base <= 1000; base *= 10)
    for (double f : {1.0, 2.0, 5.0})
      if (base * f * ppm <= width / 4.0) len = base * f;
  const int bar = static_cast<int>(std::lround(len * ppm));
  const int by = area.height + 42;
  cv::line(out, {8, by}, {8 + bar, by}, black, 3);
  cv::line(out, {8, by - 5}, {8, by + 5}, black, 1);
  cv::line(out, {8 + bar, by - 5}, {8 + bar, by + 5}, black, 1);
  char text[64];
  if (len < 1)
    std::snprintf(text, sizeof text, "%g cm   (cell %g cm)", len * 100, L.grid.cell * 100);
  else
    std::snprintf(text, sizeof text, "%g m   (cell %g cm)", len, L.grid.cell * 100);
  cv::putText(out, text, {16 + bar, by + 5}, font, 0.45, black, 1, cv::LINE_AA);
  return out;
}

cv::Mat render_map_picture(const FloorMosaic& mosaic, const DirtMap& map, const DirtLabels& labels,
                           const MapPictureOptions& options) {
  MapLayers layers{map.grid(), map.decided_observations(), map.dirty()};
  return render_map_picture(&mosaic, layers, labels, options);
}

}  // namespace dirtflow::stages
