// Sharded evaluation: one study (graph variants x scenes) split into N shards that run
// anywhere (one machine, a batch cluster), each writing only the per-scene results the summary
// is built from, and the merge that rebuilds exactly the GraphEval list a one-process run
// would have accumulated.
//
// Everything the summary, the CSVs and eval.json are made of is a sum over SceneEval (counts
// are integers, the observed area a double summed in scene order), so shards whose SceneEval
// come back bit for bit, put back in study order, give byte-identical reports.
//
// Tasks: the (graph variant g, scene s) pairs in scene-major order, task t = s * G + g; shard
//   K of N (1-based) runs the contiguous block [floor((K-1) T / N), floor(K T / N)) of the T
//   tasks: every shard has T/N tasks (+-1), and the variants of one scene stay together
//   (at most the scenes at a block's edges are split), which reading a scene once for all
//   its variants needs.
// Shard file (eval_shard.json): format "dirtflow eval shard", version 1; the shard (K, N); the
//   study identity (opaque here: whatever the command puts there, compared as a whole); the
//   graphs (name, T_d list, EvalParams); the scene names in study order; per task the indices
//   and the SceneEval (scene_eval_json: lossless).
// Merge checks, all reported at once: one shard count, one identity (graphs, scenes, study;
//   the first differences are named), no shard twice, no task twice, every task present (a
//   missing shard is named with its tasks).
//
// Usage (plugins/eval/eval_command.cpp):
//   dirtflow eval --compare a.yaml b.yaml --synthetic --shard 2/3 --out study/shard-2
//   dirtflow eval merge study/shard-1 study/shard-2 study/shard-3 --out study/merged
#pragma once

#include "eval/eval_report.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace dirtflow::stages {

/// Every field of a SceneEval as JSON, lossless: doubles as the shortest text that reads back
/// exactly (non-finite ones as "nan", "inf", "-inf"), 64-bit counters as integers, text that
/// is not UTF-8 as {"hex": "..."}.
nlohmann::json scene_eval_json(const SceneEval& scene);
/// The inverse of scene_eval_json; throws std::invalid_argument naming the field that is
/// missing or of the wrong type.
SceneEval scene_eval_from_json(const nlohmann::json& json);

/// Shard K of N, 1-based.
struct ShardSpec {
  int index = 1;
  int count = 1;
  std::string str() const;  ///< "K/N"
  bool operator==(const ShardSpec& o) const { return index == o.index && count == o.count; }
};
/// "K/N" with 1 <= K <= N <= 100000; throws std::invalid_argument otherwise.
ShardSpec parse_shard(const std::string& text);
/// The tasks [first, second) of `shard` among `task_count` (see the header comment).
std::pair<std::size_t, std::size_t> shard_range(const ShardSpec& shard, std::size_t task_count);
/// The shard (of `count`) that holds task `task` of `task_count`.
int shard_of_task(std::size_t task, std::size_t task_count, int count);

/// What a GraphEval is before its scenes: the report needs these per graph.
struct ShardGraph {
  std::string name;
  std::vector<double> dirt_thresholds;
  EvalParams params;
};

struct ShardTask {
  std::size_t graph = 0, scene = 0;  ///< indices into ShardFile::graphs, ::scenes
  SceneEval result;
};

struct ShardFile {
  ShardSpec shard;
  nlohmann::json study;             ///< the study's identity (graph files, parameters, ...)
  std::vector<ShardGraph> graphs;   ///< every graph variant of the study, in study order
  std::vector<std::string> scenes;  ///< every scene name of the study, in study order
  std::vector<ShardTask> tasks;     ///< this shard's
  std::string source;               ///< where it was read from, for messages (not written)
};

inline constexpr const char* kShardFileName = "eval_shard.json";
/// What a shard writes instead of kShardFileName when some of its scenes were not counted: the
/// same content, under a name the merge and a scheduler's "has this shard a result" do not take
/// for a result, so the shard counts as failed and runs again once the cause is fixed.
inline constexpr const char* kIncompleteShardFileName = "eval_shard.incomplete.json";

std::string shard_json(const ShardFile& shard);
/// Throws std::invalid_argument ("<source>: ...") when the text is not a shard file of this
/// version.
ShardFile read_shard_json(const std::string& text, const std::string& source);

/// A merge that cannot give the one-process result: every problem found.
class MergeError : public std::runtime_error {
 public:
  explicit MergeError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

/// The graphs of the study with every scene result in study order, not yet accumulated.
/// Throws MergeError (see the header comment for the checks).
std::vector<GraphEval> merge_shards(const std::vector<ShardFile>& shards);

}  // namespace dirtflow::stages
