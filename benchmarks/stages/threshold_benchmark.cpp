#include "threshold/dirt_blobs.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

namespace ds = dirtflow::stages;

// Normalised saliency of a floor: low noise plus `blobs` dirt spots of 3-8 px radius; with
// `ring_test` 1, each blob's colour against its floor ring too (describe_colour), with 2 the
// bounded-spot test (spot_reach_px 20), on a grey noise floor.
static void BM_Threshold_FindBlobs(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int n = static_cast<int>(state.range(2));
  const int ring_test = static_cast<int>(state.range(3));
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
  p.describe_colour = ring_test == 1;
  if (ring_test == 2) p.spot_reach_px = 20;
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
    ->ArgNames({"width", "height", "blobs", "ring_test"})
    ->Args({640, 480, 20, 0})
    ->Args({900, 900, 20, 0})
    ->Args({900, 900, 20, 1})
    ->Args({900, 900, 100, 1})
    ->Args({900, 900, 20, 2})
    ->Args({900, 900, 100, 2})
    ->Unit(benchmark::kMicrosecond);
