// Synthetic scene renderer: frames per second generated in-process on one core, and the
// one-off cost of building a scene (texture with dirt, illumination, mip pyramid).
#include "synth/synthetic_scene.h"

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include <memory>

using namespace dirtflow::stages;

namespace {

SynthParams params_for(const benchmark::State& state) {
  SynthParams p;
  p.width = static_cast<int>(state.range(0));
  p.height = static_cast<int>(state.range(1));
  p.fx = p.fy = 525.0 * p.width / 640.0;
  p.cx = (p.width - 1) / 2.0;
  p.cy = (p.height - 1) / 2.0;
  p.floor = static_cast<FloorType>(state.range(2));
  return p;
}

// Rendering a sequence (what a graph's source node does), one thread, buffers reused.
void BM_Synth_RenderFrame(benchmark::State& state) {
  cv::setNumThreads(1);  // one core: the blur must not fan out either
  std::unique_ptr<SyntheticScene> scene;
  try {
    scene = std::make_unique<SyntheticScene>(params_for(state));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  SyntheticFrame frame;
  SynthWorkspace ws;
  int k = 0;
  scene->render(0, frame, ws);
  for (auto _ : state) {
    scene->render(k, frame, ws);
    benchmark::DoNotOptimize(frame.depth.data);
    k = (k + 1) % scene->frame_count();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(scene->scene_name());
}
BENCHMARK(BM_Synth_RenderFrame)
    ->ArgNames({"width", "height", "floor"})
    ->Args({640, 480, 0})
    ->Args({640, 480, 1})
    ->Args({640, 480, 2})
    ->Args({640, 480, 3})
    ->Args({640, 480, 4})
    ->Args({320, 240, 0})
    ->Unit(benchmark::kMillisecond);

// Scene construction (once per sequence).
void BM_Synth_BuildScene(benchmark::State& state) {
  cv::setNumThreads(1);
  const SynthParams p = params_for(state);
  for (auto _ : state) {
    SyntheticScene scene(p);
    benchmark::DoNotOptimize(scene.labels().data());
  }
  state.counters["scenes_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Synth_BuildScene)
    ->ArgNames({"width", "height", "floor"})
    ->Args({640, 480, 0})
    ->Args({640, 480, 2})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace
