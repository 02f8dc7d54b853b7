// Plugin `thin_structure_evidence`: evidence for thin and tiny items at the bird's-eye view's
// full resolution, in the local saliency normalisation's units (adapter over
// stages/thin_structure).
#include <dirtflow/plugin.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "thin_structure/thin_structure.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

// A node's parameters: the stage's, plus the slot its evidence goes to.
struct ThinStructureNodeParams : stages::ThinStructureParams {
  std::string output = "thin_evidence";
};

const ParamTable<ThinStructureNodeParams>& param_table() {
  static const auto table = [] {
    using S = ThinStructureNodeParams;
    ParamTable<S> t;
    t.string("output", &S::output).doc("slot the evidence map is written to");
    t.real("scale_px", &S::scale_px)
        .range(0.3, 10)
        .unit_of("px")
        .doc("Gaussian sigma of the Hessian: items about 2-3 of it wide respond most");
    t.real("integrate_px", &S::integrate_px)
        .range(0, 20)
        .unit_of("px")
        .doc("Gaussian sigma the curvature is averaged over; 0 = off");
    t.integer("window_px", &S::window_px)
        .range(3, 1001)
        .unit_of("px")
        .doc("odd side of the square the floor's mean and spread come from");
    t.real("offset_sigma", &S::offset_sigma)
        .range(0, 100)
        .doc("standard deviations above the floor's mean that give zero evidence");
    t.real("sigma_scale", &S::sigma_scale)
        .range(1e-6, 10)
        .doc("evidence per standard deviation (0.04: T_d 0.15 = 3.75 sigmas)");
    t.integer("edge_margin_px", &S::edge_margin_px)
        .range(0, 200)
        .unit_of("px")
        .doc("band inside the valid floor's edge left at zero");
    return t;
  }();
  return table;
}

class ThinStructureNode : public Node {
 public:
  explicit ThinStructureNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(param_table().read(ctx.params)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    cv::Mat evidence;
    stages::thin_structure_evidence(view.image, view.valid_mask, params_, workspaces_.local(),
                                    evidence);
    frame.set(Slot<cv::Mat>{params_.output.c_str()}, std::move(evidence));
  }

 private:
  std::string name_;
  ThinStructureNodeParams params_;  // owns the slot name for the lifetime of the node
  PerThread<stages::ThinStructureWorkspace> workspaces_;
};

void register_plugins(Registry& registry) {
  PluginSpec spec;
  spec.name = "thin_structure_evidence";
  spec.description =
      "Thin and tiny items (hair, needles, crumbs) at full resolution: Hessian curvature against "
      "the floor's own spread.";
  spec.params = param_table().schema();
  spec.check = check_with([](const Params& p) { return param_table().read(p); });
  spec.contract = [](const Params& p) {
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye)};
    c.writes = {SlotUse::named<cv::Mat>(param_table().read(p).output)};
    return c;
  };
  spec.slots = spec.contract(Params::defaults(spec.params));
  spec.example =
      "- name: thin\n"
      "  plugin: thin_structure_evidence\n"
      "  after: [warp]\n"
      "  params: {output: thin_evidence, scale_px: 0.7, window_px: 61}\n";
  spec.create_node = [](const NodeContext& ctx) {
    return std::make_unique<ThinStructureNode>(ctx);
  };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("thin_structure", "Thin and tiny item evidence",
                dirtflow::plugins::register_plugins)
