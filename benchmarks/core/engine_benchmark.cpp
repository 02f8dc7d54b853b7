// Engine overhead per frame per node hop: a chain of trivial nodes (the test
// plugin `test_work` with no sleep: it sets one slot) run through the TBB flow
// graph, against the same node objects called in a plain loop. The difference,
// divided by frames and nodes, is what the engine costs per hop (limiter,
// function_node scheduling, sequencer, statistics, frame allocation).
//
//   build/bin/engine_benchmark --benchmark_counters_tabular=true
#include <dirtflow/plugin_loader.h>
#include <dirtflow/runner.h>

#include <benchmark/benchmark.h>

#include <chrono>
#include <string>
#include <vector>

namespace {

using namespace dirtflow;

constexpr int kFramesPerRun = 2000;

Registry& registry() {
  static Registry r;
  static bool loaded = [] {
    PluginLoader loader(r);
    loader.load_library(std::filesystem::path(DIRTFLOW_TEST_PLUGIN_DIR) /
                        "libdirtflow_test_nodes.so");
    return true;
  }();
  (void)loaded;
  return r;
}

NodeConfig make_node(const std::string& name, const std::string& plugin,
                     std::vector<std::string> after, const std::string& writes) {
  NodeConfig n;
  n.name = name;
  n.plugin = plugin;
  n.spec = registry().find(plugin);
  n.params = Params::defaults(n.spec->params);
  if (plugin == "test_work") {
    n.params.set("max_sleep_us", std::int64_t(0));
    n.params.set("writes", writes);
  } else {
    n.params.set("max_sleep_us", std::int64_t(0));
  }
  n.after = std::move(after);
  n.slots = n.spec->contract_for(n.params);
  return n;
}

// source -> n0 -> n1 -> ... -> n{N-1} [-> stateful sink]
GraphConfig chain(int nodes, bool stateful_sink) {
  GraphConfig g;
  g.name = "overhead";
  g.source.name = kSourceNodeName;
  g.source.plugin = "test_counter";
  g.source.spec = registry().find("test_counter");
  g.source.params = Params::defaults(g.source.spec->params);
  g.source.params.set("frames", std::int64_t(kFramesPerRun));
  std::string prev = kSourceNodeName;
  for (int i = 0; i < nodes; ++i) {
    const std::string name = "n" + std::to_string(i);
    g.nodes.push_back(make_node(name, "test_work", {prev}, "slot" + std::to_string(i)));
    prev = name;
  }
  if (stateful_sink) g.nodes.push_back(make_node("sink", "test_order", {prev}, ""));
  return g;
}

void BM_Engine_Graph(benchmark::State& state) {
  const int nodes = int(state.range(0));
  const int threads = int(state.range(1));
  const GraphConfig g = chain(nodes, /*stateful_sink=*/false);
  std::uint64_t frames = 0;
  for (auto _ : state) {
    RunOptions options;
    options.threads = threads;
    options.max_in_flight = 8;
    GraphRunner runner(g, options);
    const RunStats stats = runner.run();
    frames += stats.frames_done;
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
  // Seconds per frame and per node hop (printed with SI prefixes: 3.9u = 3.9 us).
  state.counters["s_per_frame"] =
      benchmark::Counter(double(frames), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["s_per_hop"] = benchmark::Counter(
      double(frames) * nodes, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Engine_Graph)
    ->ArgNames({"nodes", "threads"})
    ->Args({1, 1})
    ->Args({8, 1})
    ->Args({8, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same nodes and the same per-frame work (a fresh Frame, its slot writes),
// without the flow graph.
void BM_Engine_PlainLoop(benchmark::State& state) {
  const int nodes = int(state.range(0));
  const GraphConfig g = chain(nodes, false);
  RunContext run;
  std::vector<std::unique_ptr<Node>> objects;
  for (const auto& n : g.nodes)
    objects.push_back(n.spec->create_node(NodeContext{n.name, n.params, nullptr, run}));
  std::uint64_t frames = 0;
  for (auto _ : state) {
    for (int f = 0; f < kFramesPerRun; ++f) {
      auto frame = std::make_shared<Frame>();
      frame->index = std::uint64_t(f);
      for (auto& o : objects) o->process(*frame);
      benchmark::DoNotOptimize(frame.get());
    }
    frames += kFramesPerRun;
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
  // Seconds per frame and per node hop (printed with SI prefixes: 3.9u = 3.9 us).
  state.counters["s_per_frame"] =
      benchmark::Counter(double(frames), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["s_per_hop"] = benchmark::Counter(
      double(frames) * nodes, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Engine_PlainLoop)
    ->ArgNames({"nodes"})
    ->Arg(1)
    ->Arg(8)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Both variants in one iteration, so machine noise hits them alike: the engine's
// cost per node hop, and per frame as a share of a 30 ms frame budget.
void BM_Engine_Overhead(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const int nodes = int(state.range(0));
  const GraphConfig g = chain(nodes, false);
  RunContext run;
  std::vector<std::unique_ptr<Node>> objects;
  for (const auto& n : g.nodes)
    objects.push_back(n.spec->create_node(NodeContext{n.name, n.params, nullptr, run}));
  double graph_s = 0, loop_s = 0;
  std::uint64_t frames = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    RunOptions options;
    options.threads = 1;
    options.max_in_flight = 8;
    GraphRunner runner(g, options);
    frames += runner.run().frames_done;
    auto t1 = Clock::now();
    for (int f = 0; f < kFramesPerRun; ++f) {
      auto frame = std::make_shared<Frame>();
      frame->index = std::uint64_t(f);
      for (auto& o : objects) o->process(*frame);
      benchmark::DoNotOptimize(frame.get());
    }
    auto t2 = Clock::now();
    graph_s += std::chrono::duration<double>(t1 - t0).count();
    loop_s += std::chrono::duration<double>(t2 - t1).count();
  }
  const double per_frame = (graph_s - loop_s) / double(frames);
  state.counters["overhead_us_per_hop"] = per_frame / nodes * 1e6;
  state.counters["overhead_pct_of_30ms"] = per_frame / 0.030 * 100.0;
}
BENCHMARK(BM_Engine_Overhead)->ArgNames({"nodes"})->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond);

}  // namespace
