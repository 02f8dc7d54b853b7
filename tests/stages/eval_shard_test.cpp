// Shard files: a scene's evaluation survives JSON bit for bit, shards of a study merge into
// the reports of the whole study, and a merge that cannot be exact says why.
#include "eval/eval_shard.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace dirtflow::stages {
namespace {

using ::testing::HasSubstr;

// A 10 x 10 grid, one label at cell (2, 2); detections on it and a false positive far away.
ThresholdGrids grids(double td, int on_label, int far_away) {
  ThresholdGrids g;
  g.dirt_threshold = td;
  g.grid = GridSpec{Eigen::Vector2d(0.3, -0.7), 10, 10, 0.05};
  g.observations = cv::Mat(10, 10, CV_32S, cv::Scalar(3));
  g.detections = cv::Mat(10, 10, CV_32S, cv::Scalar(0));
  g.detections.at<int>(2, 2) = on_label;
  g.detections.at<int>(8, 8) = far_away;
  return g;
}

DirtLabels labels() {
  DirtLabel l;
  l.centre = {0.425, -0.575, 0};
  l.width_end = {0.435, -0.575, 0};
  l.height_end = {0.425, -0.565, 0};
  l.text = "brown leaf";
  DirtLabel far = l;
  far.centre = {3, 3, 0};
  far.width_end = {3.01, 3, 0};
  far.height_end = {3, 3.01, 0};
  far.text = "lost pebble";
  return {l, far};
}

// Scene `i` of a small study: counts that differ from scene to scene, a note, one scene that
// was not counted.
SceneEval scene(const std::string& name, int i) {
  SceneEval s;
  s.name = name;
  s.floor = i % 2 ? "office" : "carpet";
  s.dirt = i == 3 ? "clean" : "food";
  s.frames_in = 10 + i;
  s.frames_used = 9 + i;
  if (i == 2) {
    s.problem = "every frame was skipped (segmentation: no floor plane)";
    return s;
  }
  return evaluate_scene(s, {grids(0.1, i + 1, 2), grids(0.15, i % 3, 3 - i % 2)},
                        s.dirt == "clean" ? DirtLabels{} : labels(), LabelRaster::filled, {});
}

void expect_same(const SceneEval& a, const SceneEval& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.floor, b.floor);
  EXPECT_EQ(a.dirt, b.dirt);
  EXPECT_EQ(a.counted, b.counted);
  EXPECT_EQ(a.problem, b.problem);
  EXPECT_EQ(a.notes, b.notes);
  EXPECT_EQ(a.frames_in, b.frames_in);
  EXPECT_EQ(a.frames_used, b.frames_used);
  ASSERT_EQ(a.thresholds.size(), b.thresholds.size());
  auto same_double = [](double x, double y) {
    return std::isnan(x) ? std::isnan(y) : std::memcmp(&x, &y, sizeof x) == 0;
  };
  for (std::size_t i = 0; i < a.thresholds.size(); ++i) {
    const ThresholdEval &x = a.thresholds[i], &y = b.thresholds[i];
    EXPECT_TRUE(same_double(x.dirt_threshold, y.dirt_threshold));
    for (int t = 1; t <= kMaxCellThreshold; ++t) {
      EXPECT_EQ(x.ipa.at(t), y.ipa.at(t)) << t;
      EXPECT_EQ(x.strict.at(t), y.strict.at(t)) << t;
    }
    const ObjectCounts &p = x.objects.counts, &q = y.objects.counts;
    EXPECT_EQ(p.items, q.items);
    EXPECT_EQ(p.found, q.found);
    EXPECT_EQ(p.not_observed, q.not_observed);
    EXPECT_EQ(p.outside_grid, q.outside_grid);
    EXPECT_EQ(p.dirty_regions, q.dirty_regions);
    EXPECT_EQ(p.false_alarms, q.false_alarms);
    EXPECT_TRUE(same_double(p.observed_m2, q.observed_m2)) << p.observed_m2 << " " << q.observed_m2;
    ASSERT_EQ(x.objects.items.size(), y.objects.items.size());
    for (std::size_t n = 0; n < x.objects.items.size(); ++n) {
      EXPECT_EQ(x.objects.items[n].name, y.objects.items[n].name);
      EXPECT_TRUE(same_double(x.objects.items[n].centre.x(), y.objects.items[n].centre.x()));
      EXPECT_TRUE(same_double(x.objects.items[n].centre.y(), y.objects.items[n].centre.y()));
      EXPECT_EQ(x.objects.items[n].status, y.objects.items[n].status);
    }
  }
}

