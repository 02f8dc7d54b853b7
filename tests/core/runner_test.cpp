// The TBB runner under load: many threads, several frames in flight, random
// sleeps, nodes that throw and skip. Asserts order, accounting and the limiter.
#include <dirtflow/runner.h>

#include "test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <mutex>
#include <thread>
#include <type_traits>

namespace dirtflow {
namespace {

using testing::GraphBuilder;
using testing::test_plugin;

class RunnerTest : public ::testing::Test {
 protected:
  void SetUp() override { loader_.load_library(test_plugin("test_nodes")); }
  std::int64_t scene_int(GraphRunner& runner, const std::string& name) {
    return runner.context().scene.get(Slot<std::int64_t>{name.c_str()});
  }
  std::vector<std::int64_t> seen(GraphRunner& runner, const std::string& node) {
    const std::string name = node + ".seen";
    return runner.context().scene.get(Slot<std::vector<std::int64_t>>{name.c_str()});
  }
  Registry registry_;
  PluginLoader loader_{registry_};
};

// The runner keeps a reference to its graph: a temporary one would dangle before run() (a
// node's parameters then read freed memory), so it does not compile.
static_assert(std::is_constructible_v<GraphRunner, const GraphConfig&, RunOptions>);
static_assert(!std::is_constructible_v<GraphRunner, GraphConfig&&, RunOptions>);

std::vector<std::string> reads(std::initializer_list<const char*> r) {
  return {r.begin(), r.end()};
}

TEST_F(RunnerTest, PipelinedFanOutJoinKeepsOrderAndAccountsForEveryFrame) {
  constexpr int kFrames = 1200;
  constexpr int kInFlight = 6;
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(kFrames)}})
          .node("a", "test_work",
                {{"writes", std::string("a")}, {"max_sleep_us", std::int64_t(300)}}, {"source"})
          .node("b", "test_work",
                {{"reads", reads({"a"})},
                 {"writes", std::string("b")},
                 {"max_sleep_us", std::int64_t(400)}},
                {"a"})
          .node("c", "test_work",
                {{"reads", reads({"a"})},
                 {"writes", std::string("c")},
                 {"throw_every", std::int64_t(50)},
                 {"skip_every", std::int64_t(40)}},
                {"a"})
          .node("order", "test_order", {}, {"b", "c"})
          .threads(8)
          .max_in_flight(kInFlight)
          .build();
  GraphRunner runner(graph, {});
  const RunStats stats = runner.run();

  // Failures on index % 50 == 1, skips on index % 40 == 2 (never the same frame).
  const std::uint64_t expected_failed = (kFrames - 1) / 50 + 1;   // 1, 51, ..., 1151
  const std::uint64_t expected_skipped = (kFrames - 2) / 40 + 1;  // 2, 42, ..., 1162
  EXPECT_EQ(stats.frames_in, std::uint64_t(kFrames));
  EXPECT_EQ(stats.frames_failed, expected_failed);
  EXPECT_EQ(stats.frames_skipped, expected_skipped);
  EXPECT_EQ(stats.frames_done, kFrames - expected_failed - expected_skipped);
  EXPECT_EQ(stats.frames_in, stats.frames_done + stats.frames_skipped + stats.frames_failed);
  EXPECT_TRUE(stats.errors.empty());
  EXPECT_FALSE(stats.aborted);

  // The limiter never lets more than max_in_flight frames in, and pipelining happened.
  EXPECT_LE(stats.max_frames_in_flight, std::uint64_t(kInFlight));
  EXPECT_GT(stats.max_frames_in_flight, 1u);
  EXPECT_GT(scene_int(runner, "b.peak_concurrency"), 1);

  // Parallel branches saw the slot their upstream wrote, for every frame.
  EXPECT_EQ(scene_int(runner, "b.bad_reads"), 0);
  EXPECT_EQ(scene_int(runner, "c.bad_reads"), 0);

  // The stateful node saw every ok frame exactly once, strictly in order, never concurrently.
  const auto order = seen(runner, "order");
  ASSERT_EQ(order.size(), stats.frames_done);
  for (std::size_t i = 1; i < order.size(); ++i) ASSERT_LT(order[i - 1], order[i]) << "at " << i;
  EXPECT_EQ(scene_int(runner, "order.overlaps"), 0);

  // Per-node statistics.
  ASSERT_EQ(stats.nodes.size(), 4u);
  const NodeStats& c = stats.nodes[2];
  EXPECT_EQ(c.name, "c");
  EXPECT_EQ(c.failed, expected_failed);
  EXPECT_EQ(c.skipped, expected_skipped);
  EXPECT_EQ(c.frames, std::uint64_t(kFrames));
  EXPECT_EQ(stats.nodes[3].passed_through, expected_failed + expected_skipped);
  // b runs beside c: a frame c skipped or failed first reaches b already marked,
  // and b passes it through. Either way b saw every frame once.
  EXPECT_EQ(stats.nodes[1].frames + stats.nodes[1].passed_through, std::uint64_t(kFrames));
  EXPECT_EQ(stats.nodes[1].latency.count, stats.nodes[1].frames);
  EXPECT_GT(stats.nodes[1].latency.p99, 0.0);
  ASSERT_FALSE(stats.failures.empty());
  EXPECT_EQ(stats.failures[0].node, "c");
  EXPECT_THAT(stats.failures[0].message, ::testing::HasSubstr("planned failure"));
  EXPECT_THAT(stats.json(), ::testing::HasSubstr("\"frames_per_second\""));
  EXPECT_THAT(stats.table(), ::testing::HasSubstr("order"));
}

