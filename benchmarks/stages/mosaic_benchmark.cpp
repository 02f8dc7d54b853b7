#include "mosaic/floor_mosaic.h"
#include "mosaic/map_picture.h"

#include <benchmark/benchmark.h>

namespace ds = dirtflow::stages;

namespace {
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
ds::GridSpec ten_metres() {
  ds::GridSpec g;
  g.cols = 200;
  g.rows = 200;
  g.cell = 0.05;
  return g;
}
}  // namespace

// One 640 x 480 bird's-eye frame (300 px/m) into a 10 m x 10 m mosaic at 1 cm/px.
static void BM_Mosaic_Add(benchmark::State& state) {
  ds::FloorMosaicParams p;
  p.grow_to_fit = false;
  p.extent = ten_metres();
  p.blend = state.range(0) ? ds::MosaicBlend::average : ds::MosaicBlend::latest;
  ds::FloorMosaic mosaic(p);
  cv::Mat img(480, 640, CV_8UC3);
  cv::RNG(1).fill(img, cv::RNG::UNIFORM, 0, 255);
  const cv::Mat valid(480, 640, CV_8UC1, cv::Scalar(255));
  int frame = 0;
  for (auto _ : state) {
    const std::string e = mosaic.add(img, valid, looking_down(3.0 + 0.02 * (frame++ % 200), 5.0));
    if (!e.empty()) {
      state.SkipWithError(e.c_str());
      return;
    }
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Mosaic_Add)->ArgNames({"average"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The whole 10 m x 10 m picture at 1 cm/px (1000 x 1000 px + legend).
static void BM_Mosaic_RenderPicture(benchmark::State& state) {
  ds::FloorMosaicParams p;
  p.grow_to_fit = false;
  p.extent = ten_metres();
  ds::FloorMosaic mosaic(p);
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  mosaic.add(img, {}, looking_down(5, 5));
  ds::MapLayers layers{ten_metres(), cv::Mat::ones(200, 200, CV_32S),
                       cv::Mat::zeros(200, 200, CV_8U)};
  layers.dirty(cv::Rect(90, 90, 10, 5)).setTo(255);
  for (auto _ : state) benchmark::DoNotOptimize(ds::render_map_picture(&mosaic, layers, {}).data);
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Mosaic_RenderPicture)->Unit(benchmark::kMillisecond);
