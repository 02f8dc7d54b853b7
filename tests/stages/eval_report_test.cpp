// Accumulation per floor / dirt group / all, and the writers.
#include "eval/eval_report.h"

#include <gtest/gtest.h>

namespace dirtflow::stages {
namespace {

// A 10 x 10 grid, one label at cell (2, 2); detections on it at 50 % and a false
// positive far away at 100 %.
ThresholdGrids grids(double td, bool detect_label) {
  ThresholdGrids g;
  g.dirt_threshold = td;
  g.grid = GridSpec{Eigen::Vector2d(0, 0), 10, 10, 0.05};
  g.observations = cv::Mat(10, 10, CV_32S, cv::Scalar(2));
  g.detections = cv::Mat(10, 10, CV_32S, cv::Scalar(0));
  if (detect_label) g.detections.at<int>(2, 2) = 1;
  g.detections.at<int>(8, 8) = 2;
  return g;
}

DirtLabels one_label() {
  DirtLabel l;
  l.centre = {0.125, 0.125, 0};
  l.width_end = {0.135, 0.125, 0};
  l.height_end = {0.125, 0.135, 0};
  l.text = "brown leaf";
  return {l};
}

SceneEval scene(const std::string& floor, const std::string& dirt, bool detect) {
  SceneEval s;
  s.name = floor + "-" + dirt;
  s.floor = floor;
  s.dirt = dirt;
  s.frames_in = s.frames_used = 10;
  EvalParams p;
  return evaluate_scene(s, {grids(0.1, true), grids(0.15, detect)},
                        dirt == "clean" ? DirtLabels{} : one_label(), LabelRaster::filled, p);
}

GraphEval graph() {
  GraphEval g;
  g.graph = "test";
  g.dirt_thresholds = {0.1, 0.15};
  g.scenes.push_back(scene("carpet", "food", true));
  g.scenes.push_back(scene("carpet", "clean", true));
  g.scenes.push_back(scene("office", "food", false));
  SceneEval broken;
  broken.name = "office-leaves";
  broken.floor = "office";
  broken.dirt = "leaves";
  broken.frames_in = 12;
  broken.problem = "every frame was skipped (segmentation: no floor plane (12 frames))";
  g.scenes.push_back(broken);
  accumulate(g);
  return g;
}

const GroupEval& find(const GraphEval& g, const std::string& kind, const std::string& key) {
  for (const auto& grp : g.groups)
    if (grp.kind == kind && grp.key == key) return grp;
  throw std::runtime_error("no group " + kind + " " + key);
}

TEST(EvalReport, GroupsSumTheCountedScenesAndExcludeCleanFromDirtGroups) {
  const GraphEval g = graph();
  const GroupEval& all = find(g, "all", "all");
  EXPECT_EQ(all.scenes, 3);
  EXPECT_EQ(all.frames, 30u);
  // Fixed T_d 0.15, T_c 25: carpet-food TP 1 FP 1; carpet-clean (no labels) FP 2;
  // office-food FN 1, FP 1.
  const CellCounts& k = all.ipa[1].at(25);
  EXPECT_EQ(k.tp, 1);
  EXPECT_EQ(k.fp, 4);
  EXPECT_EQ(k.fn, 1);
  EXPECT_EQ(find(g, "floor", "carpet").scenes, 2);
  EXPECT_EQ(find(g, "floor", "office").scenes, 1);  // the broken scene is not summed
  const GroupEval& food = find(g, "dirt", "food");
  EXPECT_EQ(food.scenes, 2);
  EXPECT_EQ(food.ipa[1].at(25).fp, 2);
  for (const auto& grp : g.groups) EXPECT_NE(grp.key, "clean");  // not a dirt group
  // Clean scenes are summed on their own: carpet-clean only, no items.
  const GroupEval& clean = find(g, "clean", "scenes");
  EXPECT_EQ(clean.scenes, 1);
  EXPECT_EQ(clean.objects[1].items, 0);
  EXPECT_EQ(all.objects[1].items, 2);
  EXPECT_EQ(all.objects[1].found, 1);
  EXPECT_EQ(all.objects[1].false_alarms, 4);
  ASSERT_EQ(all.missed.size(), 1u);
  EXPECT_EQ(all.missed[0], "office-food: brown leaf");
}

TEST(EvalReport, WritersNameEveryScene) {
  const GraphEval g = graph();
  const std::string md = summary_markdown({g});
  EXPECT_NE(md.find("3 of 4 scenes counted, 30 frames mapped"), std::string::npos) << md;
  EXPECT_NE(md.find("office-leaves: every frame was skipped"), std::string::npos) << md;
  EXPECT_NE(md.find("office-food: brown leaf"), std::string::npos);
  const std::string curves = curves_csv({g});
  // header + groups (all, carpet, office, food, clean scenes) x 2 T_d x 2 metrics x 100 T_c
  EXPECT_EQ(std::count(curves.begin(), curves.end(), '\n'), 1 + 5 * 2 * 2 * 100);
  EXPECT_NE(md.find("| clean scenes |"), std::string::npos) << md;
  const std::string scenes = scenes_csv({g});
  EXPECT_EQ(std::count(scenes.begin(), scenes.end(), '\n'), 5);
  EXPECT_NE(scenes.find("office-leaves,office,leaves,0,12,0"), std::string::npos) << scenes;
  EXPECT_NE(eval_json({g}).find("\"best_dirt_threshold\""), std::string::npos);
  EXPECT_NE(items_csv({g}).find("office-food,office,food,0.15,brown leaf"), std::string::npos);
  const std::string cmp = summary_markdown({g, g});
  EXPECT_NE(cmp.find("## Comparison"), std::string::npos);
}

TEST(EvalReport, LabelsOutsideTheGridAreNoted) {
  DirtLabels labels = one_label();
  DirtLabel far = labels[0];
  far.centre = {3, 3, 0};
  far.width_end = {3.01, 3, 0};
  far.height_end = {3, 3.01, 0};
  far.text = "lost pebble";
  labels.push_back(far);
  SceneEval s;
  s.name = "x";
  const SceneEval e = evaluate_scene(s, {grids(0.15, true)}, labels, LabelRaster::filled, {});
  ASSERT_EQ(e.notes.size(), 1u);
  EXPECT_NE(e.notes[0].find("lost pebble"), std::string::npos);
  EXPECT_TRUE(e.counted);
}

TEST(EvalReport, FixedThresholdMustBeListed) {
  GraphEval g;
  g.dirt_thresholds = {0.2};
  EXPECT_THROW(g.fixed_index(), std::invalid_argument);
  EvalParams p;
  p.cell_threshold = 0;
  EXPECT_FALSE(p.validate().empty());
  SceneEval s;
  ThresholdGrids bad = grids(0.15, true);
  bad.grid.cols = 11;
  EXPECT_THROW(evaluate_scene(s, {bad}, {}, LabelRaster::filled, {}), std::invalid_argument);
}

}  // namespace
}  // namespace dirtflow::stages
