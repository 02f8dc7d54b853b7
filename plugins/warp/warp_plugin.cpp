// Plugins `birdseye_warp`: the floor seen from straight above at a fixed
// resolution, and `camera_view`: the unwarped camera image with a projective
// mapping (the 2012 "no warp" comparison system). Adapters over stages/warp
// (algorithm and documentation there).
#include <dirtflow/plugin.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "segmentation/ground_segmentation.h"
#include "warp/birdseye_warp.h"
#include "warp/camera_view.h"

namespace dirtflow::plugins {
namespace {

const ParamTable<stages::BirdseyeWarpParams>& birdseye_table() {
  static const auto table = [] {
    using S = stages::BirdseyeWarpParams;
    ParamTable<S> t;
    t.real("pixels_per_metre", &S::pixels_per_metre)
        .range(10, 5000)
        .unit_of("px/m")
        .doc("bird's-eye resolution rho (reference 300: 3.33 mm per pixel)");
    t.real("max_distance", &S::max_distance)
        .range(0.1, 20)
        .unit_of("m")
        .doc("floor pixels farther from the camera are ignored");
    t.converted<std::vector<std::int64_t>>(
         ParamType::kIntList, "output_size", &S::output_size,
         [](const std::vector<std::int64_t>& v) { return cv::Size(int(v[0]), int(v[1])); },
         [](const cv::Size& s) {
           return std::vector<std::int64_t>{s.width, s.height};
         })
        .size(2)
        .range(0, 8192)
        .unit_of("px")
        .doc("[width, height] of the bird's-eye image; [0, 0] = the input size (reference)");
    t.enumeration("homography", &S::method, {"closed_form", "fitted", "fitted_robust"},
                  stages::parse_homography_method)
        .doc(
            "exact from intrinsics and plane, or fitted to ~100 floor samples (reference), or "
            "RANSAC-fitted");
    t.integer("min_floor_pixels", &S::min_floor_pixels)
        .range(4, 1e7)
        .doc("floor pixels within max_distance needed, else the frame is skipped");
    t.integer("fit_samples", &S::fit_samples)
        .range(4, 100000)
        .doc("correspondences for the fitted homographies");
    t.real("ransac_reprojection_px", &S::ransac_reprojection_px)
        .range(0.1, 100)
        .unit_of("px")
        .doc("inlier threshold of fitted_robust");
    t.boolean("black_outside_floor", &S::black_outside_floor)
        .doc("warp the colour with non-floor pixels black (reference)");
    return t;
  }();
  return table;
}

const ParamTable<stages::CameraViewParams>& camera_view_table() {
  static const auto table = [] {
    using S = stages::CameraViewParams;
    ParamTable<S> t;
    t.real("pixels_per_metre", &S::pixels_per_metre)
        .range(10, 5000)
        .unit_of("px/m")
        .doc("scale of the plane frame behind the mapping (the image is not resampled)");
    t.real("max_distance", &S::max_distance)
        .range(0.1, 20)
        .unit_of("m")
        .doc("floor pixels within it centre the plane frame and count for min_floor_pixels");
    t.integer("min_floor_pixels", &S::min_floor_pixels)
        .range(1, 1e7)
        .doc("floor pixels within max_distance needed, else the frame is skipped");
    t.integer("valid_erode_px", &S::valid_erode_px)
        .range(0, 100)
        .unit_of("px")
        .doc("3x3 erosions of the floor mask for the valid mask");
    t.boolean("black_outside_floor", &S::black_outside_floor)
        .doc("non-floor pixels black in the image (the reference's plane colour image)");
    return t;
  }();
  return table;
}

class BirdseyeWarpNode : public Node {
 public:
  explicit BirdseyeWarpNode(const NodeContext& ctx) : name_(ctx.node_name) {
    params_ = birdseye_table().read(ctx.params);
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& floor = frame.get(slots::kFloor);
    stages::BirdseyeView view =
        stages::warp_to_birdseye(frame.cloud, floor.floor_mask, floor.plane, frame.intrinsics,
                                 frame.world_from_camera, params_, workspaces_.local());
    if (!view.ok) return frame.skip(name_, view.reason);
    frame.set(slots::kBirdseye, std::move(view));
  }

 private:
  std::string name_;
  stages::BirdseyeWarpParams params_;
  PerThread<stages::BirdseyeWorkspace> workspaces_;
};

class CameraViewNode : public Node {
 public:
  explicit CameraViewNode(const NodeContext& ctx) : name_(ctx.node_name) {
    params_ = camera_view_table().read(ctx.params);
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& floor = frame.get(slots::kFloor);
    stages::BirdseyeView view =
        stages::camera_view(frame.cloud, floor.floor_mask, floor.plane, frame.intrinsics,
                            frame.world_from_camera, params_, workspaces_.local());
    if (!view.ok) return frame.skip(name_, view.reason);
    frame.set(slots::kBirdseye, std::move(view));
  }

 private:
  std::string name_;
  stages::CameraViewParams params_;
  PerThread<stages::CameraViewWorkspace> workspaces_;
};

void register_camera_view(Registry& registry) {
  PluginSpec spec;
  spec.name = "camera_view";
  spec.description =
      "The camera image itself as the floor view, with a projective pixel <-> floor mapping "
      "(the 2012 'no warp' system, for comparison).";
  spec.params = camera_view_table().schema();
  spec.check = check_with([](const Params& p) { return camera_view_table().read(p); });
  spec.slots.reads = {SlotUse::of(slots::kFloor)};
  spec.slots.writes = {SlotUse::of(slots::kBirdseye)};
  spec.example =
      "- name: view\n"
      "  plugin: camera_view\n"
      "  params: {pixels_per_metre: 300, max_distance: 3.0, valid_erode_px: 1}\n";
  spec.create_node = [](const NodeContext& ctx) { return std::make_unique<CameraViewNode>(ctx); };
  registry.add(std::move(spec));
}

void register_plugins(Registry& registry) {
  register_camera_view(registry);
  PluginSpec spec;
  spec.name = "birdseye_warp";
  spec.description =
      "Warps the floor to a bird's-eye view at a fixed resolution (perspective normalisation).";
  spec.params = birdseye_table().schema();
  spec.slots.reads = {SlotUse::of(slots::kFloor)};
  spec.slots.writes = {SlotUse::of(slots::kBirdseye)};
  spec.example =
      "- name: warp\n"
      "  plugin: birdseye_warp\n"
      "  params: {pixels_per_metre: 300, max_distance: 3.0, homography: closed_form}\n";
  spec.create_node = [](const NodeContext& ctx) { return std::make_unique<BirdseyeWarpNode>(ctx); };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("warp", "Bird's-eye perspective normalisation; the unwarped camera view",
                dirtflow::plugins::register_plugins)
