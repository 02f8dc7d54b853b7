#include "threshold/dirt_blobs.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

namespace ds = dirtflow::stages;

// Normalised saliency of a floor: low noise plus `blobs` dirt spots of 3-8 px radius; with
// `describe` 1, each blob's colour against its floor ring too (describe_colour), on a grey
// noise floor.
static void BM_Threshold_FindBlobs(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int n = static_cast<int>(state.range(2));
  const bool describe = state.range(3) != 0;
  cv::Mat d(h, w, CV_32FC1);
  cv::RNG rng(3);
  rng.fill(d, cv::RNG::UNIFORM, 0.0, 0.12);
  for (int i = 0; i < n; ++i)
    cv::circle(d, {rng.uniform(10, w - 10), rng.uniform(10, h - 10)}, rng.uniform(3, 8),
               cv::Scalar(rng.uniform(0.3, 1.0)), cv::FILLED);
  const cv::Mat valid(h, w, CV_8UC1, cv::Scalar(255));
  cv::Mat bgr(h, w, CV_8UC3);
  rng.fill(bgr, cv::RNG::NORMAL, 128.0, 10.0);
  ds::DirtThresholdWorkspace ws;
  ds::DirtThresholdParams p;
  p.describe_colour = describe;
  size_t found = 0;
  for (auto _ : state) {
    const auto blobs = ds::find_dirt_blobs(d, valid, p, ws, bgr);
    found = blobs.size();
    benchmark::DoNotOptimize(blobs.data());
  }
  state.counters["blobs"] = static_cast<double>(found);
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Threshold_FindBlobs)
    ->ArgNames({"width", "height", "blobs", "describe"})
    ->Args({640, 480, 20, 0})
    ->Args({900, 900, 20, 0})
    ->Args({900, 900, 20, 1})
    ->Args({900, 900, 100, 1})
    ->Unit(benchmark::kMicrosecond);