TEST_F(RunnerTest, SingleThreadRunsTheSameGraph) {
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(200)}})
          .node("a", "test_work", {{"max_sleep_us", std::int64_t(0)}}, {"source"})
          .node("order", "test_order", {{"max_sleep_us", std::int64_t(0)}}, {"a"})
          .threads(1)
          .max_in_flight(4)
          .build();
  GraphRunner runner(graph, {});
  const RunStats stats = runner.run();
  EXPECT_EQ(stats.frames_done, 200u);
  EXPECT_EQ(seen(runner, "order").size(), 200u);
}

int this_thread_nice() { return getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid))); }

TEST_F(RunnerTest, WorkerNiceRunsEveryFrameOnANicerThread) {
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(200)}})
          .node("a", "test_work", {{"max_sleep_us", std::int64_t(200)}}, {"source"})
          .threads(2)
          .max_in_flight(4)
          .build();
  const int caller_nice = this_thread_nice();
  std::mutex mutex;
  std::vector<int> nice_at_exit;
  RunOptions options;
  options.worker_nice = 5;
  options.on_frame = [&](const Frame&) {
    std::lock_guard lock(mutex);
    nice_at_exit.push_back(this_thread_nice());
  };
  GraphRunner runner(graph, options);
  const RunStats stats = runner.run();
  EXPECT_EQ(stats.frames_done, 200u);
  ASSERT_EQ(nice_at_exit.size(), 200u);
  const int expected = std::min(19, caller_nice + 5);
  EXPECT_EQ(std::count(nice_at_exit.begin(), nice_at_exit.end(), expected), 200);
}

TEST_F(RunnerTest, FailFastStopsTakingFrames) {
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(5000)}})
          .node("a", "test_work",
                {{"throw_every", std::int64_t(100)}, {"max_sleep_us", std::int64_t(100)}},
                {"source"})
          .threads(4)
          .max_in_flight(4)
          .build();
  RunOptions options;
  options.fail_fast = true;
  GraphRunner runner(graph, options);
  const RunStats stats = runner.run();
  EXPECT_TRUE(stats.aborted);
  EXPECT_THAT(stats.abort_reason, ::testing::HasSubstr("frame 1 failed in node 'a'"));
  EXPECT_LT(stats.frames_in, 100u);
  EXPECT_EQ(stats.frames_in, stats.frames_done + stats.frames_skipped + stats.frames_failed);
}

TEST_F(RunnerTest, SourceFailureEndsTheRunWithAnErrorAndKeepsTheAccounting) {
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(100)}, {"fail_after", std::int64_t(30)}})
          .node("order", "test_order", {}, {"source"})
          .threads(2)
          .build();
  GraphRunner runner(graph, {});
  const RunStats stats = runner.run();
  EXPECT_EQ(stats.frames_in, 30u);
  EXPECT_EQ(stats.frames_done, 30u);
  ASSERT_EQ(stats.errors.size(), 1u);
  EXPECT_THAT(stats.errors[0], ::testing::HasSubstr("counter broke down"));
  EXPECT_EQ(seen(runner, "order").size(), 30u);  // finish() still ran
}

