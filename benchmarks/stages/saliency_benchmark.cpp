// Spectral residual saliency per variant, and the OpenCV contrib wrapper.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "saliency/opencv_spectral_residual.h"
#include "saliency/spectral_residual.h"

namespace {

using namespace dirtflow::stages;

cv::Mat floor_image(cv::Size size) {
  cv::Mat noise(size, CV_32FC3);
  cv::RNG rng(1);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 4.0);
  noise += cv::Scalar(125, 135, 145);
  cv::Mat img;
  noise.convertTo(img, CV_8UC3);
  cv::circle(img, {size.width / 3, size.height / 3}, 4, cv::Scalar::all(30), cv::FILLED);
  return img;
}

cv::Mat floor_mask(cv::Size size) {
  cv::Mat m(size, CV_8U, cv::Scalar(0));
  m(cv::Rect(size.width / 10, size.height / 4, size.width * 8 / 10, size.height * 3 / 4))
      .setTo(255);
  return m;
}

void run_variant(benchmark::State& state, SaliencyVariant variant, double edge_padding = 0.0) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const cv::Mat img = floor_image(size);
  const cv::Mat mask = floor_mask(size);
  SpectralResidualParams params;
  params.variant = variant;
  params.edge_padding = edge_padding;
  SaliencyWorkspace ws;
  try {
    compute_saliency(img, mask, params, ws);  // warm the workspace
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  for (auto _ : state) {
    cv::Mat s = compute_saliency(img, mask, params, ws);
    benchmark::DoNotOptimize(s.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Saliency_Reference(benchmark::State& state) {
  run_variant(state, SaliencyVariant::kReference);
}
void BM_Saliency_Paper(benchmark::State& state) { run_variant(state, SaliencyVariant::kPaper); }
void BM_Saliency_PhaseOnly(benchmark::State& state) {
  run_variant(state, SaliencyVariant::kPhaseOnly);
}
// The DFT runs on the small image mirrored by a tenth of its size on every side (1.44x the
// pixels at 0.1).
void BM_Saliency_PhaseOnlyEdgePadding(benchmark::State& state) {
  run_variant(state, SaliencyVariant::kPhaseOnly, 0.1);
}

void BM_Saliency_OpenCv(benchmark::State& state) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const cv::Mat img = floor_image(size);
  const cv::Mat mask = floor_mask(size);
  OpenCvSpectralResidualParams params;
  OpenCvSaliencyWorkspace ws;
  try {
    compute_opencv_saliency(img, mask, params, ws);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  for (auto _ : state) {
    cv::Mat s = compute_opencv_saliency(img, mask, params, ws);
    benchmark::DoNotOptimize(s.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Raw map only (no mask morphology), to separate the spectral part from the restriction.
void BM_Saliency_ReferenceRawOnly(benchmark::State& state) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const cv::Mat img = floor_image(size);
  SpectralResidualParams params;
  SaliencyWorkspace ws;
  cv::Mat out;
  for (auto _ : state) {
    compute_raw_saliency(img, params, ws, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

#define SIZES ArgNames({"width", "height"})->Args({640, 480})->Args({900, 900})
BENCHMARK(BM_Saliency_Reference)->SIZES->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Saliency_Paper)->SIZES->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Saliency_PhaseOnly)->SIZES->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Saliency_PhaseOnlyEdgePadding)->SIZES->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Saliency_ReferenceRawOnly)->SIZES->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Saliency_OpenCv)->SIZES->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
