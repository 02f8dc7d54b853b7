// Plugins `ground_segmentation` (RANSAC floor search) and `fixed_floor_plane`
// (floor from the camera pose). Thin adapters over stages/segmentation: the
// algorithm and its documentation live there.
#include <dirtflow/plugin.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "segmentation/ground_segmentation.h"

namespace dirtflow::plugins {
namespace {

using stages::FitSubsample;
using stages::FloorSegmentation;

// Shared: bad inputs are skip reasons, not failures (the frame cannot be used,
// nothing is wrong with the engine).
std::string input_problem(const Frame& frame) {
  if (frame.cloud.empty()) return "empty point cloud";
  if (frame.cloud.colour.size() != frame.cloud.points.size())
    return "colour image " + std::to_string(frame.cloud.colour.cols) + "x" +
           std::to_string(frame.cloud.colour.rows) + " differs from the cloud " +
           std::to_string(frame.cloud.points.cols) + "x" + std::to_string(frame.cloud.points.rows);
  if (!is_valid_pose(frame.world_from_camera)) return "camera pose is not a finite rigid transform";
  return {};
}

const ParamTable<stages::GroundSegmentationParams>& ransac_table() {
  static const auto table = [] {
    using S = stages::GroundSegmentationParams;
    ParamTable<S> t;
    t.real("inlier_distance", &S::inlier_distance)
        .range(0.001, 1)
        .unit_of("m")
        .doc("RANSAC inlier band and floor-mask band around the plane");
    t.integer("ransac_iterations", &S::ransac_iterations)
        .range(1, 100000)
        .doc("RANSAC iterations per attempt");
    t.boolean("refine_coefficients", &S::refine_coefficients)
        .doc("least-squares refit of the plane on its full-cloud inliers");
    t.real("refine_distance", &S::refine_distance)
        .range(0, 1)
        .unit_of("m")
        .doc(
            "band of two extra refits that keep wall/box feet from tilting the plane; 0 = off "
            "(reference)");
    t.integer("min_plane_points", &S::min_plane_points)
        .range(3, 1e7)
        .doc("minimum inliers of an accepted floor");
    t.real("max_normal_angle_deg", &S::max_normal_angle_deg)
        .range(0, 90)
        .unit_of("deg")
        .doc("max angle of the plane normal from world vertical (reference 60, paper 30)");
    t.real("max_floor_height", &S::max_floor_height)
        .range(0, 10)
        .unit_of("m")
        .doc("max |world z| of the floor (reference 0.3, paper 0.5)");
    t.integer("floor_search_iterations", &S::floor_search_iterations)
        .range(1, 20)
        .doc("planes tried (a rejected plane's inliers are removed before the next)");
    t.enumeration("fit_subsample", &S::fit_subsample, {"full", "stride", "voxel"},
                  stages::parse_fit_subsample)
        .doc("points RANSAC fits on: all valid (reference), every k-th, or 1 cm voxel centroids");
    t.integer("fit_sample_points", &S::fit_sample_points)
        .range(100, 1e7)
        .doc("target RANSAC sample size for fit_subsample: stride");
    t.integer("refit_sample_points", &S::refit_sample_points)
        .range(0, 1e7)
        .doc(
            "the least-squares refits see about this many valid points (every k-th); 0 = all "
            "(reference); at least 100");
    t.real("voxel_leaf_size", &S::voxel_leaf_size)
        .range(0.001, 1)
        .unit_of("m")
        .doc("voxel edge for fit_subsample: voxel");
    t.integer("close_holes_px", &S::close_holes_px)
        .range(0, 100)
        .unit_of("px")
        .doc("close depth holes inside the floor up to this radius; 0 = off (reference)");
    return t;
  }();
  return table;
}

const ParamTable<stages::FixedPlaneParams>& fixed_table() {
  static const auto table = [] {
    using S = stages::FixedPlaneParams;
    ParamTable<S> t;
    t.real("floor_height", &S::floor_height)
        .range(-10, 10)
        .unit_of("m")
        .doc("world z of the floor");
    t.real("inlier_distance", &S::inlier_distance)
        .range(0.001, 1)
        .unit_of("m")
        .doc("floor-mask band around the plane");
    t.integer("close_holes_px", &S::close_holes_px)
        .range(0, 100)
        .unit_of("px")
        .doc("close depth holes inside the floor up to this radius; 0 = off");
    return t;
  }();
  return table;
}

class GroundSegmentationNode : public Node {
 public:
  explicit GroundSegmentationNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(ransac_table().read(ctx.params)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    if (auto problem = input_problem(frame); !problem.empty()) return frame.skip(name_, problem);
    auto& ws = workspaces_.local();
    FloorSegmentation floor =
        stages::segment_ground(frame.cloud, frame.world_from_camera, params_, ws);
    if (!floor.found) return frame.skip(name_, "no floor: " + floor.reason);
    frame.set(slots::kFloor, std::move(floor));
  }

 private:
  std::string name_;
  stages::GroundSegmentationParams params_;
  PerThread<stages::GroundSegmentationWorkspace> workspaces_;
};

class FixedFloorPlaneNode : public Node {
 public:
  explicit FixedFloorPlaneNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(fixed_table().read(ctx.params)) {
    require_valid(params_.validate(), name_);
  }
  void process(Frame& frame) override {
    if (auto problem = input_problem(frame); !problem.empty()) return frame.skip(name_, problem);
    FloorSegmentation floor =
        stages::fixed_floor_plane(frame.cloud, frame.world_from_camera, params_);
    if (!floor.found) return frame.skip(name_, "no floor: " + floor.reason);
    frame.set(slots::kFloor, std::move(floor));
  }

 private:
  std::string name_;
  stages::FixedPlaneParams params_;
};

void register_plugins(Registry& registry) {
  PluginSpec ransac;
  ransac.name = "ground_segmentation";
  ransac.description = "Floor plane by PCL RANSAC with world-frame acceptance tests; floor mask.";
  ransac.params = ransac_table().schema();
  ransac.check = check_with([](const Params& p) { return ransac_table().read(p); });
  ransac.slots.writes = {SlotUse::of(slots::kFloor)};
  ransac.example =
      "- name: segmentation\n"
      "  plugin: ground_segmentation\n"
      "  params: {inlier_distance: 0.05, ransac_iterations: 100, fit_subsample: stride}\n";
  ransac.create_node = [](const NodeContext& ctx) {
    return std::make_unique<GroundSegmentationNode>(ctx);
  };
  registry.add(std::move(ransac));

  PluginSpec fixed;
  fixed.name = "fixed_floor_plane";
  fixed.description = "Floor plane from the camera pose and a known floor height (no RANSAC).";
  fixed.params = fixed_table().schema();
  fixed.check = check_with([](const Params& p) { return fixed_table().read(p); });
  fixed.slots.writes = {SlotUse::of(slots::kFloor)};
  fixed.example =
      "- name: segmentation\n"
      "  plugin: fixed_floor_plane\n"
      "  params: {floor_height: 0.0, inlier_distance: 0.05}\n";
  fixed.create_node = [](const NodeContext& ctx) {
    return std::make_unique<FixedFloorPlaneNode>(ctx);
  };
  registry.add(std::move(fixed));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("segmentation", "Floor plane segmentation", dirtflow::plugins::register_plugins)
