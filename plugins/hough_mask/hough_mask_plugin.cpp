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

const ParamTable<stages::LineMaskParams>& param_table() {
  static const auto table = [] {
    using S = stages::LineMaskParams;
    ParamTable<S> t;
    t.real("canny_low", &S::canny_low)
        .range(0, 10000)
        .doc("Canny low threshold (reference 90; paper era 150)");
    t.real("canny_high", &S::canny_high)
        .range(0, 10000)
        .doc("Canny high threshold (reference 170; paper era 200)");
    t.integer("canny_aperture", &S::canny_aperture)
        .range(3, 7)
        .unit_of("px")
        .doc("Sobel aperture: 3, 5 or 7");
    t.real("rho_px", &S::rho_px).range(0.1, 100).unit_of("px").doc("Hough distance resolution");
    t.real("theta_deg", &S::theta_deg).range(0.01, 90).unit_of("deg").doc("Hough angle resolution");
    t.integer("votes", &S::votes).range(1, 100000).doc("Hough accumulator threshold");
    t.real("min_length_px", &S::min_length_px)
        .range(0, 10000)
        .unit_of("px")
        .doc("shortest segment kept");
    t.real("max_gap_px", &S::max_gap_px)
        .range(0, 10000)
        .unit_of("px")
        .doc("largest gap joined within one segment");
    t.integer("thickness_px", &S::thickness_px)
        .range(1, 200)
        .unit_of("px")
        .doc("width of the band removed along each segment");
    t.real("min_alignment", &S::min_alignment)
        .range(0, 1)
        .doc(
            "keep a segment only if this fraction of its pixels has an edge whose gradient "
            "is perpendicular to it (0 = keep all, the reference; drops lines chained from "
            "busy texture)");
    t.real("alignment_tolerance_deg", &S::alignment_tolerance_deg)
        .range(0.1, 90)
        .unit_of("deg")
        .doc("angle between an edge's gradient and the segment's normal that counts as aligned");
    t.real("detect_scale", &S::detect_scale)
        .range(0.1, 1)
        .doc(
            "look for the lines in the image downscaled by this factor and scale them back "
            "(0.5: a quarter of the pixels; lengths and votes stay in full-size pixels)");
    return t;
  }();
  return table;
}

class HoughLineMaskNode : public Node {
 public:
  explicit HoughLineMaskNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(param_table().read(ctx.params)) {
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
  PluginSpec spec;
  spec.name = "hough_line_mask";
  spec.description =
      "Canny + probabilistic Hough line segments, painted as a mask of removed pixels.";
  spec.params = param_table().schema();
  spec.check = check_with([](const Params& p) { return param_table().read(p); });
  spec.slots.reads = {SlotUse::of(slots::kBirdseye)};
  spec.slots.writes = {SlotUse::of(slots::kLineMask)};
  spec.example =
      "- name: lines\n"
      "  plugin: hough_line_mask\n"
      "  after: [warp]\n"
      "  params: {canny_low: 90, canny_high: 170, votes: 80, min_length_px: 30, max_gap_px: 10,\n"
      "           thickness_px: 13}\n";
  spec.create_node = [](const NodeContext& ctx) {
    return std::make_unique<HoughLineMaskNode>(ctx);
  };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("hough_mask", "Line removal mask", dirtflow::plugins::register_plugins)
