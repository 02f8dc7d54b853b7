// Run statistics: bounded latency recording.
#include <dirtflow/stats.h>

#include <gtest/gtest.h>

namespace dirtflow {
namespace {

TEST(LatencyRecorder, ExactWhileSmallBoundedAndUnbiasedWhenLarge) {
  LatencyRecorder small;
  for (int i = 1; i <= 100; ++i) small.add(i * 1e-3);
  const LatencySummary s = small.summary();
  EXPECT_EQ(s.count, 100u);
  EXPECT_NEAR(s.mean, 50.5e-3, 1e-12);
  EXPECT_DOUBLE_EQ(s.p50, 50e-3);  // nearest rank
  EXPECT_DOUBLE_EQ(s.p99, 99e-3);
  EXPECT_DOUBLE_EQ(s.max, 100e-3);

  // 200 000 samples uniform in [0, 1) into 1000 slots: count, mean and max stay
  // exact, the percentiles come from the reservoir (within sampling error).
  LatencyRecorder large(1000);
  for (int i = 0; i < 200000; ++i) large.add(double((i * 7919) % 200000) / 200000.0);
  const LatencySummary l = large.summary();
  EXPECT_EQ(l.count, 200000u);
  EXPECT_NEAR(l.mean, 0.5, 1e-5);
  EXPECT_NEAR(l.p50, 0.5, 0.06);
  EXPECT_NEAR(l.p95, 0.95, 0.03);
  EXPECT_DOUBLE_EQ(l.max, 199999.0 / 200000.0);
}

}  // namespace
}  // namespace dirtflow

namespace dirtflow {
namespace {

TEST(RunStatsJson, BytesThatAreNotUtf8DoNotAbortTheReport) {
  // Any byte string is a valid Linux path; a source report naming one must still give JSON.
  RunStats stats;
  stats.graph = "g";
  stats.source_report.push_back("skipped /data/sc\xe8ne/rgb.txt");
  stats.errors.push_back("bad \xff\xfe byte");
  std::string json;
  ASSERT_NO_THROW(json = stats.json());
  EXPECT_NE(json.find("skipped /data/sc\xef\xbf\xbdne/rgb.txt"), std::string::npos) << json;
  EXPECT_NE(json.find("\"graph\""), std::string::npos);
}

}  // namespace
}  // namespace dirtflow
