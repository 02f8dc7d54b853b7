// Ground segmentation on a rendered 640x480 scene (IPA camera: 1.26 m, 30 deg down, two boxes,
// depth noise, 2 % holes): RANSAC on the full cloud (reference), on a strided sample, on a 1 cm
// voxel grid, and the fixed floor plane.
#include <benchmark/benchmark.h>

#include "../../tests/stages/floor_scene_render.h"
#include "segmentation/ground_segmentation.h"

namespace ds = dirtflow::stages;
namespace dt = dirtflow::test;

namespace {

dt::RenderedScene make_scene(int width, int height) {
  dt::Scene scene;
  scene.intrinsics.width = width;
  scene.intrinsics.height = height;
  scene.intrinsics.fx = scene.intrinsics.fy = 525.0 * width / 640.0;
  scene.intrinsics.cx = (width - 1) / 2.0;
  scene.intrinsics.cy = (height - 1) / 2.0;
  scene.boxes.push_back({{1.4, -0.5, 0.0}, {1.7, -0.2, 0.4}, {40, 120, 200}});
  scene.boxes.push_back({{2.0, 0.3, 0.0}, {2.3, 0.6, 0.3}, {200, 60, 60}});
  scene.noise_per_z2 = 0.0015;
  scene.hole_fraction = 0.02;
  scene.supersample = 1;
  return dt::render_scene(scene);
}

// subsample: 0 = full (reference), 1 = stride (default), 2 = voxel 1 cm;
// reference_refit: 1 = only the reference refinement (refine_distance = 0);
// refit_sample: refit_sample_points (0 = every inlier).
void BM_Segmentation_Ransac(benchmark::State& state) {
  const dt::RenderedScene scene =
      make_scene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  ds::GroundSegmentationParams params;
  params.fit_subsample = static_cast<ds::FitSubsample>(state.range(2));
  if (state.range(3)) params.refine_distance = 0.0;
  params.refit_sample_points = static_cast<int>(state.range(4));
  const dirtflow::Pose pose = dt::robot_camera_pose(1.26, 30.0);
  ds::GroundSegmentationWorkspace ws;
  const ds::FloorSegmentation first = ds::segment_ground(scene.cloud, pose, params, ws);
  if (!first.found) {
    state.SkipWithError(first.reason.c_str());
    return;
  }
  for (auto _ : state) {
    ds::FloorSegmentation seg = ds::segment_ground(scene.cloud, pose, params, ws);
    benchmark::DoNotOptimize(seg.plane);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(ds::to_string(params.fit_subsample));
}
BENCHMARK(BM_Segmentation_Ransac)
    ->ArgNames({"width", "height", "subsample", "reference_refit", "refit_sample"})
    ->Args({640, 480, 0, 1, 0})
    ->Args({640, 480, 0, 0, 0})
    ->Args({640, 480, 1, 0, 0})
    ->Args({640, 480, 1, 0, 20000})
    ->Args({640, 480, 1, 0, 5000})
    ->Args({640, 480, 2, 0, 0})
    ->Unit(benchmark::kMillisecond);

void BM_Segmentation_FixedPlane(benchmark::State& state) {
  const dt::RenderedScene scene =
      make_scene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const dirtflow::Pose pose = dt::robot_camera_pose(1.26, 30.0);
  const ds::FloorSegmentation first = ds::fixed_floor_plane(scene.cloud, pose, {});
  if (!first.found) {
    state.SkipWithError(first.reason.c_str());
    return;
  }
  for (auto _ : state) {
    ds::FloorSegmentation seg = ds::fixed_floor_plane(scene.cloud, pose, {});
    benchmark::DoNotOptimize(seg.plane);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Segmentation_FixedPlane)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond);

}  // namespace
