// Whole-graph throughput: graphs/default.yaml and graphs/ipa2013.yaml on 640x480
// frames replayed from memory (rendered once, before timing), at 1 and 2 threads
// and several max_in_flight; and each stage's time inside the graph.
//
//   build/bin/pipeline_benchmark --benchmark_counters_tabular=true
//   build/bin/pipeline_benchmark --benchmark_filter=default   # one graph
//
// Counters: frames_per_s (whole graph), <node>_ms (mean process() time of each
// node, from the runner's statistics), e2e_p99_ms (source to end of graph).
#include <dirtflow/graph.h>
#include <dirtflow/log.h>
#include <dirtflow/plugin_loader.h>
#include <dirtflow/runner.h>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "synth/synthetic_scene.h"

namespace {

using namespace dirtflow;
namespace fs = std::filesystem;

constexpr int kDistinctFrames = 48;  // replayed in a loop
constexpr int kFramesPerRun = 240;

struct Recorded {
  double timestamp;
  Pose pose;
  OrganizedCloud cloud;
};

const std::vector<Recorded>& recorded_frames() {
  static const std::vector<Recorded> frames = [] {
    stages::SynthParams p;
    p.floor = stages::FloorType::kKitchen;
    p.dirt = stages::DirtGroup::kPaper2;
    p.frame_count = kDistinctFrames;
    const stages::SyntheticScene scene(p);
    std::vector<Recorded> out;
    for (int i = 0; i < scene.frame_count(); ++i) {
      stages::SyntheticFrame f;
      scene.render(i, f);
      out.push_back({f.timestamp, f.world_from_camera, f.cloud});
    }
    return out;
  }();
  return frames;
}

// Replays the recorded frames; the clouds are shared, never copied (stages only
// read the inputs). With rate_hz > 0 it delivers at that rate, like a sensor.
class MemorySource : public Source {
 public:
  MemorySource(std::size_t frames, double rate_hz) : frames_(frames), rate_hz_(rate_hz) {}
  bool next(Frame& frame) override {
    if (next_ >= frames_) return false;
    if (rate_hz_ > 0) {
      using Clock = std::chrono::steady_clock;
      if (next_ == 0) start_ = Clock::now();
      std::this_thread::sleep_until(start_ +
                                    std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(double(next_) / rate_hz_)));
    }
    const Recorded& r = recorded_frames()[next_ % recorded_frames().size()];
    frame.timestamp = double(next_++) / 30.0;
    frame.world_from_camera = r.pose;
    frame.cloud = r.cloud;
    frame.intrinsics = CameraIntrinsics{};
    return true;
  }
  std::optional<std::size_t> size_hint() const override { return frames_; }

 private:
  std::size_t frames_, next_ = 0;
  double rate_hz_;
  std::chrono::steady_clock::time_point start_;
};

Registry& registry() {
  static Registry r;
  static const bool loaded = [] {
    PluginLoader loader(r);
    loader.load_directory(DIRTFLOW_PLUGIN_DIR);
    PluginSpec memory;
    memory.name = "memory_replay";
    memory.kind = PluginKind::kSource;
    memory.description = "benchmark: recorded frames from memory";
    memory.params = {ParamSpec::integer("frames", kFramesPerRun), ParamSpec::real("rate_hz", 0.0)};
    memory.create_source = [](const NodeContext& ctx) {
      return std::make_unique<MemorySource>(std::size_t(ctx.params.get_int("frames")),
                                            ctx.params.get_double("rate_hz"));
    };
    r.add(std::move(memory));
    return true;
  }();
  (void)loaded;
  return r;
}

GraphConfig graph_with_memory_source(const std::string& name) {
  Registry& reg = registry();
  PluginLoader loader(reg);
  GraphConfig g = load_graph_file(fs::path(DIRTFLOW_GRAPH_DIR) / (name + ".yaml"), loader);
  g.source.plugin = "memory_replay";
  g.source.spec = reg.find("memory_replay");
  g.source.params = Params::defaults(g.source.spec->params);
  return g;
}

