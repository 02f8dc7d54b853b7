#include "threshold/dirt_blobs.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

namespace ds = dirtflow::stages;

// Normalised saliency of a floor: low noise plus `blobs` dirt spots of 3-8 px radius.
static void BM_Threshold_FindBlobs(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int n = static_cast<int>(state.range(2));
  cv::Mat d(h, w, CV_32FC1);
  cv::RNG rng(3);
  rng.fill(d, cv::RNG::UNIFORM, 0.0, 0.12);
  for (int i = 0; i < n; ++i)
    cv::circle(d, {rng.uniform(10, w - 10), rng.uniform(10, h - 10)}, rng.uniform(3, 8),
               cv::Scalar(rng.uniform(0.3, 1.0)), cv::FILLED);
  const cv::Mat valid(h, w, CV_8UC1, cv::Scalar(255));
  ds::DirtThresholdWorkspace ws;
  const ds::DirtThresholdParams p;
  size_t found = 0;
  for (auto _ : state) {
    const auto blobs = ds::find_dirt_blobs(d, valid, p, ws);
    found = blobs.size();
    benchmark::DoNotOptimize(blobs.data());
  }
  state.counters["blobs"] = static_cast<double>(found);
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Threshold_FindBlobs)
    ->ArgNames({"width", "height", "blobs"})
    ->Args({640, 480, 20})
    ->Args({900, 900, 20})
    ->Unit(benchmark::kMicrosecond);
