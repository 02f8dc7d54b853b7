// The frame slots and scene entries the dirt-detection plugins exchange,
// declared once with their types. The graph validator checks, before any frame
// flows, that every slot a node reads is written upstream with the same type.
//
//   slot            type                      written by            read by
//   floor           stages::FloorSegmentation ground_segmentation   birdseye_warp, dirt_map
//                                             fixed_floor_plane
//   birdseye        stages::BirdseyeView      birdseye_warp,        saliency, normalise, hough,
//                                             camera_view           threshold, dirt_map, mosaic
//   saliency        SaliencyOutput            *_saliency            artificial_dirt_normalise
//   dirt_saliency   cv::Mat CV_32F [0, 1]     artificial_dirt_normalise  dirt_threshold
//   line_mask       cv::Mat CV_8U 0/255       hough_line_mask       dirt_threshold
//   dirt_blobs      vector<stages::DirtBlob>  dirt_threshold        (debugging)
//   detections      stages::WorldDetections   dirt_threshold        dirt_map, detections_writer
#pragma once

#include <dirtflow/slot_map.h>

#include <opencv2/core.hpp>

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/dirt_label.h"
#include "common/grid_spec.h"
#include "common/world_detection.h"
#include "io/config_files.h"
#include "saliency/saliency_settings.h"

namespace dirtflow::stages {
struct FloorSegmentation;
struct BirdseyeView;
struct DirtBlob;
class DirtMap;
class FloorMosaic;
}  // namespace dirtflow::stages

namespace dirtflow::slots {

/// A saliency map with what normalisation needs to repeat the computation on
/// the image with artificial dirt, whatever the saliency implementation: the settings as data
/// (stages/saliency/saliency_settings.h computes with them).
struct SaliencyOutput {
  cv::Mat map;          ///< D: CV_32F, bird's-eye size, zero outside `restriction`
  cv::Mat restriction;  ///< CV_8U 0/255: where the map is defined (eroded floor, no border)
  stages::SaliencySettings settings;  ///< the implementation and parameters that made `map`
  double max_expected_response = 0;   ///< M for this implementation's raw scale
  std::string variant;                ///< "reference", "paper", "phase_only", "opencv"
};

// ---- per frame ----
inline constexpr Slot<stages::FloorSegmentation> kFloor{"floor"};
inline constexpr Slot<stages::BirdseyeView> kBirdseye{"birdseye"};
inline constexpr Slot<SaliencyOutput> kSaliency{"saliency"};
inline constexpr Slot<cv::Mat> kDirtSaliency{"dirt_saliency"};
inline constexpr Slot<cv::Mat> kLineMask{"line_mask"};
inline constexpr Slot<std::vector<stages::DirtBlob>> kDirtBlobs{"dirt_blobs"};
inline constexpr Slot<stages::WorldDetections> kDetections{"detections"};

// ---- per run (RunContext::scene) ----
// Who publishes and who needs each is declared in the plugins' SlotContracts
// (scene_provides/scene_reads at creation, finish_provides/finish_reads at finish()), so that
// validation refuses a graph that would miss one at run time.
//
//   value           type                           published by (when)     needed by
//   scene           Scene                          every source (creation) dirt_map,
//                                                                          multi_threshold_map
//   dirt_threshold  double                         dirt_threshold          map_writer (.map names),
//                                                  (creation)              frame_debug_writer
//   dirt_map        shared_ptr<const DirtMap>      dirt_map (finish)       map_writer
//   floor_mosaic    shared_ptr<const FloorMosaic>  floor_mosaic (finish)   map_writer's picture,
//                                                                          if there (not declared)

/// What a source knows about the scene it plays: name, floor and dirt group and
/// grid (scene.yaml, the generator), and the ground truth.
struct Scene {
  stages::SceneInfo info;
  stages::DirtLabels labels;  ///< ground truth (may be empty)
  bool has_labels = false;    ///< labels were given (then an empty list means clean)
};
inline constexpr Slot<Scene> kScene{"scene"};
/// T_d, the dirt threshold of the graph's dirt_threshold node: declared there once, published
/// when that node is created, so the writers name and scale their outputs with the value the
/// detections were made with.
inline constexpr Slot<double> kDirtThreshold{"dirt_threshold"};
/// Published by dirt_map at finish(), read by the map writers.
inline constexpr Slot<std::shared_ptr<const stages::DirtMap>> kDirtMap{"dirt_map"};
/// The dirt map while the run goes on, for a live publisher (the ROS node): whoever wants it puts
/// one in the scene before the run starts; the first dirt_map node then keeps its map in `map`
/// and updates it under `mutex` (readers and reset lock it too). Without one, dirt_map locks
/// nothing.
struct LiveDirtMap {
  std::mutex mutex;
  std::shared_ptr<stages::DirtMap> map;  ///< set by dirt_map when it is created
  std::string node;                      ///< the dirt_map node that keeps it
};
inline constexpr Slot<std::shared_ptr<LiveDirtMap>> kLiveDirtMap{"live_dirt_map"};
/// Published by floor_mosaic at finish(), read by the map picture writer.
inline constexpr Slot<std::shared_ptr<const stages::FloorMosaic>> kFloorMosaic{"floor_mosaic"};

}  // namespace dirtflow::slots
