// A contact sheet of synthetic scenes, so that a person can judge their realism: one row per
// floor type (carpet, corridor, kitchen, linoleum, office), a few frames spread over the
// trajectory, each thumbnail captioned with scene, frame index and timestamp, and optionally
// a colour-mapped depth thumbnail at the end of the row.
//
// Inputs: base SynthParams (floor and dirt are overridden per row), ContactSheetOptions.
// Output: CV_8UC3 BGR image.
//
// YAML: not a graph node; `dirtflow synth --contact-sheet out.png` calls it.
#pragma once

#include "synth/synth_params.h"

#include <opencv2/core.hpp>

#include <vector>

namespace dirtflow::stages {

struct ContactSheetOptions {
  int frames_per_floor = 4;     ///< colour thumbnails per row (-)
  int thumb_width = 320;        ///< thumbnail width (px); height keeps the aspect
  bool depth_thumbnail = true;  ///< append the depth of the row's middle frame (-)
  bool outline_labels = false;  ///< draw the ground-truth footprints in green (-)
  /// Dirt group per row (5 entries) or empty: paper2, fuzz, food, stones, office.
  std::vector<DirtGroup> groups;

  std::string validate() const;
};

/// Renders the sheet; throws std::invalid_argument for bad options or params.
cv::Mat render_contact_sheet(const SynthParams& base, const ContactSheetOptions& options = {});

/// Projects the labels into a frame (world_from_camera) and draws their outlines.
void draw_label_outlines(cv::Mat& bgr, const class SyntheticScene& scene, int frame_index,
                         const cv::Scalar& colour = {0, 255, 0});

}  // namespace dirtflow::stages
