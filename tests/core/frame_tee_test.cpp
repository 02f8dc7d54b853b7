// FrameTee: several runs, side by side, get every frame of one source read once: the same
// frames in the same order as a run of their own, never sharing a frame's data, with at most
// `window` frames held; a source error reaches every run at the same frame; a run that stops
// early or never starts does not hold the others.
#include <dirtflow/frame_tee.h>
#include <dirtflow/runner.h>

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <thread>

namespace dirtflow {
namespace {

// Frame i: timestamp i / 10, every point (i, i, i); ends after `frames`, throws at `fail_at`.
std::atomic<int> g_reads{0};      // next() calls over every instance
std::atomic<int> g_instances{0};  // sources created

class CountingSource : public Source {
 public:
  explicit CountingSource(const NodeContext& ctx)
      : frames_(ctx.params.get_int("frames")), fail_at_(ctx.params.get_int("fail_at")) {
    ++g_instances;
    ctx.run.scene.set(Slot<std::string>{"scene_name"}, std::string("counted"));
  }
  bool next(Frame& frame) override {
    ++g_reads;
    if (next_ == fail_at_) throw std::runtime_error("bad chunk at frame " + std::to_string(next_));
    if (next_ >= frames_) return false;
    frame.timestamp = next_ / 10.0;
    const float v = float(next_);
    frame.cloud.points = cv::Mat(4, 4, CV_32FC3, cv::Scalar(v, v, v));
    frame.cloud.colour = cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3));
    ++next_;
    return true;
  }
  std::optional<std::size_t> size_hint() const override { return std::size_t(frames_); }
  std::vector<std::string> report() const override { return {std::to_string(next_) + " read"}; }

 private:
  const std::int64_t frames_, fail_at_;
  std::int64_t next_ = 0;
};

// Records the first point's x and then overwrites the cloud: a run whose frames shared data
// with another's would see the other's -1.
inline const Slot<float> kSeen{"seen"};
class ScribbleNode : public Node {
 public:
  void process(Frame& frame) override {
    frame.set(kSeen, frame.cloud.points.at<cv::Vec3f>(0, 0)[0]);
    frame.cloud.points.setTo(cv::Scalar(-1, -1, -1));
  }
};

struct Fixture {
  PluginSpec source, scribble;
  Fixture() {
    source.name = "counting_source";
    source.kind = PluginKind::kSource;
    source.params = {ParamSpec::integer("frames", 20), ParamSpec::integer("fail_at", -1)};
    source.create_source = [](const NodeContext& ctx) {
      return std::make_unique<CountingSource>(ctx);
    };
    scribble.name = "scribble";
    scribble.stateful = true;
    scribble.create_node = [](const NodeContext&) { return std::make_unique<ScribbleNode>(); };
  }
  GraphConfig graph(std::int64_t frames, std::int64_t fail_at = -1) const {
    GraphConfig g;
    g.name = "tee";
    g.source.name = kSourceNodeName;
    g.source.plugin = source.name;
    g.source.spec = &source;
    g.source.params = Params::defaults(source.params);
    g.source.params.set("frames", std::int64_t(frames));
    g.source.params.set("fail_at", std::int64_t(fail_at));
    NodeConfig n;
    n.name = "scribble";
    n.plugin = scribble.name;
    n.spec = &scribble;
    n.after = {kSourceNodeName};
    g.nodes.push_back(n);
    g.threads = 2;
    g.max_in_flight = 4;
    return g;
  }
};

struct Seen {
  std::map<std::uint64_t, std::pair<double, float>> frames;  // index -> (timestamp, first x)
  RunStats stats;
  std::string scene;
};

// Runs `runs` graphs through one tee (each in its own thread) and returns what each saw.
std::vector<Seen> run_through_tee(const GraphConfig& graph, std::size_t runs, FrameTee& tee) {
  std::vector<Seen> seen(runs);
  std::vector<GraphConfig> graphs(runs, graph);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < runs; ++i) {
    graphs[i].source = tee.source_for(graph.source, i);
    threads.emplace_back([&, i] {
      RunOptions options;
      options.output_dir = ::testing::TempDir();
      std::mutex m;
      options.on_frame = [&](const Frame& f) {
        std::lock_guard lock(m);
        seen[i].frames[f.index] = {f.timestamp, f.ok() ? f.get(kSeen) : -2.0f};
      };
      GraphRunner runner(graphs[i], options);
      seen[i].stats = runner.run();
      if (const auto* s = runner.context().scene.find(Slot<std::string>{"scene_name"}))
        seen[i].scene = *s;
      tee.release(i);
    });
  }
  for (auto& t : threads) t.join();
  return seen;
}

