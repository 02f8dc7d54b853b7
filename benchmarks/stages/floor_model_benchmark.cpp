#include "floor_model/floor_model.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

namespace ds = dirtflow::stages;

// A noisy two-tone plank floor, 640x480 bird's-eye view.
static cv::Mat plank_floor() {
  cv::Mat img(480, 640, CV_8UC3);
  cv::RNG rng(1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double v = ((y / 60) % 2 ? 95.0 : 140.0) + rng.gaussian(6.0);
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(0.55 * v), cv::saturate_cast<uchar>(0.8 * v),
                    cv::saturate_cast<uchar>(1.05 * v));
    }
  return img;
}

// One frame through a model that has settled (refits every refit_every frames, amortised).
static void BM_FloorModel_Process(benchmark::State& state) {
  const cv::Mat img = plank_floor();
  const cv::Mat valid(img.size(), CV_8U, cv::Scalar(255));
  ds::FloorModel model{ds::FloorModelParams{}};
  std::int64_t frame = 0;
  for (; frame < 64; ++frame) model.process(img, valid, frame);  // past the start-up fits
  for (auto _ : state) {
    cv::Mat e = model.process(img, valid, frame++);
    benchmark::DoNotOptimize(e.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FloorModel_Process)->Unit(benchmark::kMillisecond);

// Scoring alone (features + mixture distance per working pixel), no learning.
static void BM_FloorModel_Score(benchmark::State& state) {
  const cv::Mat img = plank_floor();
  const cv::Mat valid(img.size(), CV_8U, cv::Scalar(255));
  ds::FloorModel model{ds::FloorModelParams{}};
  model.process(img, valid, 0);
  ds::FloorModelWorkspace ws;
  for (auto _ : state) {
    cv::Mat e = ds::FloorModel::score(img, valid, model.mixture(), ds::FloorModelParams{}, ws);
    benchmark::DoNotOptimize(e.data);
  }
}
BENCHMARK(BM_FloorModel_Score)->Unit(benchmark::kMillisecond);

// One fit of the mixture (cv::ml::EM + the trimmed refit) on a full memory.
static void BM_FloorModel_Fit(benchmark::State& state) {
  const ds::FloorModelParams params;
  cv::Mat samples(params.memory_samples, 3, CV_64F);
  cv::RNG rng(2);
  for (int r = 0; r < samples.rows; ++r)
    for (int c = 0; c < 3; ++c)
      samples.at<double>(r, c) = (r % 2 ? 90.0 : 140.0) + rng.gaussian(6.0);
  for (auto _ : state) {
    const ds::FloorMixture m = ds::fit_floor_mixture(samples, params, 1);
    benchmark::DoNotOptimize(m.components.data());
  }
}
BENCHMARK(BM_FloorModel_Fit)->Unit(benchmark::kMillisecond);
