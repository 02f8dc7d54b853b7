// camera_view (the 2012 "no warp" view) of a rendered 640x480 checkerboard floor (IPA camera:
// 1.26 m, 30 deg down), with given and with estimated intrinsics; the reference bird's-eye
// warp (fitted, 640x480) on the same input for comparison.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "../../tests/stages/floor_scene_render.h"
#include "warp/camera_view.h"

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

// intrinsics: 1 = given, 0 = estimated from the cloud.
void BM_Warp_CameraView(benchmark::State& state) {
  const Input& in = input();
  const ds::CameraViewParams params;
  const std::optional<dirtflow::CameraIntrinsics> k =
      state.range(2) ? std::optional<dirtflow::CameraIntrinsics>(dirtflow::CameraIntrinsics{})
                     : std::nullopt;
  if (in.scene.cloud.points.cols != state.range(0) ||
      in.scene.cloud.points.rows != state.range(1)) {
    state.SkipWithError("only the 640x480 render is available");
    return;
  }
  ds::CameraViewWorkspace ws;
  const ds::BirdseyeView first =
      ds::camera_view(in.scene.cloud, in.mask, in.plane, k, in.pose, params, ws);
  if (!first.ok) {
    state.SkipWithError(first.reason.c_str());
    return;
  }
  for (auto _ : state) {
    ds::BirdseyeView view =
        ds::camera_view(in.scene.cloud, in.mask, in.plane, k, in.pose, params, ws);
    benchmark::DoNotOptimize(view.image.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(state.range(2) ? "K given" : "K estimated");
}
BENCHMARK(BM_Warp_CameraView)
    ->ArgNames({"width", "height", "intrinsics"})
    ->Args({640, 480, 1})
    ->Args({640, 480, 0})
    ->Unit(benchmark::kMillisecond);

void BM_Warp_BirdseyeReferenceForComparison(benchmark::State& state) {
  const Input& in = input();
  const ds::BirdseyeWarpParams params = ds::BirdseyeWarpParams::reference();
  ds::BirdseyeWorkspace ws;
  const std::optional<dirtflow::CameraIntrinsics> k = dirtflow::CameraIntrinsics{};
  if (!ds::warp_to_birdseye(in.scene.cloud, in.mask, in.plane, k, in.pose, params, ws).ok) {
    state.SkipWithError("warp failed");
    return;
  }
  for (auto _ : state) {
    ds::BirdseyeView view =
        ds::warp_to_birdseye(in.scene.cloud, in.mask, in.plane, k, in.pose, params, ws);
    benchmark::DoNotOptimize(view.image.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Warp_BirdseyeReferenceForComparison)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond);

}  // namespace
