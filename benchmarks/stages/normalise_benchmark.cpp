// Normalisation: the artificial-dirt modes (include the second saliency pass on the image with
// dots) and the local mode (ring statistics only).
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "normalise/artificial_dirt.h"

namespace {

using namespace dirtflow::stages;

void run_mode(benchmark::State& state, SaliencyVariant variant, NormalisationMode mode) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat noise(size, CV_32FC3);
  cv::RNG rng(1);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 4.0);
  noise += cv::Scalar(125, 135, 145);
  cv::Mat img;
  noise.convertTo(img, CV_8UC3);
  cv::Mat mask(size, CV_8U, cv::Scalar(0));
  mask(cv::Rect(size.width / 10, size.height / 4, size.width * 8 / 10, size.height * 3 / 4))
      .setTo(255);
  SpectralResidualParams sp;
  sp.variant = variant;
  ArtificialDirtParams ap;
  ap.mode = mode;
  NormaliseWorkspace ws;
  cv::Mat d;
  try {
    d = compute_saliency(img, mask, sp, ws.saliency);
    normalise_saliency(img, mask, d, sp, ap, ws);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  for (auto _ : state) {
    cv::Mat ds = normalise_saliency(img, mask, d, sp, ap, ws);
    benchmark::DoNotOptimize(ds.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Normalise_Reference(benchmark::State& state) {
  run_mode(state, SaliencyVariant::kReference, NormalisationMode::kReference);
}
void BM_Normalise_Paper(benchmark::State& state) {
  run_mode(state, SaliencyVariant::kPaper, NormalisationMode::kPaper);
}

BENCHMARK(BM_Normalise_Reference)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Normalise_Paper)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The local (ring sigma) mode of graphs/default.yaml: no dots, no second saliency pass.
void BM_Normalise_Local(benchmark::State& state) {
  run_mode(state, SaliencyVariant::kPhaseOnly, NormalisationMode::kLocal);
}
BENCHMARK(BM_Normalise_Local)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
