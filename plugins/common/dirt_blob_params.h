// The blob parameters shared by the plugins that threshold the dirt saliency (`dirt_threshold`
// and eval's `multi_threshold_map`): one declaration for both.
#pragma once

#include <dirtflow/param_table.h>

#include "threshold/dirt_blobs.h"

namespace dirtflow::plugins {

/// min_area_px, include_holes, pixel_area_rect, the visible-contrast test, the spot's colour and
/// the bounded-spot test,
/// bound to the fields of `S` (a DirtThresholdParams or a struct derived from it).
template <class S>
void add_dirt_blob_params(ParamTable<S>& t) {
  t.real("extent_fraction", &S::extent_fraction)
      .range(0.01, 1)
      .doc(
          "hysteresis: a blob reaches as far as the saliency stays above this share of T_d, and "
          "counts when its peak passes T_d; 1 = off");
  t.real("min_area_px", &S::min_area_px)
      .range(0, 1e7)
      .unit_of("px")
      .doc("smallest blob kept; 0 = every pixel (reference)");
  t.boolean("include_holes", &S::include_holes).doc("also report hole contours (reference)");
  t.boolean("pixel_area_rect", &S::pixel_area_rect)
      .doc("rectangles cover whole pixels (reference: through pixel centres)");
  t.real("min_contrast_sigma", &S::min_contrast_sigma)
      .range(0, 100)
      .doc(
          "visible-contrast test: a blob's most different pixels must differ in Lab colour from "
          "the floor ring around it by this many of the ring's standard deviations; 0 = off");
  t.integer("contrast_gap_px", &S::contrast_gap_px)
      .range(0, 100)
      .unit_of("px")
      .doc("visible-contrast test: gap between the blob and its floor ring");
  t.integer("contrast_ring_px", &S::contrast_ring_px)
      .range(1, 200)
      .unit_of("px")
      .doc("visible-contrast test: width of the floor ring");
  t.integer("contrast_top_px", &S::contrast_top_px)
      .range(1, 10000)
      .doc("visible-contrast test: the blob's most different pixels that are averaged");
  t.real("contrast_min_std", &S::contrast_min_std)
      .range(1e-3, 100)
      .doc(
          "visible-contrast test: smallest floor standard deviation per Lab channel (8-bit "
          "units), so a flat floor's noise is not a contrast");
  t.boolean("describe_colour", &S::describe_colour)
      .doc(
          "give each blob its L*a*b* colour difference to the floor ring around it (the "
          "contrast_gap_px / contrast_ring_px ring), for dirt_map's common-spot test");
  t.integer("spot_reach_px", &S::spot_reach_px)
      .range(0, 1000)
      .unit_of("px")
      .doc(
          "bounded-spot test: drop a blob whose spot (the region like its most different pixels) "
          "reaches this far beyond it, a piece of grout, inlay or crack; 0 = off");
  t.real("spot_like_fraction", &S::spot_like_fraction)
      .range(1e-3, 1)
      .doc(
          "bounded-spot test: a pixel is like the spot when its difference from the floor ring, "
          "projected on the spot's, is at least this share of it");
  t.real("spot_min_difference", &S::spot_min_difference)
      .range(0, 442)
      .doc(
          "bounded-spot test: a spot that differs from its floor ring by less (BGR, 8-bit units) "
          "is kept untested");
}

/// The schema of those parameters alone (a rewrite that copies them from one node to another).
inline ParamSchema dirt_blob_params() {
  ParamTable<stages::DirtThresholdParams> t;
  add_dirt_blob_params(t);
  return t.schema();
}

}  // namespace dirtflow::plugins
