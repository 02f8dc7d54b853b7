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

// Busy speckle (2x2 px grains, as granite or roughcast seen sharply) with one groove: the
// plain Hough transform finds ~1000 random segments in it.
cv::Mat speckled_floor(int w, int h) {
  cv::Mat grains(h / 2, w / 2, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(grains, cv::RNG::UNIFORM, 40, 220);
  cv::Mat grey, bgr;
  cv::resize(grains, grey, {w, h}, 0, 0, cv::INTER_NEAREST);
  grey(cv::Rect(0, h / 2 - 1, w, 3)).setTo(0);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// The default graph's line settings, with min_alignment given in percent.
ds::LineMaskParams default_graph_params(int min_alignment_percent) {
  ds::LineMaskParams p;
  p.canny_low = 40;
  p.canny_high = 90;
  p.min_length_px = 60;
  p.thickness_px = 7;
  p.min_alignment = min_alignment_percent / 100.0;
  return p;
}
}  // namespace

// The reference's settings on the tiled floor.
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
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HoughMask_DetectAndPaint)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Args({900, 900})
    ->Unit(benchmark::kMillisecond);

// The default graph's settings at 640x480, with and without the edge-alignment test.
static void BM_HoughMask_Default(benchmark::State& state) {
  const cv::Mat img = state.range(0) == 0 ? tiled_floor(640, 480) : speckled_floor(640, 480);
  const ds::LineMaskParams p = default_graph_params(static_cast<int>(state.range(1)));
  cv::Mat sal(480, 640, CV_32FC1, cv::Scalar(0.1f));
  ds::LineMaskWorkspace ws;
  size_t lines = 0;
  for (auto _ : state) {
    lines = ds::remove_lines(img, sal, p, ws).size();
    benchmark::DoNotOptimize(sal.data);
  }
  state.counters["lines"] = static_cast<double>(lines);
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HoughMask_Default)
    ->ArgNames({"speckled", "min_alignment_percent"})
    ->Args({0, 0})
    ->Args({0, 50})
    ->Args({1, 0})
    ->Args({1, 50})
    ->Unit(benchmark::kMillisecond);

// The default graph's settings on a 900 x 900 view (300 px/m, 3 m), the lines looked for at
// full and at half scale (detect_scale 1 / 0.5). These floors' pixel noise gives Canny edges
// everywhere at 40/90, far more than a rendered view has, and the downscale averages most of it
// away: the gap here is much wider than in the graph (pipeline_benchmark's lines_ms).
static void BM_HoughMask_DefaultScale(benchmark::State& state) {
  const cv::Mat img = state.range(0) == 0 ? tiled_floor(900, 900) : speckled_floor(900, 900);
  ds::LineMaskParams p = default_graph_params(50);
  p.detect_scale = static_cast<double>(state.range(1)) / 100.0;
  ds::LineMaskWorkspace ws;
  size_t lines = 0;
  cv::Mat mask;
  for (auto _ : state) {
    const auto found = ds::detect_lines(img, p, ws);
    ds::line_mask(img.size(), found, p.thickness_px, mask);
    lines = found.size();
    benchmark::DoNotOptimize(mask.data);
  }
  state.counters["lines"] = static_cast<double>(lines);
}
BENCHMARK(BM_HoughMask_DefaultScale)
    ->ArgNames({"speckled", "scale_percent"})
    ->Args({0, 100})
    ->Args({0, 50})
    ->Args({1, 100})
    ->Args({1, 50})
    ->Unit(benchmark::kMillisecond);
