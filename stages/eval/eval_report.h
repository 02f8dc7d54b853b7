// Scene and group evaluation results of `dirtflow eval`, their accumulation and their
// writers (CSV, JSON, Markdown). No engine types: the command fills SceneEval from each
// scene's dirt maps (one per dirt threshold T_d) and labels.
//
// evaluate_scene: per T_d the IPA cell curve (tolerance 2 cells), the strict curve
//   (tolerance 0) and the object result at the operating T_c; labels rasterised with the
//   map's footprint (filled, or the 2012 tool's cross).
// accumulate: counts summed over all counted scenes ("all"), per floor ("floor") and per dirt
//   group ("dirt", clean scenes excluded there); scenes not counted are listed, never summed.
// Operating points per group (summary): at the fixed T_d and the operating T_c, the IPA
//   recall/precision; "precision at 90 % recall" and "recall at the best F1" of the IPA and
//   strict curves; items found / items and false alarms per m^2; per floor the T_d whose IPA
//   curve passes closest to (1, 1).
//
// Parameters (EvalParams): tolerance_cells 2 (cells), cell_threshold 25 (T_c %, the map's
//   dirty_ratio x 100), fixed_dirt_threshold 0.15, target_recall 0.9.
#pragma once

#include "eval/cell_metric.h"
#include "eval/object_metric.h"

#include <cstdint>
#include <string>
#include <vector>

namespace dirtflow::stages {

struct EvalParams {
  int tolerance_cells = kIpaToleranceCells;  ///< IPA tolerance (cells)
  int cell_threshold = 25;                   ///< operating T_c (%), for objects and the table
  double fixed_dirt_threshold = 0.15;        ///< the fixed T_d (must be one of the list)
  double target_recall = 0.9;                ///< for "precision at 90 % recall"
  std::string validate() const;
};

/// One dirt map of a scene: the grids of one T_d.
struct ThresholdGrids {
  double dirt_threshold = 0;
  GridSpec grid;
  cv::Mat detections, observations;  ///< CV_32S grid.rows x grid.cols
};

struct ThresholdEval {
  double dirt_threshold = 0;
  CellCurve ipa, strict;
  ObjectResult objects;  ///< at EvalParams::cell_threshold
};

struct SceneEval {
  std::string name, floor, dirt;
  bool counted = false;            ///< in the totals
  std::string problem;             ///< why not counted ("" when counted)
  std::vector<std::string> notes;  ///< warnings that did not stop it (labels outside the grid)
  std::uint64_t frames_in = 0;     ///< frames the source delivered
  std::uint64_t frames_used = 0;   ///< frames that reached the map
  std::vector<ThresholdEval> thresholds;  ///< one per T_d, in list order (empty if not counted)
};

/// Evaluates one scene. Throws std::invalid_argument on inconsistent grids.
SceneEval evaluate_scene(SceneEval scene, const std::vector<ThresholdGrids>& maps,
                         const DirtLabels& labels, LabelRaster raster, const EvalParams& params);

struct GroupEval {
  std::string kind;  ///< "all", "floor", "dirt"
  std::string key;   ///< "all", the floor or the dirt group
  int scenes = 0;
  std::uint64_t frames = 0;
  std::vector<CellCurve> ipa, strict;  ///< per T_d
  std::vector<ObjectCounts> objects;   ///< per T_d
  std::vector<std::string> missed;     ///< "scene: item" at the fixed T_d
};

struct GraphEval {
  std::string graph;  ///< graph name
  std::vector<double> dirt_thresholds;
  EvalParams params;
  std::vector<SceneEval> scenes;
  std::vector<GroupEval> groups;    ///< filled by accumulate()
  std::size_t fixed_index() const;  ///< index of fixed_dirt_threshold in the list
};

/// Fills graph.groups from graph.scenes.
void accumulate(GraphEval& graph);

std::string curves_csv(const std::vector<GraphEval>& graphs);   ///< every curve point
std::string objects_csv(const std::vector<GraphEval>& graphs);  ///< object counts per group, T_d
std::string scenes_csv(const std::vector<GraphEval>& graphs);   ///< per scene, fixed T_d
std::string items_csv(const std::vector<GraphEval>& graphs);    ///< every item at the fixed T_d
std::string eval_json(const std::vector<GraphEval>& graphs);    ///< all of the above
std::string summary_markdown(const std::vector<GraphEval>& graphs);

}  // namespace dirtflow::stages
