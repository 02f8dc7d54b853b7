// Plugins `floor_appearance_model` (dirt as what a per-scene model of the floor's colours,
// learned online from the robot's own frames, finds improbable; stateful) and
// `evidence_fusion` (several evidence maps into one). Adapters over stages/floor_model and
// stages/fusion.
#include <dirtflow/plugin.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "floor_model/floor_model.h"
#include "fusion/evidence_fusion.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

// A node's parameters: the model's, plus the slot its evidence goes to.
struct FloorModelNodeParams : stages::FloorModelParams {
  std::string output = "colour_evidence";
};

const ParamTable<FloorModelNodeParams>& model_table() {
  static const auto table = [] {
    using S = FloorModelNodeParams;
    ParamTable<S> t;
    t.string("output", &S::output).doc("slot the evidence map is written to");
    t.real("scale", &S::scale).range(0.05, 1).doc("working size, fraction of the bird's-eye size");
    t.real("smooth_sigma", &S::smooth_sigma)
        .range(0, 10)
        .unit_of("px")
        .doc("Gaussian smoothing at the working size; 0 = off");
    t.integer("edge_margin_px", &S::edge_margin_px)
        .range(0, 200)
        .unit_of("px")
        .doc("erosion of the valid floor mask before use (bird's-eye px)");
    t.integer("components", &S::components).range(1, 12).doc("Gaussian mixture components");
    t.integer("samples_per_frame", &S::samples_per_frame)
        .range(50, 1000000)
        .doc("floor pixels remembered per frame");
    t.integer("memory_samples", &S::memory_samples)
        .range(50, 10000000)
        .doc("floor pixels remembered in all (the oldest are replaced)");
    t.integer("refit_every", &S::refit_every).range(1, 100000).doc("frames between fits");
    t.integer("em_iterations", &S::em_iterations).range(1, 1000).doc("EM iterations per fit");
    t.real("trim_fraction", &S::trim_fraction)
        .range(0, 0.49)
        .doc(
            "least probable share of the samples left out of the refit (dirt seen while "
            "learning)");
    t.real("min_sigma", &S::min_sigma)
        .range(0.01, 100)
        .doc("smallest standard deviation of a component (8-bit Lab units)");
    t.real("offset_sigma", &S::offset_sigma)
        .range(0, 100)
        .doc("distance from the floor model that gives zero evidence (sigmas)");
    t.real("sigma_scale", &S::sigma_scale)
        .range(1e-6, 10)
        .doc("evidence per sigma (0.04: T_d 0.15 = 3.75 sigmas beyond the offset)");
    return t;
  }();
  return table;
}

// Fusion's parameters (the stage takes them as arguments, not as one struct).
struct FusionNodeParams {
  std::vector<std::string> inputs{"saliency_evidence", "colour_evidence"};
  std::vector<double> weights;
  stages::FusionMode mode = stages::FusionMode::kGeometricMean;
  stages::FusionGate gate;
  std::string output = "dirt_saliency";
};

const ParamTable<FusionNodeParams>& fusion_table() {
  static const auto table = [] {
    using S = FusionNodeParams;
    ParamTable<stages::FusionGate> gate;
    gate.real("gate_floor", &stages::FusionGate::floor)
        .range(0.01, 1)
        .doc("gated: share of the first input kept where the gate inputs are 0");
    gate.real("gate_full", &stages::FusionGate::full)
        .range(1e-6, 10)
        .doc("gated: gate input value that keeps the first input in full");
    ParamTable<S> t;
    t.strings("inputs", &S::inputs).doc("slots of the CV_32F evidence maps to combine");
    t.reals("weights", &S::weights).at_least(0).doc("one weight per input; empty = equal");
    t.enumeration("mode", &S::mode, {"mean", "geometric_mean", "min", "max", "gated"},
                  stages::parse_fusion_mode)
        .doc(
            "mean: weighted sum; geometric_mean: all must agree; min: AND; max: OR; gated: the "
            "first input, weakened to gate_floor where the others see nothing");
    t.include(&S::gate, gate);
    t.string("output", &S::output).doc("slot of the fused map");
    return t;
  }();
  return table;
}

