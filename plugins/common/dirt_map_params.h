// The dirt-map parameters shared by the plugins that build DirtMaps (`dirt_map`
// and eval's `multi_threshold_map`): one declaration, one reader.
#pragma once

#include <dirtflow/params.h>

#include "common/plugin_support.h"
#include "dirt_map/dirt_map.h"

namespace dirtflow::plugins {

/// cell, grow_to_fit, grow_margin, max_extent, footprint, observations, min_observations,
/// detections_need_observation.
inline ParamSchema dirt_map_common_params() {
  const stages::DirtMapParams d;
  return {
      ParamSpec::real("cell", d.cell).range(0.005, 10).unit_of("m").doc("cell edge (reference 0.05)"),
      ParamSpec::boolean("grow_to_fit", d.grow_to_fit).doc("grow the grid to cover what each frame sees"),
      ParamSpec::real("grow_margin", d.grow_margin_m).range(0, 100).unit_of("m").doc("extent added when growing"),
      ParamSpec::real("max_extent", d.max_extent_m).range(1, 10000).unit_of("m")
          .doc("refuse to grow beyond this per axis (a bad pose, usually)"),
      ParamSpec::enumeration("footprint", stages::to_string(d.footprint), {"filled", "cross"})
          .doc("cells a detection counts in: its filled rectangle, or the '+' of its axes (reference)"),
      ParamSpec::enumeration("observations", stages::to_string(d.observations), {"visible_view", "floor_inliers"})
          .doc("cells observed: inside the warped valid view, or every floor inlier (reference)"),
      ParamSpec::integer("min_observations", d.min_observations).range(1, 1000000).unit_of("frames")
          .doc("cells observed fewer times stay undecided (not dirty, reported as unobserved); 1 = reference"),
      ParamSpec::boolean("detections_need_observation", d.detections_need_observation)
          .doc("a detection counts only in cells observed in the same frame (detections <= observations)"),
  };
}

/// Reads the parameters of dirt_map_common_params() into `out`.
inline void read_dirt_map_common_params(const Params& p, stages::DirtMapParams& out) {
  out.cell = p.get_double("cell");
  out.grow_to_fit = p.get_bool("grow_to_fit");
  out.grow_margin_m = p.get_double("grow_margin");
  out.max_extent_m = p.get_double("max_extent");
  out.footprint = parse_enum(p, "footprint", stages::parse_footprint);
  out.observations = parse_enum(p, "observations", stages::parse_observation_rule);
  out.min_observations = static_cast<int>(p.get_int("min_observations"));
  out.detections_need_observation = p.get_bool("detections_need_observation");
}

}  // namespace dirtflow::plugins
