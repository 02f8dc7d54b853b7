// The scene entry the `multi_threshold_map` node publishes at finish() and `dirtflow eval`
// reads: one dirt map per dirt threshold T_d, all fed from the same frames.
#pragma once

#include <dirtflow/plugin.h>

#include <memory>
#include <string>
#include <vector>

#include "dirt_map/dirt_map.h"

namespace dirtflow::plugins {

struct MultiThresholdMaps {
  std::vector<double> dirt_thresholds;
  std::vector<std::shared_ptr<const stages::DirtMap>> maps;  ///< one per T_d, same order
  std::uint64_t frames_seen = 0;                             ///< frames that reached the node
  std::uint64_t frames_mapped = 0;                           ///< frames the maps accepted
  std::vector<std::string> skip_reasons;  ///< first few reasons a frame was not mapped
};

inline constexpr Slot<std::shared_ptr<const MultiThresholdMaps>> kMultiThresholdMaps{
    "multi_threshold_maps"};

/// Registers the node type `multi_threshold_map` and the `eval` command.
void register_multi_threshold_map(Registry& registry);
void register_eval_command(Registry& registry);

}  // namespace dirtflow::plugins
