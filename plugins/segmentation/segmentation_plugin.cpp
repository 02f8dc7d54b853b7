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

stages::GroundSegmentationParams to_ransac_params(const Params& p) {
  stages::GroundSegmentationParams s;
  s.inlier_distance = p.get_double("inlier_distance");
  s.ransac_iterations = int(p.get_int("ransac_iterations"));
  s.refine_coefficients = p.get_bool("refine_coefficients");
  s.refine_distance = p.get_double("refine_distance");
  s.min_plane_points = int(p.get_int("min_plane_points"));
  s.max_normal_angle_deg = p.get_double("max_normal_angle_deg");
  s.max_floor_height = p.get_double("max_floor_height");
  s.floor_search_iterations = int(p.get_int("floor_search_iterations"));
  s.fit_subsample = parse_enum(p, "fit_subsample", stages::parse_fit_subsample);
  s.fit_sample_points = int(p.get_int("fit_sample_points"));
  s.voxel_leaf_size = p.get_double("voxel_leaf_size");
  s.close_holes_px = int(p.get_int("close_holes_px"));
  return s;
}

stages::FixedPlaneParams to_fixed_params(const Params& p) {
  stages::FixedPlaneParams s;
  s.floor_height = p.get_double("floor_height");
  s.inlier_distance = p.get_double("inlier_distance");
  s.close_holes_px = int(p.get_int("close_holes_px"));
  return s;
}

class GroundSegmentationNode : public Node {
 public:
  explicit GroundSegmentationNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(to_ransac_params(ctx.params)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    if (auto problem = input_problem(frame); !problem.empty()) return frame.skip(name_, problem);
    auto& ws = workspaces_.local();
    FloorSegmentation floor = stages::segment_ground(frame.cloud, frame.world_from_camera, params_, ws);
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
      : name_(ctx.node_name), params_(to_fixed_params(ctx.params)) {
    require_valid(params_.validate(), name_);
  }
  void process(Frame& frame) override {
    if (auto problem = input_problem(frame); !problem.empty()) return frame.skip(name_, problem);
    FloorSegmentation floor = stages::fixed_floor_plane(frame.cloud, frame.world_from_camera, params_);
    if (!floor.found) return frame.skip(name_, "no floor: " + floor.reason);
    frame.set(slots::kFloor, std::move(floor));
  }

 private:
  std::string name_;
  stages::FixedPlaneParams params_;
};

void register_plugins(Registry& registry) {
  const stages::GroundSegmentationParams d;
  PluginSpec ransac;
  ransac.name = "ground_segmentation";
  ransac.description = "Floor plane by PCL RANSAC with world-frame acceptance tests; floor mask.";
  ransac.params = {
      ParamSpec::real("inlier_distance", d.inlier_distance).range(0.001, 1).unit_of("m")
          .doc("RANSAC inlier band and floor-mask band around the plane"),
      ParamSpec::integer("ransac_iterations", d.ransac_iterations).range(1, 100000)
          .doc("RANSAC iterations per attempt"),
      ParamSpec::boolean("refine_coefficients", d.refine_coefficients)
          .doc("least-squares refit of the plane on its full-cloud inliers"),
      ParamSpec::real("refine_distance", d.refine_distance).range(0, 1).unit_of("m")
          .doc("band of two extra refits that keep wall/box feet from tilting the plane; 0 = off (reference)"),
      ParamSpec::integer("min_plane_points", d.min_plane_points).range(3, 1e7)
          .doc("minimum inliers of an accepted floor"),
      ParamSpec::real("max_normal_angle_deg", d.max_normal_angle_deg).range(0, 90).unit_of("deg")
          .doc("max angle of the plane normal from world vertical (reference 60, paper 30)"),
      ParamSpec::real("max_floor_height", d.max_floor_height).range(0, 10).unit_of("m")
          .doc("max |world z| of the floor (reference 0.3, paper 0.5)"),
      ParamSpec::integer("floor_search_iterations", d.floor_search_iterations).range(1, 20)
          .doc("planes tried (a rejected plane's inliers are removed before the next)"),
      ParamSpec::enumeration("fit_subsample", stages::to_string(d.fit_subsample), {"full", "stride", "voxel"})
          .doc("points RANSAC fits on: all valid (reference), every k-th, or 1 cm voxel centroids"),
      ParamSpec::integer("fit_sample_points", d.fit_sample_points).range(100, 1e7)
          .doc("target RANSAC sample size for fit_subsample: stride"),
      ParamSpec::real("voxel_leaf_size", d.voxel_leaf_size).range(0.001, 1).unit_of("m")
          .doc("voxel edge for fit_subsample: voxel"),
      ParamSpec::integer("close_holes_px", d.close_holes_px).range(0, 100).unit_of("px")
          .doc("close depth holes inside the floor up to this radius; 0 = off (reference)"),
  };
  ransac.check = check_with(to_ransac_params);
  ransac.slots.writes = {SlotUse::of(slots::kFloor)};
  ransac.example =
      "- name: segmentation\n"
      "  plugin: ground_segmentation\n"
      "  params: {inlier_distance: 0.05, ransac_iterations: 100, fit_subsample: stride}\n";
  ransac.create_node = [](const NodeContext& ctx) { return std::make_unique<GroundSegmentationNode>(ctx); };
  registry.add(std::move(ransac));

  const stages::FixedPlaneParams f;
  PluginSpec fixed;
  fixed.name = "fixed_floor_plane";
  fixed.description = "Floor plane from the camera pose and a known floor height (no RANSAC).";
  fixed.params = {
      ParamSpec::real("floor_height", f.floor_height).range(-10, 10).unit_of("m").doc("world z of the floor"),
      ParamSpec::real("inlier_distance", f.inlier_distance).range(0.001, 1).unit_of("m")
          .doc("floor-mask band around the plane"),
      ParamSpec::integer("close_holes_px", f.close_holes_px).range(0, 100).unit_of("px")
          .doc("close depth holes inside the floor up to this radius; 0 = off"),
  };
  fixed.check = check_with(to_fixed_params);
  fixed.slots.writes = {SlotUse::of(slots::kFloor)};
  fixed.example =
      "- name: segmentation\n"
      "  plugin: fixed_floor_plane\n"
      "  params: {floor_height: 0.0, inlier_distance: 0.05}\n";
  fixed.create_node = [](const NodeContext& ctx) { return std::make_unique<FixedFloorPlaneNode>(ctx); };
  registry.add(std::move(fixed));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("segmentation", "Floor plane segmentation", dirtflow::plugins::register_plugins)
