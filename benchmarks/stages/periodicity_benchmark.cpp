// Periodic texture suppression on a 640x480 bird's-eye view (300 px/m): the period estimate
// (grey, resize, two autocorrelations by DFT), the per-spot twin test, and both together, on a
// tiled floor (periods found, every spot tested) and on a floor that does not repeat.
#include "periodicity/periodic_texture.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace ds = dirtflow::stages;

namespace {

constexpr double kPixelsPerMetre = 300.0;

// Tiles of 16 cm with dark grout (tiled = true), or blurred grain that does not repeat.
cv::Mat floor_view(bool tiled) {
  cv::Mat grain(480, 640, CV_32F);
  cv::RNG(5).fill(grain, cv::RNG::NORMAL, 140.0, tiled ? 10.0 : 25.0);
  cv::GaussianBlur(grain, grain, cv::Size(), 1.5);
  if (tiled)
    for (int y = 0; y < grain.rows; ++y)
      for (int x = 0; x < grain.cols; ++x)
        if ((x + 7) % 48 < 3 || (y + 7) % 48 < 3) grain.at<float>(y, x) = 80.f;
  cv::Mat grey, bgr;
  grain.convertTo(grey, CV_8U);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// Evidence like a busy floor's: smooth noise with a spot at every grout crossing.
cv::Mat evidence_map() {
  cv::Mat e(480, 640, CV_32F);
  cv::RNG(9).fill(e, cv::RNG::UNIFORM, 0.0, 0.12);
  cv::GaussianBlur(e, e, cv::Size(), 4.0);
  for (int y = 41; y < e.rows; y += 48)
    for (int x = 41; x < e.cols; x += 48) cv::circle(e, {x, y}, 4, cv::Scalar(0.3), cv::FILLED);
  return e;
}

void BM_PeriodicTexture(benchmark::State& state) {
  const bool tiled = state.range(0) != 0;
  const int part = int(state.range(1));  // 0 estimate, 1 suppress, 2 both
  const cv::Mat view = floor_view(tiled);
  const cv::Mat valid(view.size(), CV_8U, cv::Scalar(255));
  const cv::Mat evidence = evidence_map();
  const ds::PeriodicTextureParams params;
  ds::PeriodicTextureWorkspace ws;
  const auto periods = ds::estimate_floor_periods(view, valid, kPixelsPerMetre, params, ws);
  for (auto _ : state) {
    if (part == 0 || part == 2) {
      auto p = ds::estimate_floor_periods(view, valid, kPixelsPerMetre, params, ws);
      benchmark::DoNotOptimize(p.data());
    }
    if (part == 1 || part == 2) {
      cv::Mat out =
          ds::suppress_periodic_texture(evidence, valid, periods, kPixelsPerMetre, params, ws);
      benchmark::DoNotOptimize(out.data);
    }
  }
  static const char* parts[] = {"estimate", "suppress", "both"};
  state.SetLabel(std::string(tiled ? "tiled" : "grain") + " " + parts[part] + ", " +
                 std::to_string(periods.size()) + " periods");
}

}  // namespace

BENCHMARK(BM_PeriodicTexture)->ArgsProduct({{1, 0}, {0, 1, 2}})->Unit(benchmark::kMillisecond);
