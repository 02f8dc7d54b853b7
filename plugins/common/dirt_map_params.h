// The dirt-map parameters shared by the plugins that build DirtMaps (`dirt_map`
// and eval's `multi_threshold_map`): one declaration, one reader.
#pragma once

#include <dirtflow/param_table.h>

#include "common/plugin_support.h"
#include "dirt_map/dirt_map.h"

namespace dirtflow::plugins {

/// cell, grow_to_fit, grow_margin, max_extent, footprint, observations, min_observations,
/// detections_need_observation, view_margin, the common-spot test, bound to the fields of `S` (a
/// DirtMapParams or a struct derived from it).
template <class S>
void add_dirt_map_common_params(ParamTable<S>& t) {
  t.real("cell", &S::cell).range(0.005, 10).unit_of("m").doc("cell edge (reference 0.05)");
  t.boolean("grow_to_fit", &S::grow_to_fit).doc("grow the grid to cover what each frame sees");
  t.real("grow_margin", &S::grow_margin_m)
      .range(0, 100)
      .unit_of("m")
      .doc("extent added when growing");
  t.real("max_extent", &S::max_extent_m)
      .range(1, 10000)
      .unit_of("m")
      .doc("refuse to grow beyond this per axis (a bad pose, usually)");
  t.enumeration("footprint", &S::footprint, {"filled", "cross"}, stages::parse_footprint)
      .doc("cells a detection counts in: its filled rectangle, or the '+' of its axes (reference)");
  t.enumeration("observations", &S::observations, {"visible_view", "floor_inliers"},
                stages::parse_observation_rule)
      .doc("cells observed: inside the warped valid view, or every floor inlier (reference)");
  t.integer("min_observations", &S::min_observations)
      .range(1, 1000000)
      .unit_of("frames")
      .doc(
          "cells observed fewer times stay undecided (not dirty, reported as unobserved); 1 = "
          "reference");
  t.boolean("detections_need_observation", &S::detections_need_observation)
      .doc(
          "a detection counts only in cells observed in the same frame (detections <= "
          "observations)");
  t.real("view_margin", &S::view_margin)
      .range(0, 1)
      .unit_of("m")
      .doc(
          "band along each frame's view edge that neither observes nor detects (visible_view); "
          "0 = off");
  t.real("common_spot_density", &S::common_spot_density)
      .range(0, 10000)
      .unit_of("spots/m^2")
      .doc(
          "common-spot test: a cell's detections do not count when the floor seen so far has "
          "this many other spots of the same colour per m^2 (needs dirt_threshold's "
          "describe_colour); 0 = off");
  t.real("spot_colour_distance", &S::spot_colour_distance)
      .range(0.1, 100)
      .unit_of("delta E")
      .doc("common-spot test: two spots are of the same colour within this L*a*b* distance");
  t.real("spot_separation", &S::spot_separation_m)
      .range(0, 10)
      .unit_of("m")
      .doc("common-spot test: spots nearer than this to a cell are its own, not others");
  t.real("spot_area_ratio", &S::spot_area_ratio)
      .range(0, 100)
      .doc(
          "common-spot test: another spot counts as like a cell's only when its mean area is at "
          "least this fraction of the cell's; 0 = any size");
}

/// The schema of those parameters alone (a rewrite that copies them from one node to another).
inline ParamSchema dirt_map_common_params() {
  ParamTable<stages::DirtMapParams> t;
  add_dirt_map_common_params(t);
  return t.schema();
}

}  // namespace dirtflow::plugins
