// Plugin `hough_line_mask`: straight lines of the floor image (tile grooves,
// carpet borders, skirting) as a mask the threshold stage removes from the
// dirt saliency. Runs beside the saliency branch. Adapter over stages/hough_mask.
#include <dirtflow/plugin.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "hough_mask/line_mask.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

stages::LineMaskParams to_stage_params(const Params& p) {
  stages::LineMaskParams s;
  s.canny_low = p.get_double("canny_low");
  s.canny_high = p.get_double("canny_high");
  s.canny_aperture = int(p.get_int("canny_aperture"));
  s.rho_px = p.get_double("rho_px");
  s.theta_deg = p.get_double("theta_deg");
  s.votes = int(p.get_int("votes"));
  s.min_length_px = p.get_double("min_length_px");
  s.max_gap_px = p.get_double("max_gap_px");
  s.thickness_px = int(p.get_int("thickness_px"));
  s.min_alignment = p.get_double("min_alignment");
  s.alignment_tolerance_deg = p.get_double("alignment_tolerance_deg");
  return s;
}

class HoughLineMaskNode : public Node {
 public:
  explicit HoughLineMaskNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(to_stage_params(ctx.params)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    const auto lines = stages::detect_lines(view.image, params_, workspaces_.local());
    frame.set(slots::kLineMask, stages::line_mask(view.image.size(), lines, params_.thickness_px));
  }

 private:
  std::string name_;
  stages::LineMaskParams params_;
  PerThread<stages::LineMaskWorkspace> workspaces_;
};

void register_plugins(Registry& registry) {
  const stages::LineMaskParams d;
  PluginSpec spec;
  spec.name = "hough_line_mask";
  spec.description = "Canny + probabilistic Hough line segments, painted as a mask of removed pixels.";
  spec.params = {
      ParamSpec::real("canny_low", d.canny_low).range(0, 10000).doc("Canny low threshold (reference 90; paper era 150)"),
      ParamSpec::real("canny_high", d.canny_high).range(0, 10000).doc("Canny high threshold (reference 170; paper era 200)"),
      ParamSpec::integer("canny_aperture", d.canny_aperture).range(3, 7).unit_of("px").doc("Sobel aperture: 3, 5 or 7"),
      ParamSpec::real("rho_px", d.rho_px).range(0.1, 100).unit_of("px").doc("Hough distance resolution"),
      ParamSpec::real("theta_deg", d.theta_deg).range(0.01, 90).unit_of("deg").doc("Hough angle resolution"),
      ParamSpec::integer("votes", d.votes).range(1, 100000).doc("Hough accumulator threshold"),
      ParamSpec::real("min_length_px", d.min_length_px).range(0, 10000).unit_of("px").doc("shortest segment kept"),
      ParamSpec::real("max_gap_px", d.max_gap_px).range(0, 10000).unit_of("px")
          .doc("largest gap joined within one segment"),
      ParamSpec::integer("thickness_px", d.thickness_px).range(1, 200).unit_of("px")
          .doc("width of the band removed along each segment"),
      ParamSpec::real("min_alignment", d.min_alignment).range(0, 1)
          .doc("keep a segment only if this fraction of its pixels has an edge whose gradient "
               "is perpendicular to it (0 = keep all, the reference; drops lines chained from "
               "busy texture)"),
      ParamSpec::real("alignment_tolerance_deg", d.alignment_tolerance_deg).range(0.1, 90)
          .unit_of("deg").doc("angle between an edge's gradient and the segment's normal that counts as aligned"),
  };
  spec.check = check_with(to_stage_params);
  spec.slots.reads = {SlotUse::of(slots::kBirdseye)};
  spec.slots.writes = {SlotUse::of(slots::kLineMask)};
  spec.example =
      "- name: lines\n"
      "  plugin: hough_line_mask\n"
      "  after: [warp]\n"
      "  params: {canny_low: 90, canny_high: 170, votes: 80, min_length_px: 30, max_gap_px: 10,\n"
      "           thickness_px: 13}\n";
  spec.create_node = [](const NodeContext& ctx) { return std::make_unique<HoughLineMaskNode>(ctx); };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("hough_mask", "Line removal mask", dirtflow::plugins::register_plugins)
