// Thin-structure evidence on a 640x480 bird's-eye view (300 px/m) of a grainy floor with a few
// hairs: the whole stage (grey, Hessian, window statistics, evidence), one thread.
#include "thin_structure/thin_structure.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

namespace ds = dirtflow::stages;

namespace {

cv::Mat grainy_floor_with_hairs() {
  cv::Mat grain(480, 640, CV_32F);
  cv::RNG(5).fill(grain, cv::RNG::NORMAL, 140.0, 20.0);
  cv::GaussianBlur(grain, grain, cv::Size(), 1.5);
  cv::Mat grey, bgr;
  grain.convertTo(grey, CV_8U);
  for (int k = 0; k < 6; ++k)
    cv::line(grey, {60 + 90 * k, 100}, {90 + 90 * k, 130 + 20 * k}, cv::Scalar(70), 1);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

void BM_ThinStructure(benchmark::State& state) {
  const cv::Mat view = grainy_floor_with_hairs();
  const cv::Mat valid(view.size(), CV_8U, cv::Scalar(255));
  ds::ThinStructureParams params;
  params.window_px = static_cast<int>(state.range(0));
  ds::ThinStructureWorkspace ws;
  cv::Mat evidence;
  for (auto _ : state) {
    ds::thin_structure_evidence(view, valid, params, ws, evidence);
    benchmark::DoNotOptimize(evidence.data);
  }
}
BENCHMARK(BM_ThinStructure)->Arg(61)->Arg(121)->Unit(benchmark::kMillisecond);

}  // namespace