class FloorModelNode : public Node {
 public:
  explicit FloorModelNode(const NodeContext& ctx)
      : params_(model_table().read(ctx.params)), model_(params_) {}

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    cv::Mat evidence = model_.process(view.image, view.valid_mask, frame.index);
    frame.set(Slot<cv::Mat>{params_.output.c_str()}, std::move(evidence));
  }

 private:
  FloorModelNodeParams params_;  // owns the slot name for the lifetime of the node
  stages::FloorModel model_;
};

class FusionNode : public Node {
 public:
  explicit FusionNode(const NodeContext& ctx) : params_(fusion_table().read(ctx.params)) {}

  void process(Frame& frame) override {
    std::vector<cv::Mat> maps;
    maps.reserve(params_.inputs.size());
    for (const std::string& input : params_.inputs)
      maps.push_back(frame.get(Slot<cv::Mat>{input.c_str()}));
    frame.set(Slot<cv::Mat>{params_.output.c_str()},
              stages::fuse_evidence(maps, params_.weights, params_.mode, params_.gate));
  }

 private:
  FusionNodeParams params_;  // owns the slot names for the lifetime of the node
};

std::string check_fusion(const Params& params) {
  const FusionNodeParams p = fusion_table().read(params);
  const auto& inputs = p.inputs;
  const auto& weights = p.weights;
  if (inputs.empty()) return "inputs must name at least one evidence slot";
  if (!weights.empty() && weights.size() != inputs.size())
    return "weights must be empty or one per input (" + std::to_string(inputs.size()) + "), got " +
           std::to_string(weights.size());
  for (const std::string& in : inputs)
    if (in == p.output) return "output '" + in + "' is also an input";
  if (p.mode == stages::FusionMode::kGated && inputs.size() < 2)
    return "mode gated needs the evidence and at least one gate input";
  return "";
}

void register_plugins(Registry& registry) {
  PluginSpec model;
  model.name = "floor_appearance_model";
  model.description =
      "Dirt as what a per-scene Gaussian mixture of the floor's colours, learned online, finds improbable.";
  model.stateful = true;  // learns from the frames in capture order
  model.params = model_table().schema();
  model.check = check_with([](const Params& p) { return model_table().read(p); });
  model.contract = [](const Params& p) {
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye)};
    c.writes = {SlotUse::named<cv::Mat>(model_table().read(p).output)};
    return c;
  };
  model.slots = model.contract(Params::defaults(model.params));
  model.example =
      "- name: floor_model\n"
      "  plugin: floor_appearance_model\n"
      "  after: [warp]\n"
      "  params: {output: colour_evidence, components: 4, refit_every: 8}\n";
  model.create_node = [](const NodeContext& ctx) { return std::make_unique<FloorModelNode>(ctx); };
  registry.add(std::move(model));

  PluginSpec fusion;
  fusion.name = "evidence_fusion";
  fusion.description = "Combines several dirt evidence maps (same units) into one.";
  fusion.params = fusion_table().schema();
  fusion.check = check_fusion;
  fusion.contract = [](const Params& p) {
    const FusionNodeParams n = fusion_table().read(p);
    SlotContract c;
    for (const std::string& in : n.inputs) c.reads.push_back(SlotUse::named<cv::Mat>(in));
    c.writes = {SlotUse::named<cv::Mat>(n.output)};
    return c;
  };
  fusion.slots = fusion.contract(Params::defaults(fusion.params));
  fusion.example =
      "- name: fusion\n"
      "  plugin: evidence_fusion\n"
      "  after: [normalise, floor_model]\n"
      "  params: {inputs: [saliency_evidence, colour_evidence], mode: geometric_mean}\n";
  fusion.create_node = [](const NodeContext& ctx) { return std::make_unique<FusionNode>(ctx); };
  registry.add(std::move(fusion));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("floor_model", "Floor appearance model and evidence fusion",
                dirtflow::plugins::register_plugins)
