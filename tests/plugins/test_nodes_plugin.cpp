// Test plugins for the engine tests: a counting source, nodes that sleep for a
// random time, throw or skip on chosen frames, and a stateful node that checks
// frame order. Results are published into the run's scene slots at finish().
#include <dirtflow/plugin.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <random>
#include <thread>

namespace {

using namespace dirtflow;

void sleep_random(std::uint64_t index, std::uint64_t seed, int max_us) {
  if (max_us <= 0) return;
  std::mt19937_64 rng(seed * 1000003u + index);
  std::uniform_int_distribution<int> us(0, max_us);
  std::this_thread::sleep_for(std::chrono::microseconds(us(rng)));
}

// ---- test_counter: N frames, optional failure after K frames ----
class CounterSource : public Source {
 public:
  explicit CounterSource(const NodeContext& ctx)
      : frames_(ctx.params.get_int("frames")), fail_after_(ctx.params.get_int("fail_after")) {}
  bool next(Frame& frame) override {
    if (fail_after_ >= 0 && produced_ == fail_after_)
      throw std::runtime_error("counter broke down");
    if (produced_ >= frames_) return false;
    frame.timestamp = 0.033 * double(produced_++);
    return true;
  }
  std::optional<std::size_t> size_hint() const override { return std::size_t(frames_); }

 private:
  std::int64_t frames_, fail_after_, produced_ = 0;
};

// ---- test_work: sleeps, writes its slot, checks the slots it reads ----
class WorkNode : public Node {
 public:
  explicit WorkNode(const NodeContext& ctx)
      : name_(ctx.node_name),
        max_sleep_us_(int(ctx.params.get_int("max_sleep_us"))),
        throw_every_(ctx.params.get_int("throw_every")),
        skip_every_(ctx.params.get_int("skip_every")),
        writes_(ctx.params.get_string("writes")),
        reads_(ctx.params.get_strings("reads")),
        finish_sleep_ms_(int(ctx.params.get_int("finish_sleep_ms"))),
        run_(ctx.run) {}

  void process(Frame& frame) override {
    const int now = ++active_;
    int peak = peak_.load();
    while (now > peak && !peak_.compare_exchange_weak(peak, now)) {
    }
    sleep_random(frame.index, std::hash<std::string>{}(name_), max_sleep_us_);
    for (const auto& r : reads_) {
      // Every slot read must hold this frame's index (written upstream).
      Slot<std::int64_t> slot{r.c_str()};
      if (frame.get(slot) != std::int64_t(frame.index)) ++bad_reads_;
    }
    --active_;
    if (throw_every_ > 0 && frame.index % throw_every_ == 1)
      throw std::runtime_error("planned failure on frame " + std::to_string(frame.index));
    if (skip_every_ > 0 && frame.index % skip_every_ == 2) {
      frame.skip(name_, "planned skip");
      return;
    }
    if (!writes_.empty()) frame.set(Slot<std::int64_t>{writes_.c_str()}, std::int64_t(frame.index));
  }
  void finish() override {
    std::this_thread::sleep_for(std::chrono::milliseconds(finish_sleep_ms_));
    run_.scene.set(Slot<std::int64_t>{intern(name_ + ".peak_concurrency")},
                   std::int64_t(peak_.load()));
    run_.scene.set(Slot<std::int64_t>{intern(name_ + ".bad_reads")},
                   std::int64_t(bad_reads_.load()));
  }

  // Slot names must outlive the SlotMap entry; keep them in a static table.
  static const char* intern(const std::string& s) {
    static std::mutex m;
    static std::vector<std::unique_ptr<std::string>> table;
    std::lock_guard lock(m);
    table.push_back(std::make_unique<std::string>(s));
    return table.back()->c_str();
  }