Seen run_alone(const GraphConfig& graph) {
  Seen seen;
  RunOptions options;
  options.output_dir = ::testing::TempDir();
  options.on_frame = [&](const Frame& f) {
    seen.frames[f.index] = {f.timestamp, f.ok() ? f.get(kSeen) : -2.0f};
  };
  GraphRunner runner(graph, options);
  seen.stats = runner.run();
  return seen;
}

TEST(FrameTee, EveryRunGetsEveryFrameReadOnceWithinTheWindow) {
  Fixture fx;
  const GraphConfig graph = fx.graph(50);
  const Seen alone = run_alone(graph);
  ASSERT_EQ(alone.frames.size(), 50u);
  g_reads = 0;
  g_instances = 0;
  FrameTee tee(4, 3);
  const auto seen = run_through_tee(graph, 4, tee);
  for (const auto& s : seen) {
    EXPECT_EQ(s.frames, alone.frames);  // same timestamps, same data, same order, none -1
    EXPECT_EQ(s.stats.frames_in, 50u);
    EXPECT_EQ(s.stats.source_report, std::vector<std::string>{"50 read"});
    EXPECT_EQ(s.scene, "counted");  // each run's own source instance published its scene
  }
  EXPECT_EQ(g_instances.load(), 4);
  EXPECT_EQ(g_reads.load(), 51);  // 50 frames and the end of the stream, once
  const FrameTeeStats stats = tee.stats();
  EXPECT_EQ(stats.frames_read, 50u);
  EXPECT_EQ(stats.frames_handed_out, 200u);
  EXPECT_LE(stats.peak_buffered, 3u);
  EXPECT_GE(stats.peak_buffered, 1u);
}

TEST(FrameTee, ASourceErrorReachesEveryRunAtTheSameFrame) {
  Fixture fx;
  const GraphConfig graph = fx.graph(50, 17);
  const Seen alone = run_alone(graph);
  ASSERT_EQ(alone.stats.errors.size(), 1u);
  FrameTee tee(3, 2);
  const auto seen = run_through_tee(graph, 3, tee);
  for (const auto& s : seen) {
    EXPECT_EQ(s.frames, alone.frames);
    EXPECT_EQ(s.stats.errors, alone.stats.errors);  // "... failed after 17 frames: bad chunk ..."
  }
  EXPECT_NE(alone.stats.errors[0].find("failed after 17 frames: bad chunk at frame 17"),
            std::string::npos)
      << alone.stats.errors[0];
}

TEST(FrameTee, ARunThatNeverReadsDoesNotHoldTheOthers) {
  Fixture fx;
  const GraphConfig graph = fx.graph(30);
  FrameTee tee(3, 2);
  std::vector<GraphConfig> graphs(2, graph);
  for (std::size_t i = 0; i < 2; ++i) graphs[i].source = tee.source_for(graph.source, i);
  (void)tee.source_for(graph.source, 2);  // run 2 never starts
  std::vector<std::uint64_t> frames(2);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < 2; ++i)
    threads.emplace_back([&, i] {
      RunOptions options;
      options.output_dir = ::testing::TempDir();
      GraphRunner runner(graphs[i], options);
      frames[i] = runner.run().frames_in;
      tee.release(i);
    });
  tee.release(2);  // as its thread would after a failed start
  for (auto& t : threads) t.join();
  EXPECT_EQ(frames, (std::vector<std::uint64_t>{30, 30}));
}

TEST(FrameTee, SourceDifferenceNamesThePluginOrParameter) {
  Fixture fx;
  const GraphConfig a = fx.graph(20), b = fx.graph(21);
  EXPECT_EQ(FrameTee::source_difference(a.source, a.source), "");
  EXPECT_EQ(FrameTee::source_difference(a.source, b.source), "source parameter frames: 20 vs 21");
  GraphConfig c = a;
  c.source.plugin = "other_source";
  EXPECT_EQ(FrameTee::source_difference(a.source, c.source),
            "source plugin counting_source vs other_source");
}

}  // namespace
}  // namespace dirtflow
