#include <dirtflow/log.h>
#include <dirtflow/runner.h>

#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_scheduler_observer.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

namespace dirtflow {

namespace flow = oneapi::tbb::flow;
using Clock = std::chrono::steady_clock;

namespace {

// OpenCV's thread count is process-wide and cv::setNumThreads is not safe to call from two
// threads at once (its TBB back end re-creates a global arena): several runners may run at
// the same time (dirtflow eval runs scenes side by side), so the first one to start switches
// OpenCV's pool off and the last one to end restores what it was, under one lock. A pool of one
// thread (a caller that runs several runners set it so for all of them, as dirtflow eval does)
// is left alone: switching it back on between two runners would re-create the arena while the
// caller's other threads may be using it.
class OpenCvThreadsOff {
 public:
  OpenCvThreadsOff() {
    std::lock_guard lock(mutex());
    if (users()++ == 0) {
      saved() = cv::getNumThreads();
      if (saved() > 1) cv::setNumThreads(0);
    }
  }
  ~OpenCvThreadsOff() {
    std::lock_guard lock(mutex());
    if (--users() == 0 && saved() > 1) cv::setNumThreads(saved());
  }
  OpenCvThreadsOff(const OpenCvThreadsOff&) = delete;
  OpenCvThreadsOff& operator=(const OpenCvThreadsOff&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& users() {
    static int n = 0;
    return n;
  }
  static int& saved() {
    static int threads = 0;
    return threads;
  }
};

// The nice value of the calling thread: on Linux, setpriority and getpriority on a thread id
// concern that thread alone.
int this_thread_nice() {
  errno = 0;
  const int nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
  return errno == 0 ? nice : 0;
}

void set_this_thread_nice(int nice) {
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice);
}

// RunOptions::worker_nice: every thread that joins the graph's arena (its workers and the thread
// that runs the graph) runs `nicer_by` steps nicer than the thread that started the run, and
// gets its own value back when it leaves, where the process may raise a priority again
// (CAP_SYS_NICE, RLIMIT_NICE); elsewhere the threads stay nicer after the run.
class NicerThreads : public oneapi::tbb::task_scheduler_observer {
 public:
  NicerThreads(oneapi::tbb::task_arena& arena, int nicer_by)
      : task_scheduler_observer(arena), nice_(std::min(kNicest, this_thread_nice() + nicer_by)) {
    if (nicer_by > 0) observe(true);
  }
  ~NicerThreads() override { observe(false); }
  NicerThreads(const NicerThreads&) = delete;
  NicerThreads& operator=(const NicerThreads&) = delete;

  void on_scheduler_entry(bool) override {
    own_nice() = this_thread_nice();
    set_this_thread_nice(nice_);
  }
  void on_scheduler_exit(bool) override { set_this_thread_nice(own_nice()); }

 private:
  static constexpr int kNicest = 19;
  static int& own_nice() {
    thread_local int nice = 0;
    return nice;
  }
  const int nice_;
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Everything the runner keeps about one node while the graph runs.
struct NodeRuntime {
  const NodeConfig* config = nullptr;
  std::unique_ptr<Node> node;
  std::shared_ptr<spdlog::logger> log;
  std::atomic<std::uint64_t> frames{0}, skipped{0}, failed{0}, passed_through{0};
  std::atomic<std::int64_t> busy_ns{0};
  LatencyRecorder latency;

  // The node body: never lets an exception escape into the flow graph.
  void process(Frame& frame) {
    if (!frame.ok()) {
      ++passed_through;
      return;
    }
    const auto t0 = Clock::now();
    try {
      node->process(frame);
      if (frame.status() == FrameStatus::kSkipped && frame.status_node() == config->name) ++skipped;
    } catch (const std::exception& e) {
      frame.fail(config->name, e.what());
      ++failed;
    } catch (...) {
      frame.fail(config->name, "unknown exception");
      ++failed;
    }
    const auto dt = Clock::now() - t0;
    ++frames;
    busy_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(dt).count();
    latency.add(std::chrono::duration<double>(dt).count());
  }
};

}  // namespace

struct GraphRunner::Impl {
  const GraphConfig& graph;
  RunOptions options;
  RunContext context;

  explicit Impl(const GraphConfig& g, RunOptions o) : graph(g), options(std::move(o)) {
    context.graph_name = graph.name;
    context.graph_file = graph.file;
    context.output_dir = options.output_dir;
  }

  std::unique_ptr<Source> source;
  std::vector<std::unique_ptr<NodeRuntime>> nodes;

