// The one-pass evaluation maps exactly what the graph maps: `dirtflow eval` replaces a graph's
// dirt_threshold + dirt_map by multi_threshold_map; its .map files at the graph's T_d must equal
// the dirt_map counters of a plain run of the same graph on the same frames (filled footprint
// with visible-view observations in default, cross footprint with floor-inlier observations
// in ipa2013).
#include <dirtflow/graph.h>
#include <dirtflow/plugin_loader.h>
#include <dirtflow/runner.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "common/slots.h"
#include "dirt_map/dirt_map.h"
#include "io/map_writers.h"

namespace dirtflow {
namespace {

namespace fs = std::filesystem;

TEST(EvalMultiThresholdMap, SameCountsAsTheGraphsOwnThresholdAndMap) {
  Registry registry;
  PluginLoader loader(registry);
  loader.load_directory(DIRTFLOW_PLUGIN_DIR);
  const fs::path out =
      fs::temp_directory_path() / ("dirtflow_eval_multi_" + std::to_string(::getpid()));
  fs::remove_all(out);
  for (const char* name : {"default", "ipa2013"}) {
    SCOPED_TRACE(name);
    const fs::path file = fs::path(DIRTFLOW_SOURCE_DIR) / "graphs" / (std::string(name) + ".yaml");
    // The plain graph, sinks and all, on 8 frames of office-paper2 (seed 1).
    const GraphConfig graph = load_graph_file(
        file, loader,
        {parse_override("source.frame_count=8"), parse_override("source.floor=office"),
         parse_override("source.dirt=paper2"), parse_override("source.seed=1")});
    RunOptions options;
    options.threads = 1;
    options.output_dir = out / "run" / name;
    GraphRunner runner(graph, options);
    const RunStats stats = runner.run();
    ASSERT_TRUE(stats.errors.empty());
    const auto* map = runner.context().scene.find(slots::kDirtMap);
    ASSERT_TRUE(map && *map);
    // The graph's own T_d, as its threshold node published it.
    const double* graph_threshold = runner.context().scene.find(slots::kDirtThreshold);
    ASSERT_TRUE(graph_threshold);
    const double dirt_threshold = *graph_threshold;
    std::ostringstream thresholds;
    thresholds << dirt_threshold << ",0.3";

    const std::string cmd = std::string("'") + DIRTFLOW_EXE + "' eval --graph '" + file.string() +
                            "' --synthetic --floors office --groups paper2 --seeds 1 --frames 8 "
                            "--thresholds " +
                            thresholds.str() + " --no-plots --no-pictures --out '" +
                            (out / "eval").string() + "' > '" + (out / "log.txt").string() +
                            "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const fs::path dir = out / "eval" / name / "office-paper2";
    const auto names = stages::map_text_names("office-paper2", dirt_threshold);
    cv::Mat det, obs;
    (*map)->detections().convertTo(det, CV_64F);
    // What both write as observations: the decided ones (cells seen fewer than the map's
    // min_observations times count as not observed).
    (*map)->decided_observations().convertTo(obs, CV_64F);
    const cv::Mat eval_det = stages::read_map_text(dir / names.detections);
    const cv::Mat eval_obs = stages::read_map_text(dir / names.observations);
    ASSERT_EQ(eval_det.size(), det.size());
    ASSERT_EQ(eval_obs.size(), obs.size());
    EXPECT_EQ(cv::norm(eval_det, det, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(eval_obs, obs, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::countNonZero(obs), 0);
    EXPECT_GT(cv::countNonZero(det), 0) << "nothing detected: the comparison would be empty";
    // The higher T_d maps no more than the graph's.
    const cv::Mat det30 =
        stages::read_map_text(dir / stages::map_text_names("office-paper2", 0.3).detections);
    EXPECT_LE(cv::sum(det30)[0], cv::sum(det)[0]);
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace dirtflow