TEST(EvalShard, SceneResultsRoundTripExactly) {
  SceneEval s = scene("carpet-food", 1);
  ASSERT_TRUE(s.counted);
  ASSERT_FALSE(s.notes.empty());  // the label outside the grid
  // Values that a decimal printout with a fixed number of digits would not give back.
  s.thresholds[0].objects.counts.observed_m2 = 0.1 + 0.2;
  s.thresholds[1].objects.counts.observed_m2 = 1.0 / 3.0;
  s.thresholds[1].dirt_threshold = 0.15000000000000002;
  s.thresholds[0].objects.items[0].centre = {std::numeric_limits<double>::quiet_NaN(), -1e-310};
  s.thresholds[0].objects.items[1].centre = {std::numeric_limits<double>::infinity(), 5e300};
  s.frames_in = std::numeric_limits<std::uint64_t>::max();
  s.thresholds[0].ipa.counts[99].tn = std::numeric_limits<std::int64_t>::max();
  s.thresholds[0].strict.counts[0].fp = std::numeric_limits<std::int64_t>::min();
  s.name = "caf\xc3\xa9-\xff\xfe";  // not UTF-8 at the end
  s.notes.push_back("note with \"quotes\", commas and \n a newline");
  const std::string text = scene_eval_json(s).dump();
  const SceneEval back = scene_eval_from_json(nlohmann::json::parse(text));
  expect_same(s, back);
  EXPECT_EQ(scene_eval_json(back).dump(), text);
  // Not counted: no thresholds.
  const SceneEval broken = scene("office-leaves", 2);
  expect_same(broken, scene_eval_from_json(scene_eval_json(broken)));
}

TEST(EvalShard, BadSceneJsonNamesTheField) {
  nlohmann::json j = scene_eval_json(scene("carpet-food", 1));
  j["thresholds"][1]["objects"].erase("found");
  try {
    scene_eval_from_json(j);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("scene carpet-food.thresholds[1].objects.found: missing"));
  }
  j = scene_eval_json(scene("carpet-food", 1));
  j["thresholds"][0]["ipa"]["tp"].erase(3);
  EXPECT_THROW(scene_eval_from_json(j), std::invalid_argument);
  j = scene_eval_json(scene("carpet-food", 1));
  j["frames_in"] = -4;
  EXPECT_THROW(scene_eval_from_json(j), std::invalid_argument);
}

TEST(EvalShard, ShardsCoverEveryTaskOnce) {
  EXPECT_EQ(parse_shard("2/3").index, 2);
  EXPECT_EQ(parse_shard("2/3").count, 3);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "/3", "1/", "-1/3", "1/3x"})
    EXPECT_THROW(parse_shard(bad), std::invalid_argument) << bad;
  for (std::size_t tasks : {0u, 1u, 5u, 16u, 17u})
    for (int n : {1, 2, 3, 7, 20}) {
      std::size_t next = 0;
      for (int k = 1; k <= n; ++k) {
        const auto [first, last] = shard_range({k, n}, tasks);
        EXPECT_EQ(first, next) << tasks << " " << k << "/" << n;
        EXPECT_LE(last - first, tasks / n + 1);
        for (std::size_t t = first; t < last; ++t) EXPECT_EQ(shard_of_task(t, tasks, n), k);
        next = last;
      }
      EXPECT_EQ(next, tasks);
    }
}

// A study of 2 graphs x 4 scenes, as one GraphEval list and as shard files.
struct Study {
  std::vector<GraphEval> whole;
  std::vector<ShardFile> shards;
};

Study study(int shard_count) {
  const std::vector<std::string> names{"carpet-food", "office-food", "office-leaves",
                                       "office-clean"};
  Study st;
  for (int g = 0; g < 2; ++g) {
    GraphEval e;
    e.graph = g == 0 ? "default[lines.thickness_px=7]" : "ipa2013";
    e.dirt_thresholds = {0.1, 0.15};
    e.params.cell_threshold = g == 0 ? 50 : 25;
    for (int s = 0; s < 4; ++s) e.scenes.push_back(scene(names[s], s + g));
    st.whole.push_back(e);
  }
  const std::size_t G = 2, S = 4;
  for (int k = 1; k <= shard_count; ++k) {
    ShardFile f;
    f.shard = {k, shard_count};
    f.study = {{"tool", "dirtflow test"}, {"set", {"a.b=1"}}};
    for (const auto& e : st.whole) f.graphs.push_back({e.graph, e.dirt_thresholds, e.params});
    f.scenes = names;
    const auto [first, last] = shard_range(f.shard, G * S);
    for (std::size_t t = first; t < last; ++t)
      f.tasks.push_back({t % G, t / G, st.whole[t % G].scenes[t / G]});
    // Through the file format, as the merge gets them.
    const std::string source = "shard-" + std::to_string(k) + "/eval_shard.json";
    st.shards.push_back(read_shard_json(shard_json(f), source));
  }
  for (auto& e : st.whole) accumulate(e);
  return st;
}

std::string merge_problems(const std::vector<ShardFile>& shards) {
  try {
    merge_shards(shards);
  } catch (const MergeError& e) {
    return e.what();
  }
  return "(merged)";
}