void run_graph(benchmark::State& state, const std::string& name, double rate_hz = 0) {
  const int threads = int(state.range(0));
  const int in_flight = int(state.range(1));
  GraphConfig g;
  try {
    recorded_frames();
    g = graph_with_memory_source(name);
    g.source.params.set("rate_hz", rate_hz);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  std::uint64_t frames = 0;
  RunStats last;
  for (auto _ : state) {
    RunOptions options;
    options.threads = threads;
    options.max_in_flight = in_flight;
    options.output_dir = fs::temp_directory_path() / "dirtflow_pipeline_benchmark";
    GraphRunner runner(g, options);
    last = runner.run();
    frames += last.frames_done;
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
  state.counters["e2e_p99_ms"] = last.end_to_end.p99 * 1e3;
  for (const auto& n : last.nodes) state.counters[n.name + "_ms"] = n.latency.mean * 1e3;
}

void BM_Pipeline_Default(benchmark::State& state) { run_graph(state, "default"); }

// The same nodes of the same graph called one after another in a plain loop on
// one thread, without the flow graph, doing everything a run does: create the
// nodes, process every frame through every node, finish (writers write files).
// Returns the frames processed.
std::uint64_t plain_loop(const GraphConfig& g) {
  // One thread, as in the graph run: no OpenCV worker threads either.
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(0);
  RunContext run;
  run.output_dir = fs::temp_directory_path() / "dirtflow_pipeline_benchmark";
  fs::create_directories(run.output_dir);
  std::vector<std::unique_ptr<Node>> nodes;
  for (const auto& n : g.nodes)
    nodes.push_back(n.spec->create_node(NodeContext{n.name, n.params, node_logger(n.name), run}));
  MemorySource replay(kFramesPerRun, 0.0);
  std::uint64_t frames = 0;
  for (;; ++frames) {
    auto frame = std::make_shared<Frame>();
    if (!replay.next(*frame)) break;
    frame->index = frames;
    for (auto& n : nodes)
      if (frame->ok()) n->process(*frame);
  }
  for (auto& n : nodes) n->finish();
  cv::setNumThreads(opencv_threads);
  return frames;
}

void BM_Pipeline_Default_PlainLoop(benchmark::State& state) {
  GraphConfig g;
  try {
    recorded_frames();
    g = graph_with_memory_source("default");
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  std::uint64_t frames = 0;
  for (auto _ : state) frames += plain_loop(g);
  state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
}

// The graph on one thread and the plain loop, alternated within each iteration
// so that machine noise (up to 60 % here) hits both alike.
void BM_Pipeline_Default_EngineOverhead(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  recorded_frames();
  const GraphConfig g = graph_with_memory_source("default");
  double graph_s = 0, loop_s = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    RunOptions options;
    options.threads = 1;
    options.max_in_flight = 4;
    options.output_dir = fs::temp_directory_path() / "dirtflow_pipeline_benchmark";
    GraphRunner(g, options).run();
    const auto t1 = Clock::now();
    plain_loop(g);
    const auto t2 = Clock::now();
    graph_s += std::chrono::duration<double>(t1 - t0).count();
    loop_s += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["graph_ms_per_frame"] = graph_s / double(state.iterations() * kFramesPerRun) * 1e3;
  state.counters["loop_ms_per_frame"] = loop_s / double(state.iterations() * kFramesPerRun) * 1e3;
  state.counters["overhead_pct"] = 100.0 * (graph_s - loop_s) / loop_s;
}
BENCHMARK(BM_Pipeline_Default_EngineOverhead)->Unit(benchmark::kMillisecond)->Iterations(6);
BENCHMARK(BM_Pipeline_Default_PlainLoop)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);
// A graph's first frames, cold and warm: the default graph at 30 Hz on 2 threads
// (max_in_flight 4), first in a fresh process, then a second instance of it in the same
// process (what stays warm across instances: worker threads, libraries initialised lazily, the
// allocator's pools). Counters: the end-to-end
// latency of each instance's first 3 frames and of its last 5. Cold only when it runs first
// in the process:
//   build/bin/pipeline_benchmark --benchmark_filter=ColdStart
void BM_Pipeline_Default_ColdStart(benchmark::State& state) {
  constexpr std::int64_t kFrames = 15;
  GraphConfig g;
  try {
    recorded_frames();
    g = graph_with_memory_source("default");
    g.source.params.set("rate_hz", 30.0);
    g.source.params.set("frames", kFrames);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  auto mean_ms = [](const std::vector<double>& seconds, std::size_t from, std::size_t count) {
    double sum = 0;
    for (std::size_t i = from; i < from + count; ++i) sum += seconds.at(i);
    return sum / double(count) * 1e3;
  };
  for (auto _ : state) {
    for (const char* instance : {"first", "second"}) {
      std::vector<double> latency;  // seconds, in the order the frames leave the graph
      RunOptions options;
      options.threads = 2;
      options.max_in_flight = 4;
      options.output_dir = fs::temp_directory_path() / "dirtflow_pipeline_benchmark";
      options.on_frame = [&](const Frame& f) {
        latency.push_back(
            std::chrono::duration<double>(Frame::Clock::now() - f.created_at).count());
      };
      GraphRunner(g, options).run();
      if (latency.size() != std::size_t(kFrames)) {
        state.SkipWithError("frames went missing");
        return;
      }
      state.counters[std::string(instance) + "_run_first3_ms"] = mean_ms(latency, 0, 3);
      state.counters[std::string(instance) + "_run_last5_ms"] = mean_ms(latency, kFrames - 5, 5);
    }
  }
}
BENCHMARK(BM_Pipeline_Default_ColdStart)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_Pipeline_Ipa2013(benchmark::State& state) { run_graph(state, "ipa2013"); }
// Sensor rate (30 Hz): what matters is the latency, not the throughput.
void BM_Pipeline_Default_30Hz(benchmark::State& state) { run_graph(state, "default", 30.0); }

BENCHMARK(BM_Pipeline_Default)
    ->ArgNames({"threads", "in_flight"})
    ->Args({1, 1})
    ->Args({1, 4})
    ->Args({2, 2})
    ->Args({2, 4})
    ->Args({2, 8})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);
// Memory over a long run: resident size after 1000 frames (warm: buffers
// allocated) and at the end of 10 000. Takes minutes, so it runs only with
// DIRTFLOW_SOAK=1 (e.g. DIRTFLOW_SOAK=1 pipeline_benchmark --benchmark_filter=Soak).
double resident_mb() {
  long pages_total = 0, pages_resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages_total, &pages_resident) != 2) pages_resident = 0;
    std::fclose(f);
  }
  return double(pages_resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

void BM_Pipeline_Default_Soak10k(benchmark::State& state) {
  if (!std::getenv("DIRTFLOW_SOAK")) {
    state.SkipWithError("set DIRTFLOW_SOAK=1 to run the 10 000-frame soak");
    return;
  }
  recorded_frames();
  GraphConfig g = graph_with_memory_source("default");
  g.source.params.set("frames", std::int64_t(10000));
  // The recorded frames are the benchmark's input (48 x 4.6 MB), not the
  // pipeline's memory: measure the run against what the process held before it.
  const double before = resident_mb();
  double warm = 0, peak = 0;
  for (auto _ : state) {
    RunOptions options;
    options.threads = 2;
    options.output_dir = fs::temp_directory_path() / "dirtflow_pipeline_benchmark";
    options.on_frame = [&](const Frame& f) {
      if (f.index % 250 == 0) {
        const double mb = resident_mb();
        if (f.index == 1000) warm = mb;
        peak = std::max(peak, mb);
      }
    };
    GraphRunner runner(g, options);
    runner.run();
  }
  const double end = resident_mb();
  state.counters["rss_mb_before_run"] = before;
  state.counters["run_mb_at_1000"] = warm - before;
  state.counters["run_mb_peak"] = peak - before;
  state.counters["rss_mb_at_1000"] = warm;
  state.counters["rss_mb_peak"] = peak;
  state.counters["rss_mb_end"] = end;
  state.counters["growth_pct"] = warm > 0 ? 100.0 * (peak - warm) / warm : 0;
}
BENCHMARK(BM_Pipeline_Default_Soak10k)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

BENCHMARK(BM_Pipeline_Default_30Hz)
    ->ArgNames({"threads", "in_flight"})
    ->Args({2, 4})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_Pipeline_Ipa2013)
    ->ArgNames({"threads", "in_flight"})
    ->Args({1, 4})
    ->Args({2, 4})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

}  // namespace
