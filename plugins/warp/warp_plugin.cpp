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

class BirdseyeWarpNode : public Node {
 public:
  explicit BirdseyeWarpNode(const NodeContext& ctx) : name_(ctx.node_name) {
    const Params& p = ctx.params;
    params_.pixels_per_metre = p.get_double("pixels_per_metre");
    params_.max_distance = p.get_double("max_distance");
    const auto& size = p.get_ints("output_size");
    params_.output_size = cv::Size(int(size[0]), int(size[1]));
    params_.method = parse_enum(p, "homography", stages::parse_homography_method);
    params_.min_floor_pixels = int(p.get_int("min_floor_pixels"));
    params_.fit_samples = int(p.get_int("fit_samples"));
    params_.ransac_reprojection_px = p.get_double("ransac_reprojection_px");
    params_.black_outside_floor = p.get_bool("black_outside_floor");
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
    params_ = to_camera_view_params(ctx.params);
    require_valid(params_.validate(), name_);
  }

  static stages::CameraViewParams to_camera_view_params(const Params& p) {
    stages::CameraViewParams out;
    out.pixels_per_metre = p.get_double("pixels_per_metre");
    out.max_distance = p.get_double("max_distance");
    out.min_floor_pixels = int(p.get_int("min_floor_pixels"));
    out.valid_erode_px = int(p.get_int("valid_erode_px"));
    out.black_outside_floor = p.get_bool("black_outside_floor");
    return out;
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
  const stages::CameraViewParams d;
  PluginSpec spec;
  spec.name = "camera_view";
  spec.description =
      "The camera image itself as the floor view, with a projective pixel <-> floor mapping "
      "(the 2012 'no warp' system, for comparison).";
  spec.params = {
      ParamSpec::real("pixels_per_metre", d.pixels_per_metre).range(10, 5000).unit_of("px/m")
          .doc("scale of the plane frame behind the mapping (the image is not resampled)"),
      ParamSpec::real("max_distance", d.max_distance).range(0.1, 20).unit_of("m")
          .doc("floor pixels within it centre the plane frame and count for min_floor_pixels"),
      ParamSpec::integer("min_floor_pixels", d.min_floor_pixels).range(1, 1e7)
          .doc("floor pixels within max_distance needed, else the frame is skipped"),
      ParamSpec::integer("valid_erode_px", d.valid_erode_px).range(0, 100).unit_of("px")
          .doc("3x3 erosions of the floor mask for the valid mask"),
      ParamSpec::boolean("black_outside_floor", d.black_outside_floor)
          .doc("non-floor pixels black in the image (the reference's plane colour image)"),
  };
  spec.check = [](const Params& p) {
    return CameraViewNode::to_camera_view_params(p).validate();
  };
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
  const stages::BirdseyeWarpParams d;
  PluginSpec spec;
  spec.name = "birdseye_warp";
  spec.description = "Warps the floor to a bird's-eye view at a fixed resolution (perspective normalisation).";
  spec.params = {
      ParamSpec::real("pixels_per_metre", d.pixels_per_metre).range(10, 5000).unit_of("px/m")
          .doc("bird's-eye resolution rho (reference 300: 3.33 mm per pixel)"),
      ParamSpec::real("max_distance", d.max_distance).range(0.1, 20).unit_of("m")
          .doc("floor pixels farther from the camera are ignored"),
      ParamSpec::integers("output_size", {0, 0}).size(2).range(0, 8192).unit_of("px")
          .doc("[width, height] of the bird's-eye image; [0, 0] = the input size (reference)"),
      ParamSpec::enumeration("homography", stages::to_string(d.method),
                             {"closed_form", "fitted", "fitted_robust"})
          .doc("exact from intrinsics and plane, or fitted to ~100 floor samples (reference), or RANSAC-fitted"),
      ParamSpec::integer("min_floor_pixels", d.min_floor_pixels).range(4, 1e7)
          .doc("floor pixels within max_distance needed, else the frame is skipped"),
      ParamSpec::integer("fit_samples", d.fit_samples).range(4, 100000)
          .doc("correspondences for the fitted homographies"),
      ParamSpec::real("ransac_reprojection_px", d.ransac_reprojection_px).range(0.1, 100).unit_of("px")
          .doc("inlier threshold of fitted_robust"),
      ParamSpec::boolean("black_outside_floor", d.black_outside_floor)
          .doc("warp the colour with non-floor pixels black (reference)"),
  };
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

DIRTFLOW_PLUGIN("warp", "Bird's-eye perspective normalisation; the unwarped camera view", dirtflow::plugins::register_plugins)