// A source that fails before its first frame leaves nothing to write: no node's finish() runs,
// so the writers cannot replace an earlier run's outputs with empty ones.
TEST_F(RunnerTest, SourceFailingBeforeTheFirstFrameWritesNothing) {
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(100)}, {"fail_after", std::int64_t(0)}})
          .node("order", "test_order", {}, {"source"})
          .threads(2)
          .build();
  GraphRunner runner(graph, {});
  const RunStats stats = runner.run();
  EXPECT_EQ(stats.frames_in, 0u);
  EXPECT_EQ(stats.frames_done, 0u);
  ASSERT_EQ(stats.errors.size(), 2u);
  EXPECT_THAT(stats.errors[0], ::testing::HasSubstr("counter broke down"));
  EXPECT_EQ(stats.errors[1],
            "no frame was processed: outputs not written (the files of an earlier run are kept)");
  EXPECT_FALSE(runner.context().scene.has("order.seen"));  // finish() did not run
}

TEST_F(RunnerTest, StopRequestFromAnotherThreadDrainsTheGraph) {
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(1000000)}})
          .node("a", "test_work", {{"max_sleep_us", std::int64_t(200)}}, {"source"})
          .node("order", "test_order", {}, {"a"})
          .threads(4)
          .build();
  GraphRunner runner(graph, {});
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    runner.request_stop();
  });
  const RunStats stats = runner.run();
  stopper.join();
  EXPECT_TRUE(stats.aborted);
  EXPECT_LT(stats.frames_in, 1000000u);
  EXPECT_EQ(stats.frames_in, stats.frames_done);
  EXPECT_EQ(seen(runner, "order").size(), stats.frames_done);
}

TEST_F(RunnerTest, MaxFramesAndProgressCallback) {
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(100)}})
          .node("a", "test_work", {{"max_sleep_us", std::int64_t(0)}}, {"source"})
          .build();
  RunOptions options;
  options.max_frames = 25;
  std::uint64_t calls = 0, last = 0;
  options.progress = [&](const RunProgress& p) {
    ++calls;
    last = p.frames_done;
    EXPECT_EQ(p.frames_total.value_or(0), 25u);
  };
  GraphRunner runner(graph, options);
  const RunStats stats = runner.run();
  EXPECT_EQ(stats.frames_in, 25u);
  EXPECT_EQ(calls, 25u);
  EXPECT_EQ(last, 25u);
}

TEST_F(RunnerTest, AThrowingFrameCallbackDoesNotWedgeTheGraph) {
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(50)}})
          .node("a", "test_work", {{"max_sleep_us", std::int64_t(0)}}, {"source"})
          .threads(2)
          .build();
  RunOptions options;
  options.on_frame = [](const Frame& f) {
    if (f.index == 3) throw std::runtime_error("callback broke");
  };
  GraphRunner runner(graph, options);
  const RunStats stats = runner.run();
  EXPECT_EQ(stats.frames_in, 50u);
  EXPECT_EQ(stats.frames_done, 50u);
  ASSERT_EQ(stats.errors.size(), 1u);
  EXPECT_THAT(stats.errors[0], ::testing::HasSubstr("frame callback failed: callback broke"));
}

}  // namespace
}  // namespace dirtflow

#include <opencv2/core/utility.hpp>

namespace dirtflow {
namespace {

// dirtflow eval runs several scenes side by side, one runner each: the process-wide settings a
// runner changes for its run (OpenCV's thread pool off) must survive runners that start and end
// at any time, and come back when the last one ends.
TEST_F(RunnerTest, RunnersSideBySideRestoreOpenCvsThreadsWhenTheLastEnds) {
  const GraphConfig graph =
      GraphBuilder(registry_)
          .source("test_counter", {{"frames", std::int64_t(20)}})
          .node("a", "test_work", {{"max_sleep_us", std::int64_t(200)}}, {"source"})
          .threads(1)
          .max_in_flight(2)
          .build();
  cv::setNumThreads(3);
  std::atomic<int> frames{0};
  auto worker = [&] {
    for (int i = 0; i < 40; ++i) {
      GraphRunner runner(graph, {});
      frames += static_cast<int>(runner.run().frames_done);
    }
  };
  std::thread a(worker), b(worker), c(worker);
  a.join();
  b.join();
  c.join();
  EXPECT_EQ(frames.load(), 3 * 40 * 20);
  EXPECT_EQ(cv::getNumThreads(), 3);
  cv::setNumThreads(-1);
}

}  // namespace
}  // namespace dirtflow
