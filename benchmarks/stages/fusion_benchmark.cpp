#include "fusion/evidence_fusion.h"

#include <benchmark/benchmark.h>

namespace ds = dirtflow::stages;

static void BM_Fusion(benchmark::State& state) {
  cv::Mat a(480, 640, CV_32F), b(480, 640, CV_32F);
  cv::RNG rng(1);
  rng.fill(a, cv::RNG::UNIFORM, 0.0, 0.3);
  rng.fill(b, cv::RNG::UNIFORM, 0.0, 0.3);
  const auto mode = static_cast<ds::FusionMode>(state.range(0));
  for (auto _ : state) {
    cv::Mat f = ds::fuse_evidence({a, b}, {}, mode);
    benchmark::DoNotOptimize(f.data);
  }
  state.SetLabel(ds::to_string(mode));
}
BENCHMARK(BM_Fusion)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
