// The evaluation metrics on a scene-sized grid (the 2012 tool's 200 x 200 cells of 5 cm).
#include "eval/cell_metric.h"
#include "eval/object_metric.h"

#include <benchmark/benchmark.h>

namespace ds = dirtflow::stages;

namespace {

struct Grids {
  ds::GridSpec grid;
  cv::Mat det, obs, gt, dirty;
  ds::DirtLabels labels;
  explicit Grids(int cells) : grid{Eigen::Vector2d(0, 0), cells, cells, 0.05} {
    cv::RNG rng(5);
    obs = cv::Mat(cells, cells, CV_32S);
    rng.fill(obs, cv::RNG::UNIFORM, 0, 40);
    det = cv::Mat(cells, cells, CV_32S, cv::Scalar(0));
    for (int i = 0; i < cells * cells / 50; ++i)
      det.at<int>(rng.uniform(0, cells), rng.uniform(0, cells)) = rng.uniform(1, 20);
    for (int i = 0; i < 20; ++i) {
      ds::DirtLabel l;
      const double x = rng.uniform(0.2, cells * 0.05 - 0.2),
                   y = rng.uniform(0.2, cells * 0.05 - 0.2);
      l.centre = {x, y, 0};
      l.width_end = {x + 0.03, y, 0};
      l.height_end = {x, y + 0.02, 0};
      l.text = "item";
      labels.push_back(l);
    }
    gt = ds::rasterise_labels(labels, grid);
    dirty = ds::dirty_cells(det, obs, 25);
  }
};

void BM_Eval_CellCurve(benchmark::State& state) {
  const Grids g(int(state.range(0)));
  for (auto _ : state) {
    auto curve = ds::cell_curve(g.det, g.obs, g.gt);
    benchmark::DoNotOptimize(curve.counts.data());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Eval_CellCurve)
    ->ArgNames({"cells"})
    ->Args({200})
    ->Args({400})
    ->Unit(benchmark::kMicrosecond);

void BM_Eval_ObjectMetric(benchmark::State& state) {
  const Grids g(int(state.range(0)));
  for (auto _ : state) {
    auto r = ds::object_metric(g.dirty, g.obs, g.labels, g.grid);
    benchmark::DoNotOptimize(r.counts.found);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Eval_ObjectMetric)
    ->ArgNames({"cells"})
    ->Args({200})
    ->Args({400})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
