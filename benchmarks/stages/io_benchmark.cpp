// Per-frame cost of the io sources: sequence folder (PNG decode + back-projection) and
// ROS bag (chunk read/decompress + deserialise + conversion + tf lookup).
#include "io/bag.h"
#include "io/sequence_folder.h"

#include <benchmark/benchmark.h>
#include <unistd.h>
#include <opencv2/core.hpp>

#include <filesystem>
#include <memory>

namespace {
namespace fs = std::filesystem;
using namespace dirtflow;
using namespace dirtflow::stages;

constexpr int kFrames = 6;

// A tilted floor seen by a 640x480 Kinect: smooth depth with holes, textured colour.
void make_frame(int w, int h, int seed, cv::Mat& colour, cv::Mat& depth) {
  colour.create(h, w, CV_8UC3);
  cv::randu(colour, cv::Scalar::all(60), cv::Scalar::all(200));
  depth.create(h, w, CV_16UC1);
  cv::RNG rng(seed);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const double z = 1.2 + 2.5 * (h - v) / h;  // nearer at the bottom of the image
      depth.at<uint16_t>(v, u) =
          rng.uniform(0, 50) == 0 ? 0 : static_cast<uint16_t>(z * 5000 + rng.uniform(-20, 20));
    }
}

fs::path bench_dir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("dirtflow_io_bench_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void BM_Io_SequenceFolderRead(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const fs::path dir = bench_dir("seq");
  try {
    CameraConfig cam;
    cam.intrinsics = {w, h, 525.0, 525.0, (w - 1) / 2.0, (h - 1) / 2.0};
    SequenceFolderWriter writer(dir, cam);
    cv::Mat colour, depth;
    for (int i = 0; i < kFrames; ++i) {
      make_frame(w, h, i, colour, depth);
      writer.write_frame(1.0 + i / 30.0, colour, depth, Pose::Identity());
    }
    writer.close();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  auto reader = std::make_unique<SequenceFolderReader>(dir);
  RgbdSample sample;
  for (auto _ : state) {
    if (!reader->next(sample)) {
      state.PauseTiming();
      reader = std::make_unique<SequenceFolderReader>(dir);
      state.ResumeTiming();
      reader->next(sample);
    }
    benchmark::DoNotOptimize(sample.cloud.points.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  fs::remove_all(dir);
}
BENCHMARK(BM_Io_SequenceFolderRead)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond);

void BM_Io_BackprojectDepth(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  cv::Mat colour, depth, points;
  make_frame(w, h, 0, colour, depth);
  const CameraIntrinsics k{w, h, 525.0, 525.0, (w - 1) / 2.0, (h - 1) / 2.0};
  for (auto _ : state) {
    backproject_depth(depth, k, 5000.0, points);
    benchmark::DoNotOptimize(points.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Io_BackprojectDepth)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond);

void BM_Io_BagRead(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const auto compression = static_cast<BagCompression>(state.range(2));
  const fs::path dir = bench_dir("bag_" + to_string(compression));
  const fs::path path = dir / "scene.bag";
  try {
    BagWriter writer(path, compression);
    const CameraIntrinsics k{w, h, 525.0, 525.0, (w - 1) / 2.0, (h - 1) / 2.0};
    // Interleaved like a recording: tf at 30 Hz, a cloud every 10th tf (3 Hz).
    cv::Mat colour, depth;
    for (int i = 0; i <= 10 * kFrames; ++i) {
      const double t = 10.0 + i / 30.0;
      Pose p = Pose::Identity();
      p.translation().x() = 0.01 * i;
      writer.write_tf(
          "/tf", t,
          {{"/map", "base_link", t, p}, {"base_link", "cam3d_link", t, Pose::Identity()}});
      if (i % 10 == 5) {
        make_frame(w, h, i, colour, depth);
        OrganizedCloud cloud;
        cloud.colour = colour;
        backproject_depth(depth, k, 5000.0, cloud.points);
        writer.write_cloud("/cam3d/rgb/points", t, cloud, "/cam3d_link");
      }
    }
    writer.close();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  auto reader = std::make_unique<BagReader>(path);
  RgbdSample sample;
  for (auto _ : state) {
    if (!reader->next(sample)) {
      state.PauseTiming();
      reader = std::make_unique<BagReader>(path);
      state.ResumeTiming();
      if (!reader->next(sample)) {
        state.SkipWithError("bag delivered no frame");
        break;
      }
    }
    benchmark::DoNotOptimize(sample.cloud.points.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(to_string(compression));
  fs::remove_all(dir);
}
BENCHMARK(BM_Io_BagRead)
    ->ArgNames({"width", "height", "compression"})
    ->Args({640, 480, static_cast<int>(BagCompression::none)})
    ->Args({640, 480, static_cast<int>(BagCompression::lz4)})
    ->Args({640, 480, static_cast<int>(BagCompression::bz2)})
    ->Unit(benchmark::kMillisecond);

}  // namespace
