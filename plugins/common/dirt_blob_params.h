// The blob parameters shared by the plugins that threshold the dirt saliency (`dirt_threshold`
// and eval's `multi_threshold_map`): one declaration for both.
#pragma once

#include <dirtflow/param_table.h>

#include "threshold/dirt_blobs.h"

namespace dirtflow::plugins {

/// min_area_px, include_holes, pixel_area_rect, bound to the fields of `S` (a
/// DirtThresholdParams or a struct derived from it).
template <class S>
void add_dirt_blob_params(ParamTable<S>& t) {
  t.real("min_area_px", &S::min_area_px)
      .range(0, 1e7)
      .unit_of("px")
      .doc("smallest blob kept; 0 = every pixel (reference)");
  t.boolean("include_holes", &S::include_holes).doc("also report hole contours (reference)");
  t.boolean("pixel_area_rect", &S::pixel_area_rect)
      .doc("rectangles cover whole pixels (reference: through pixel centres)");
}

}  // namespace dirtflow::plugins