  // Run accounting (the exit node is serial; the counters are read after the run).
  std::atomic<std::uint64_t> frames_in{0};
  std::atomic<std::int64_t> in_flight{0};
  std::atomic<std::int64_t> peak_in_flight{0};
  std::uint64_t done = 0, skipped = 0, failed = 0;
  LatencyRecorder end_to_end;
  std::vector<FrameFailure> failures;
  std::map<std::string, std::uint64_t> skip_reasons;
  std::string source_error;
  std::string callback_error;
  std::string abort_reason;

  void create_nodes();
  void run_flow_graph(int threads, int max_in_flight, Clock::time_point start);
  void exit_frame(const FramePtr& frame, Clock::time_point start);
};

void GraphRunner::Impl::create_nodes() {
  auto make_context = [&](const NodeConfig& cfg) {
    return NodeContext{cfg.name, cfg.params, node_logger(cfg.name), context};
  };
  auto cannot_start = [](const NodeConfig& cfg, const std::string& why) {
    return RunError("node '" + cfg.name + "' (plugin '" + cfg.plugin + "') cannot start: " + why);
  };
  auto log_params = [](const NodeConfig& cfg, const std::shared_ptr<spdlog::logger>& log) {
    std::string text;
    for (const auto& [name, value] : cfg.params.values())
      text += (text.empty() ? "" : ", ") + name + ": " + format_value(value);
    log->info("plugin {} with {{{}}}", cfg.plugin, text);
  };

  if (!graph.source.spec || !graph.source.spec->create_source)
    throw RunError("the graph has no valid source");
  try {
    auto ctx = make_context(graph.source);
    log_params(graph.source, ctx.log);
    source = graph.source.spec->create_source(ctx);
  } catch (const std::exception& e) {
    throw cannot_start(graph.source, e.what());
  }
  if (!source) throw cannot_start(graph.source, "its factory returned nothing");

  for (const auto& cfg : graph.nodes) {
    if (!cfg.spec || !cfg.spec->create_node) throw cannot_start(cfg, "no factory");
    auto rt = std::make_unique<NodeRuntime>();
    rt->config = &cfg;
    try {
      auto ctx = make_context(cfg);
      rt->log = ctx.log;
      log_params(cfg, rt->log);
      rt->node = cfg.spec->create_node(ctx);
    } catch (const std::exception& e) {
      throw cannot_start(cfg, e.what());
    }
    if (!rt->node) throw cannot_start(cfg, "its factory returned nothing");
    nodes.push_back(std::move(rt));
  }
}

void GraphRunner::Impl::exit_frame(const FramePtr& frame, Clock::time_point start) {
  end_to_end.add(seconds_since(frame->created_at));
  switch (frame->status()) {
    case FrameStatus::kOk:
      ++done;
      break;
    case FrameStatus::kSkipped:
      ++skipped;
      ++skip_reasons[frame->status_node() + ": " + frame->status_reason()];
      break;
    case FrameStatus::kFailed:
      ++failed;
      if (failures.size() < 100)
        failures.push_back({frame->index, frame->status_node(), frame->status_reason()});
      engine_logger()->warn("frame {} failed in node '{}': {}", frame->index, frame->status_node(),
                            frame->status_reason());
      if (options.fail_fast && !context.stop_requested.exchange(true))
        abort_reason = "--fail-fast: frame " + std::to_string(frame->index) + " failed in node '" +
                       frame->status_node() + "'";
      break;
  }
  if (options.on_frame) options.on_frame(*frame);
  if (options.progress) {
    RunProgress p;
    p.frames_done = done + skipped + failed;
    p.frames_total = source->size_hint();
    if (options.max_frames && (!p.frames_total || *p.frames_total > *options.max_frames))
      p.frames_total = *options.max_frames;
    p.elapsed_seconds = seconds_since(start);
    options.progress(p);
  }
}

void GraphRunner::Impl::run_flow_graph(int threads, int max_in_flight, Clock::time_point start) {
  flow::graph g;

  // Source: called by one thread at a time. Stops on end of stream, on a stop
  // request (signal, --fail-fast) and after max_frames.
  flow::input_node<FramePtr> input(g, [&](oneapi::tbb::flow_control& fc) -> FramePtr {
    if (context.stop_requested.load() || (options.max_frames && frames_in >= *options.max_frames)) {
      fc.stop();
      return nullptr;
    }
    auto frame = std::make_shared<Frame>();
    bool more = false;
    try {
      more = source->next(*frame);
    } catch (const std::exception& e) {
      source_error = e.what();
    } catch (...) {
      source_error = "unknown exception";
    }
    if (!more) {
      fc.stop();
      return nullptr;
    }
    frame->index = frames_in++;
    frame->created_at = Clock::now();
    return frame;
  });

  // At most max_in_flight frames between the limiter and the exit node. The
  // decrement port takes an int (not continue_msg) so that the single exit node
  // returns exactly one token per frame (oneTBB issue #419).
  flow::limiter_node<FramePtr, int> limiter(g, static_cast<std::size_t>(max_in_flight));
  flow::function_node<FramePtr, FramePtr> entry(g, flow::unlimited, [&](FramePtr f) {
    const auto now = ++in_flight;
    auto peak = peak_in_flight.load();
    while (now > peak && !peak_in_flight.compare_exchange_weak(peak, now)) {
    }
    return f;
  });
  flow::make_edge(input, limiter);
  flow::make_edge(limiter, entry);

  // Owners of the flow nodes we create (they must outlive wait_for_all).
  std::vector<std::unique_ptr<flow::graph_node>> owned;
  using FrameNode = flow::function_node<FramePtr, FramePtr>;
  using FrameSender = flow::sender<FramePtr>;
  using Join2 = flow::join_node<std::tuple<FramePtr, FramePtr>, flow::key_matching<std::uint64_t>>;

  // Joins several senders into one by frame index (binary joins chained).
  auto join_all = [&](std::vector<FrameSender*> inputs) -> FrameSender* {
    FrameSender* acc = inputs.front();
    for (std::size_t i = 1; i < inputs.size(); ++i) {
      auto join = std::make_unique<Join2>(
          g, [](const FramePtr& f) { return f->index; },
          [](const FramePtr& f) { return f->index; });
      auto merge = std::make_unique<flow::function_node<std::tuple<FramePtr, FramePtr>, FramePtr>>(
          g, flow::unlimited,
          [](const std::tuple<FramePtr, FramePtr>& t) { return std::get<0>(t); });
      flow::make_edge(*acc, flow::input_port<0>(*join));
      flow::make_edge(*inputs[i], flow::input_port<1>(*join));
      flow::make_edge(*join, *merge);
      acc = merge.get();
      owned.push_back(std::move(join));
      owned.push_back(std::move(merge));
    }
    return acc;
  };

  std::map<std::string, FrameSender*> outputs{{kSourceNodeName, &entry}};
  std::map<std::string, int> successors;
  for (const auto& cfg : graph.nodes)
    for (const auto& up : cfg.after) ++successors[up];

  for (auto& rt : nodes) {
    const NodeConfig& cfg = *rt->config;
    const bool stateful = cfg.spec->stateful;
    NodeRuntime* r = rt.get();
    auto fn =
        std::make_unique<FrameNode>(g, stateful ? flow::serial : flow::unlimited, [r](FramePtr f) {
          r->process(*f);
          return f;
        });
    std::vector<FrameSender*> ups;
    for (const auto& up : cfg.after) ups.push_back(outputs.at(up));
    if (ups.empty()) ups.push_back(&entry);
    FrameSender* upstream = join_all(ups);
    if (stateful) {
      // A serial node alone does not restore order after parallel nodes: the
      // sequencer releases frames strictly by index.
      auto seq = std::make_unique<flow::sequencer_node<FramePtr>>(
          g, [](const FramePtr& f) { return f->index; });
      flow::make_edge(*upstream, *seq);
      flow::make_edge(*seq, *fn);
      owned.push_back(std::move(seq));
    } else {
      flow::make_edge(*upstream, *fn);
    }
    outputs[cfg.name] = fn.get();
    owned.push_back(std::move(fn));
  }

  // Every terminal node (no successor) feeds the exit, joined by frame index.
  std::vector<FrameSender*> terminals;
  for (const auto& cfg : graph.nodes)
    if (!successors.count(cfg.name)) terminals.push_back(outputs.at(cfg.name));
  if (terminals.empty()) terminals.push_back(&entry);
  FrameSender* last = join_all(terminals);

  flow::function_node<FramePtr, int> exit(g, flow::serial, [&](FramePtr f) {
    --in_flight;
    try {
      exit_frame(f, start);
    } catch (const std::exception& e) {
      // A throwing progress/on_frame callback must not cancel the flow graph.
      if (callback_error.empty()) callback_error = e.what();
    } catch (...) {
      if (callback_error.empty()) callback_error = "unknown exception";
    }
    return 1;  // one limiter token back, whatever happened
  });
  flow::make_edge(*last, exit);
  flow::make_edge(exit, limiter.decrementer());

  input.activate();
  g.wait_for_all();
  (void)threads;
}

GraphRunner::GraphRunner(const GraphConfig& graph, RunOptions options)
    : impl_(std::make_unique<Impl>(graph, std::move(options))) {}

GraphRunner::~GraphRunner() = default;

RunContext& GraphRunner::context() { return impl_->context; }

void GraphRunner::request_stop() { impl_->context.stop_requested = true; }

RunStats GraphRunner::run() {
  Impl& m = *impl_;
  const GraphConfig& graph = m.graph;
  const int threads = m.options.threads > 0 ? m.options.threads
                      : graph.threads > 0
                          ? graph.threads
                          : std::clamp(int(std::thread::hardware_concurrency()), 1, kMaxThreads);
  const int max_in_flight =
      m.options.max_in_flight > 0 ? m.options.max_in_flight : graph.max_in_flight;
  if (max_in_flight < 1 || max_in_flight > kMaxInFlight)
    throw RunError("max_in_flight must be in [1, " + std::to_string(kMaxInFlight) + "], got " +
                   std::to_string(max_in_flight));
  if (threads < 1 || threads > kMaxThreads)
    throw RunError("threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                   std::to_string(threads));

  std::error_code ec;
  if (!m.context.output_dir.empty()) {
    std::filesystem::create_directories(m.context.output_dir, ec);
    if (ec)
      throw RunError("cannot create output folder '" + m.context.output_dir.string() +
                     "': " + ec.message());
  }

  m.create_nodes();

  const auto start = Clock::now();
  {
    // The flow graph owns the cores: OpenCV's own thread pool inside a node would
    // oversubscribe them and make stage times depend on what runs beside.
    const OpenCvThreadsOff opencv_off;
    // Allow more workers than cores when asked (the flow graph's arena is capped at
    // `threads`; the global pool must be at least as large). The limit is process-wide and
    // the smallest active one wins, so it is only ever raised, never lowered: a runner asking
    // for one thread must not throttle another running beside it (dirtflow eval --jobs).
    std::optional<oneapi::tbb::global_control> parallelism;
    if (threads > oneapi::tbb::info::default_concurrency())
      parallelism.emplace(oneapi::tbb::global_control::max_allowed_parallelism,
                          static_cast<std::size_t>(threads));
    oneapi::tbb::task_arena arena(threads);
    NicerThreads nicer(arena, m.options.worker_nice);
    arena.execute([&] { m.run_flow_graph(threads, max_in_flight, start); });
  }
  const double wall = seconds_since(start);

  // finish(): nodes in topological order, so a sink sees its upstream finished. A run that
  // broke down (source error, stop, abort) before any frame got through has nothing to write:
  // its sinks would replace the outputs of an earlier run in the same folder with empty ones.
  std::vector<std::string> finish_errors;
  const bool broke_down =
      !m.source_error.empty() || !m.abort_reason.empty() || m.context.stop_requested;
  const bool nothing_to_write = broke_down && m.done == 0;
  if (nothing_to_write)
    finish_errors.push_back(
        "no frame was processed: outputs not written (the files of an earlier run are kept)");
  for (auto& rt : m.nodes) {
    if (nothing_to_write) break;
    try {
      rt->node->finish();
    } catch (const std::exception& e) {
      finish_errors.push_back("node '" + rt->config->name + "' failed to finish: " + e.what());
    }
  }

  RunStats stats;
  stats.graph = graph.name;
  stats.threads = threads;
  stats.max_in_flight = max_in_flight;
  stats.frames_in = m.frames_in;
  stats.frames_done = m.done;
  stats.frames_skipped = m.skipped;
  stats.frames_failed = m.failed;
  stats.max_frames_in_flight = static_cast<std::uint64_t>(m.peak_in_flight.load());
  stats.wall_seconds = wall;
  stats.frames_per_second = wall > 0 ? double(m.frames_in) / wall : 0;
  stats.end_to_end = m.end_to_end.summary();
  for (auto& rt : m.nodes) {
    NodeStats n;
    n.name = rt->config->name;
    n.plugin = rt->config->plugin;
    n.frames = rt->frames;
    n.skipped = rt->skipped;
    n.failed = rt->failed;
    n.passed_through = rt->passed_through;
    n.latency = rt->latency.summary();
    n.busy_seconds = double(rt->busy_ns.load()) * 1e-9;
    stats.nodes.push_back(std::move(n));
  }
  stats.failures = m.failures;
  for (const auto& [reason, count] : m.skip_reasons)
    stats.skip_reasons.push_back(reason + " (" + std::to_string(count) + " frames)");
  stats.source_report = m.source->report();
  if (!m.abort_reason.empty()) {
    stats.aborted = true;
    stats.abort_reason = m.abort_reason;
  } else if (m.context.stop_requested) {
    stats.aborted = true;
    stats.abort_reason = "stop requested";
  }
  if (!m.source_error.empty())
    stats.errors.push_back("source '" + graph.source.plugin + "' failed after " +
                           std::to_string(m.frames_in.load()) + " frames: " + m.source_error);
  if (!m.callback_error.empty())
    stats.errors.push_back("frame callback failed: " + m.callback_error);
  for (auto& e : finish_errors) stats.errors.push_back(std::move(e));
  return stats;
}

}  // namespace dirtflow