TEST(EvalShard, MergedShardsGiveTheReportsOfOneRun) {
  for (int n : {1, 3, 8, 11}) {  // 11 shards of 8 tasks: some are empty
    Study st = study(n);
    std::swap(st.shards.front(), st.shards.back());  // order of the arguments does not matter
    std::vector<GraphEval> merged = merge_shards(st.shards);
    for (auto& g : merged) accumulate(g);
    EXPECT_EQ(summary_markdown(merged), summary_markdown(st.whole)) << n;
    EXPECT_EQ(curves_csv(merged), curves_csv(st.whole));
    EXPECT_EQ(objects_csv(merged), objects_csv(st.whole));
    EXPECT_EQ(scenes_csv(merged), scenes_csv(st.whole));
    EXPECT_EQ(items_csv(merged), items_csv(st.whole));
    EXPECT_EQ(eval_json(merged), eval_json(st.whole));
  }
}

TEST(EvalShard, MergeNamesTheMissingShardAndItsScenes) {
  Study st = study(3);
  st.shards.pop_back();
  const std::string e = merge_problems(st.shards);
  EXPECT_THAT(e,
              HasSubstr("shard 3/3 is missing (no file given for it): its 3 task(s) "
                        "office-leaves of ipa2013, office-clean of default[lines.thickness_px=7], "
                        "office-clean of ipa2013"));
}

TEST(EvalShard, MergeNamesAShardFileThatLacksATask) {
  Study st = study(3);
  st.shards[1].tasks.pop_back();
  EXPECT_THAT(merge_problems(st.shards),
              HasSubstr("shard-2/eval_shard.json (shard 2/3) lacks 1 of its task(s): "));
}

TEST(EvalShard, MergeRefusesMixedStudies) {
  Study st = study(3);
  Study other = study(3);
  other.shards[2].study["set"] = {"a.b=2"};
  st.shards[2] = other.shards[2];
  st.shards[2].source = "elsewhere/eval_shard.json";
  EXPECT_THAT(
      merge_problems(st.shards),
      HasSubstr("elsewhere/eval_shard.json (shard 3/3) belongs to another study than "
                "shard-1/eval_shard.json (shard 1/3): study.set[0]: \"a.b=1\" vs \"a.b=2\""));
  other = study(3);
  other.shards[1].graphs[1].dirt_thresholds = {0.1, 0.2};
  st = study(3);
  st.shards[1] = other.shards[1];
  EXPECT_THAT(merge_problems(st.shards), HasSubstr("graphs[1].dirt_thresholds[1]: 0.15 vs 0.2"));
  other = study(3);
  other.shards[1].scenes[3] = "office-fuzz";
  st = study(3);
  st.shards[1] = other.shards[1];
  EXPECT_THAT(merge_problems(st.shards),
              HasSubstr("scenes[3]: \"office-clean\" vs \"office-fuzz\""));
  // Another split of the same study.
  Study two = study(2);
  st = study(3);
  st.shards[2] = two.shards[1];
  EXPECT_THAT(merge_problems(st.shards),
              HasSubstr("split the study into different numbers of shards"));
}

TEST(EvalShard, MergeRefusesAShardTwiceAndATaskTwice) {
  Study st = study(3);
  st.shards.push_back(st.shards[1]);
  st.shards.back().source = "copy/eval_shard.json";
  EXPECT_THAT(merge_problems(st.shards),
              HasSubstr("shard 2/3 given twice: shard-2/eval_shard.json and copy/eval_shard.json"));
  st = study(3);
  st.shards[0].tasks.push_back(st.shards[1].tasks[0]);
  const std::string e = merge_problems(st.shards);
  EXPECT_THAT(e, HasSubstr("which belongs to shard 2/3"));
  EXPECT_THAT(e, HasSubstr("is in both shard-1/eval_shard.json and shard-2/eval_shard.json"));
  EXPECT_EQ(merge_problems({}), "no shard files given");
}

TEST(EvalShard, ReadingRefusesOtherFiles) {
  auto error = [](const std::string& text) {
    try {
      read_shard_json(text, "x.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  EXPECT_THAT(error("{not json"), HasSubstr("x.json: not a shard file (not JSON"));
  EXPECT_THAT(error("[1, 2]"), HasSubstr("x.json: not a dirtflow eval shard file"));
  EXPECT_THAT(error(R"({"format": "dirtflow eval shard", "version": 99})"),
              HasSubstr("x.json: shard file version 99, this dirtflow reads version 1"));
  nlohmann::json j = nlohmann::json::parse(shard_json(study(1).shards[0]));
  j["tasks"][2].erase("scene");
  EXPECT_THAT(error(j.dump()), HasSubstr("x.json: tasks[2].scene: missing"));
}

}  // namespace
}  // namespace dirtflow::stages