 private:
  std::string name_;
  int max_sleep_us_;
  std::int64_t throw_every_, skip_every_;
  std::string writes_;
  std::vector<std::string> reads_;
  int finish_sleep_ms_;
  RunContext& run_;
  std::atomic<int> active_{0}, peak_{0}, bad_reads_{0};
};

// ---- test_order: stateful; records the order and any concurrent call ----
class OrderNode : public Node {
 public:
  explicit OrderNode(const NodeContext& ctx)
      : name_(ctx.node_name),
        max_sleep_us_(int(ctx.params.get_int("max_sleep_us"))),
        run_(ctx.run) {}
  void process(Frame& frame) override {
    if (++active_ > 1) ++overlaps_;
    sleep_random(frame.index, 7, max_sleep_us_);
    seen_.push_back(std::int64_t(frame.index));
    --active_;
  }
  void finish() override {
    run_.scene.set(Slot<std::vector<std::int64_t>>{WorkNode::intern(name_ + ".seen")}, seen_);
    run_.scene.set(Slot<std::int64_t>{WorkNode::intern(name_ + ".overlaps")},
                   std::int64_t(overlaps_));
  }

 private:
  std::string name_;
  int max_sleep_us_;
  RunContext& run_;
  std::vector<std::int64_t> seen_;
  std::atomic<int> active_{0}, overlaps_{0};
};

// ---- test_dual: one object that is both a Source and a Node, for a
// dynamic_cast across the library boundary ----
class DualSource : public Source, public Node {
 public:
  bool next(Frame&) override { return false; }
  void process(Frame&) override {}
};

SlotContract work_contract(const Params& p) {
  SlotContract c;
  for (const auto& r : p.get_strings("reads")) c.reads.push_back({r, type_name<std::int64_t>()});
  if (!p.get_string("writes").empty())
    c.writes.push_back({p.get_string("writes"), type_name<std::int64_t>()});
  return c;
}

void register_plugins(Registry& registry) {
  PluginSpec counter;
  counter.name = "test_counter";
  counter.kind = PluginKind::kSource;
  counter.description = "Emits empty frames numbered 0..frames-1.";
  counter.params = {
      ParamSpec::integer("frames", 100).range(0, 1e9).doc("number of frames"),
      ParamSpec::integer("fail_after", -1)
          .at_least(-1)
          .doc("throw when asked for this frame (-1: never)"),
  };
  counter.create_source = [](const NodeContext& ctx) {
    return std::make_unique<CounterSource>(ctx);
  };
  counter.accepts_input = [](const std::filesystem::path& p) { return p.extension() == ".count"; };
  registry.add(std::move(counter));

  PluginSpec work;
  work.name = "test_work";
  work.description = "Sleeps a random time, checks the slots it reads, writes its own.";
  work.params = {
      ParamSpec::integer("max_sleep_us", 200)
          .range(0, 1e6)
          .unit_of("us")
          .doc("upper bound of the sleep"),
      ParamSpec::integer("throw_every", 0)
          .at_least(0)
          .doc("throw on frames with index % n == 1 (0: never)"),
      ParamSpec::integer("skip_every", 0)
          .at_least(0)
          .doc("skip frames with index % n == 2 (0: never)"),
      ParamSpec::string("writes", "").doc("slot to write (int64 frame index)"),
      ParamSpec::strings("reads", {}).doc("slots to read and check"),
      ParamSpec::integer("finish_sleep_ms", 0)
          .range(0, 600000)
          .unit_of("ms")
          .doc("sleep in finish(), like a slow output writer"),
  };
  work.contract = work_contract;
  work.create_node = [](const NodeContext& ctx) { return std::make_unique<WorkNode>(ctx); };
  registry.add(std::move(work));

  PluginSpec order;
  order.name = "test_order";
  order.kind = PluginKind::kSink;
  order.description = "Stateful: records the order in which frames arrive.";
  order.stateful = true;
  order.params = {ParamSpec::integer("max_sleep_us", 50).range(0, 1e6).unit_of("us")};
  order.create_node = [](const NodeContext& ctx) { return std::make_unique<OrderNode>(ctx); };
  registry.add(std::move(order));

  PluginSpec dual;
  dual.name = "test_dual";
  dual.kind = PluginKind::kSource;
  dual.description = "A Source that is also a Node (typeinfo test).";
  dual.create_source = [](const NodeContext&) { return std::make_unique<DualSource>(); };
  registry.add(std::move(dual));
}

}  // namespace

DIRTFLOW_PLUGIN("test_nodes", "Engine test plugins", register_plugins)
