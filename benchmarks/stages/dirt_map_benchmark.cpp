#include "dirt_map/dirt_map.h"

#include <benchmark/benchmark.h>

namespace ds = dirtflow::stages;

namespace {
// Camera 1 m above (x, y) looking down; 640 x 480 bird's-eye at 300 px/m (2.13 m x 1.6 m).
ds::BirdseyeMapping looking_down(double x, double y) {
  ds::BirdseyeMapping m;
  m.plane_origin = Eigen::Vector3d(0, 0, 1.0);
  m.pixels_per_metre = 300.0;
  m.size = {640, 480};
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  m.world_from_camera.linear() = r;
  m.world_from_camera.translation() = Eigen::Vector3d(x, y, 1.0);
  return m;
}
}  // namespace

// 5 cm grid over 10 m x 10 m; each frame: the view moves 2 cm, `detections` 3 cm x 2 cm blobs.
static void BM_DirtMap_AddFrame(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool reference = state.range(1) != 0;
  ds::DirtMapParams p = reference ? ds::DirtMapParams::reference() : ds::DirtMapParams{};
  p.grow_to_fit = false;
  p.grid.origin = {0, 0};
  p.grid.cols = 200;
  p.grid.rows = 200;
  p.grid.cell = 0.05;
  ds::DirtMap map(p);
  const cv::Mat valid(480, 640, CV_8UC1, cv::Scalar(255));
  // Floor inliers for the reference rule: every 2nd pixel of a 640 x 480 cloud on the floor.
  cv::Mat pts(240, 320, CV_32FC3);
  for (int r = 0; r < pts.rows; ++r)
    for (int c = 0; c < pts.cols; ++c)
      pts.at<cv::Vec3f>(r, c) = {(c - 160) / 150.0f, (r - 120) / 150.0f, 1.0f};
  ds::WorldDetections dets(n);
  int frame = 0;
  for (auto _ : state) {
    const double x = 3.0 + 0.02 * (frame % 200), y = 5.0;
    for (int i = 0; i < n; ++i) {
      const double cx = x - 0.8 + 0.1 * i, cy = y - 0.3 + 0.05 * i;
      dets[i].centre = {cx, cy, 0};
      dets[i].corners = {
          Eigen::Vector3d(cx - 0.015, cy - 0.01, 0), Eigen::Vector3d(cx + 0.015, cy - 0.01, 0),
          Eigen::Vector3d(cx + 0.015, cy + 0.01, 0), Eigen::Vector3d(cx - 0.015, cy + 0.01, 0)};
    }
    const auto up = map.add_frame(dets, looking_down(x, y), valid, pts);
    if (!up.ok) {
      state.SkipWithError(up.reason.c_str());
      return;
    }
    ++frame;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DirtMap_AddFrame)
    ->ArgNames({"detections", "reference"})
    ->Args({10, 0})
    ->Args({10, 1})
    ->Unit(benchmark::kMicrosecond);
