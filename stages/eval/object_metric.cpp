#include "eval/object_metric.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>

namespace dirtflow::stages {
namespace {

cv::Mat grow(const cv::Mat& mask, int cells) {
  if (cells <= 0) return mask.clone();
  cv::Mat out;
  const int k = 2 * cells + 1;
  cv::dilate(mask, out, cv::Mat::ones(k, k, CV_8U), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
             cv::Scalar(0));
  return out;
}

}  // namespace

std::string to_string(ItemStatus s) {
  switch (s) {
    case ItemStatus::found:
      return "found";
    case ItemStatus::missed:
      return "missed";
    case ItemStatus::not_observed:
      return "not_observed";
    case ItemStatus::outside_grid:
      return "outside_grid";
  }
  return "?";
}

ObjectCounts& ObjectCounts::operator+=(const ObjectCounts& o) {
  items += o.items;
  found += o.found;
  not_observed += o.not_observed;
  outside_grid += o.outside_grid;
  dirty_regions += o.dirty_regions;
  false_alarms += o.false_alarms;
  observed_m2 += o.observed_m2;
  return *this;
}

std::string ObjectMetricParams::validate() const {
  if (tolerance_cells < 0 || tolerance_cells > 1000)
    return "tolerance_cells must be in [0, 1000], got " + std::to_string(tolerance_cells);
  return {};
}

ObjectResult object_metric(const cv::Mat& dirty, const cv::Mat& observations,
                           const DirtLabels& labels, const GridSpec& grid, LabelRaster raster,
                           const ObjectMetricParams& params) {
  if (auto e = params.validate(); !e.empty()) throw std::invalid_argument("object metric: " + e);
  if (grid.empty()) throw std::invalid_argument("object metric: empty grid");
  if (dirty.empty() || observations.empty())
    throw std::invalid_argument("object metric: empty dirty or observation grid");
  if (dirty.channels() != 1 || observations.channels() != 1)
    throw std::invalid_argument("object metric: grids must have one channel");
  if (dirty.size() != observations.size() || dirty.cols != grid.cols || dirty.rows != grid.rows)
    throw std::invalid_argument(
        "object metric: dirty " + std::to_string(dirty.cols) + "x" + std::to_string(dirty.rows) +
        ", observations " + std::to_string(observations.cols) + "x" +
        std::to_string(observations.rows) + " and grid " + std::to_string(grid.cols) + "x" +
        std::to_string(grid.rows) + " differ");
  cv::Mat obs64;
  observations.convertTo(obs64, CV_64F);
  const cv::Mat observed = obs64 > 0;
  const cv::Mat is_dirty = (dirty != 0) & observed;
  const int t = params.tolerance_cells;
  const cv::Mat dirty_near = grow(is_dirty, t);
  const cv::Mat observed_near = grow(observed, t);

  ObjectResult result;
  result.counts.observed_m2 = cv::countNonZero(observed) * grid.cell * grid.cell;
  cv::Mat any_item(grid.rows, grid.cols, CV_8U, cv::Scalar(0));
  for (const auto& label : labels) {
    ItemResult item;
    item.name = label.text;
    item.centre = label.centre.head<2>();
    const cv::Mat footprint = rasterise_labels({label}, grid, raster) > 0;  // throws on NaN
    if (cv::countNonZero(footprint) == 0) {
      item.status = ItemStatus::outside_grid;
      ++result.counts.outside_grid;
    } else if (cv::countNonZero(footprint & observed_near) == 0) {
      item.status = ItemStatus::not_observed;
      ++result.counts.not_observed;
    } else {
      ++result.counts.items;
      if (cv::countNonZero(footprint & dirty_near) > 0) {
        item.status = ItemStatus::found;
        ++result.counts.found;
      } else {
        item.status = ItemStatus::missed;
      }
    }
    any_item |= footprint;
    result.items.push_back(std::move(item));
  }

  // Dirty regions; a region is a false alarm when none of its cells is near an item.
  const cv::Mat near_item = grow(any_item, t);
  cv::Mat regions;
  const int n = cv::connectedComponents(is_dirty, regions, 8, CV_32S);
  result.counts.dirty_regions = n - 1;
  std::vector<char> touches(std::size_t(n), 0);
  for (int r = 0; r < regions.rows; ++r) {
    const int* pr = regions.ptr<int>(r);
    const uchar* pn = near_item.ptr<uchar>(r);
    for (int c = 0; c < regions.cols; ++c)
      if (pr[c] > 0 && pn[c]) touches[std::size_t(pr[c])] = 1;
  }
  for (int i = 1; i < n; ++i)
    if (!touches[std::size_t(i)]) ++result.counts.false_alarms;
  return result;
}

}  // namespace dirtflow::stages
