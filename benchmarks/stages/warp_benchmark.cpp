// Bird's-eye warp of a rendered 640x480 checkerboard floor (IPA camera: 1.26 m, 30 deg down)
// with each homography method, to 640x480 (reference) and 900x900 outputs.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "../../tests/stages/floor_scene_render.h"
#include "warp/birdseye_warp.h"

namespace ds = dirtflow::stages;
namespace dt = dirtflow::test;

namespace {

struct Input {
  dt::RenderedScene scene;
  cv::Mat mask;
  dirtflow::Pose pose;
  Eigen::Vector4d plane;
};

const Input& input() {
  static const Input in = [] {
    Input i;
    dt::Scene scene;
    scene.floor_texture = dt::checkerboard_texture(1.35, -0.35, 0.1, 8, 7);
    scene.noise_per_z2 = 0.0015;
    scene.supersample = 1;
    i.scene = dt::render_scene(scene);
    cv::compare(i.scene.label, dt::kFloor, i.mask, cv::CMP_EQ);
    i.pose = scene.pose;
    i.plane = dt::true_floor_plane(scene.pose);
    return i;
  }();
  return in;
}

// method: 0 closed_form, 1 fitted (reference), 2 fitted_robust; intrinsics: 0 = estimate K.
void BM_Warp_Birdseye(benchmark::State& state) {
  const Input& in = input();
  ds::BirdseyeWarpParams params;
  params.output_size = {static_cast<int>(state.range(0)), static_cast<int>(state.range(1))};
  params.method = static_cast<ds::HomographyMethod>(state.range(2));
  const std::optional<dirtflow::CameraIntrinsics> k =
      state.range(3) ? std::optional<dirtflow::CameraIntrinsics>(dirtflow::CameraIntrinsics{})
                     : std::nullopt;
  ds::BirdseyeWorkspace ws;
  const ds::BirdseyeView first =
      ds::warp_to_birdseye(in.scene.cloud, in.mask, in.plane, k, in.pose, params, ws);
  if (!first.ok) {
    state.SkipWithError(first.reason.c_str());
    return;
  }
  for (auto _ : state) {
    // The result is dropped each iteration, as when the frame leaves the graph: buffers reused.
    ds::BirdseyeView view =
        ds::warp_to_birdseye(in.scene.cloud, in.mask, in.plane, k, in.pose, params, ws);
    benchmark::DoNotOptimize(view.image.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(ds::to_string(params.method) + (state.range(3) ? "" : " (K estimated)"));
}
BENCHMARK(BM_Warp_Birdseye)
    ->ArgNames({"out_width", "out_height", "method", "intrinsics"})
    ->Args({640, 480, 0, 1})
    ->Args({640, 480, 1, 1})
    ->Args({640, 480, 2, 1})
    ->Args({640, 480, 0, 0})
    ->Args({900, 900, 0, 1})
    ->Args({900, 900, 1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
