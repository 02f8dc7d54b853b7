#include "hough_mask/line_mask.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

namespace ds = dirtflow::stages;

namespace {
// A tiled floor: noisy grey with dark grooves every 100 px, as a warped bird's-eye image.
cv::Mat tiled_floor(int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(img, cv::RNG::NORMAL, cv::Scalar::all(150), cv::Scalar::all(12));
  for (int x = 50; x < w; x += 100) cv::line(img, {x, 0}, {x, h - 1}, cv::Scalar::all(60), 3);
  for (int y = 50; y < h; y += 100) cv::line(img, {0, y}, {w - 1, y}, cv::Scalar::all(60), 3);
  return img;
}
}  // namespace

static void BM_HoughMask_DetectAndPaint(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const cv::Mat img = tiled_floor(w, h);
  const cv::Mat sal0(h, w, CV_32FC1, cv::Scalar(0.1f));
  cv::Mat sal = sal0.clone();
  ds::LineMaskWorkspace ws;
  const ds::LineMaskParams p;
  if (ds::detect_lines(img, p, ws).empty()) {
    state.SkipWithError("setup: no lines found");
    return;
  }
  size_t lines = 0;
  for (auto _ : state) {
    const auto l = ds::remove_lines(img, sal, p, ws);
    lines = l.size();
    benchmark::DoNotOptimize(sal.data);
  }
  state.counters["lines"] = static_cast<double>(lines);
  state.counters["frames_per_s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HoughMask_DetectAndPaint)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Args({900, 900})
    ->Unit(benchmark::kMillisecond);
