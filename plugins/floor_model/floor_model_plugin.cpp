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

stages::FloorModelParams to_model_params(const Params& p) {
  stages::FloorModelParams s;
  s.scale = p.get_double("scale");
  s.smooth_sigma = p.get_double("smooth_sigma");
  s.edge_margin_px = int(p.get_int("edge_margin_px"));
  s.components = int(p.get_int("components"));
  s.samples_per_frame = int(p.get_int("samples_per_frame"));
  s.memory_samples = int(p.get_int("memory_samples"));
  s.refit_every = int(p.get_int("refit_every"));
  s.em_iterations = int(p.get_int("em_iterations"));
  s.trim_fraction = p.get_double("trim_fraction");
  s.min_sigma = p.get_double("min_sigma");
  s.offset_sigma = p.get_double("offset_sigma");
  s.sigma_scale = p.get_double("sigma_scale");
  return s;
}

class FloorModelNode : public Node {
 public:
  explicit FloorModelNode(const NodeContext& ctx)
      : output_name_(ctx.params.get_string("output")), model_(to_model_params(ctx.params)) {}

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    cv::Mat evidence = model_.process(view.image, view.valid_mask, frame.index);
    frame.set(Slot<cv::Mat>{output_name_.c_str()}, std::move(evidence));
  }

 private:
  std::string output_name_;  // owns the slot name for the lifetime of the node
  stages::FloorModel model_;
};

class FusionNode : public Node {
 public:
  explicit FusionNode(const NodeContext& ctx)
      : inputs_(ctx.params.get_strings("inputs")),
        output_name_(ctx.params.get_string("output")),
        weights_(ctx.params.get_doubles("weights")),
        mode_(parse_enum(ctx.params, "mode", stages::parse_fusion_mode)) {
    gate_.floor = ctx.params.get_double("gate_floor");
    gate_.full = ctx.params.get_double("gate_full");
  }

  void process(Frame& frame) override {
    std::vector<cv::Mat> maps;
    maps.reserve(inputs_.size());
    for (const std::string& input : inputs_) maps.push_back(frame.get(Slot<cv::Mat>{input.c_str()}));
    frame.set(Slot<cv::Mat>{output_name_.c_str()},
              stages::fuse_evidence(maps, weights_, mode_, gate_));
  }

 private:
  std::vector<std::string> inputs_;  // the slot names, owned for the lifetime of the node
  std::string output_name_;
  std::vector<double> weights_;
  stages::FusionMode mode_;
  stages::FusionGate gate_;
};

std::string check_fusion(const Params& p) {
  const auto& inputs = p.get_strings("inputs");
  const auto& weights = p.get_doubles("weights");
  if (inputs.empty()) return "inputs must name at least one evidence slot";
  if (!weights.empty() && weights.size() != inputs.size())
    return "weights must be empty or one per input (" + std::to_string(inputs.size()) + "), got " +
           std::to_string(weights.size());
  for (const std::string& in : inputs)
    if (in == p.get_string("output")) return "output '" + in + "' is also an input";
  if (p.get_string("mode") == "gated" && inputs.size() < 2)
    return "mode gated needs the evidence and at least one gate input";
  return "";
}

void register_plugins(Registry& registry) {
  const stages::FloorModelParams d;
  PluginSpec model;
  model.name = "floor_appearance_model";
  model.description =
      "Dirt as what a per-scene Gaussian mixture of the floor's colours, learned online, finds improbable.";
  model.stateful = true;  // learns from the frames in capture order
  model.params = {
      ParamSpec::string("output", "colour_evidence").doc("slot the evidence map is written to"),
      ParamSpec::real("scale", d.scale).range(0.05, 1).doc("working size, fraction of the bird's-eye size"),
      ParamSpec::real("smooth_sigma", d.smooth_sigma).range(0, 10).unit_of("px")
          .doc("Gaussian smoothing at the working size; 0 = off"),
      ParamSpec::integer("edge_margin_px", d.edge_margin_px).range(0, 200).unit_of("px")
          .doc("erosion of the valid floor mask before use (bird's-eye px)"),
      ParamSpec::integer("components", d.components).range(1, 12).doc("Gaussian mixture components"),
      ParamSpec::integer("samples_per_frame", d.samples_per_frame).range(50, 1000000)
          .doc("floor pixels remembered per frame"),
      ParamSpec::integer("memory_samples", d.memory_samples).range(50, 10000000)
          .doc("floor pixels remembered in all (the oldest are replaced)"),
      ParamSpec::integer("refit_every", d.refit_every).range(1, 100000).doc("frames between fits"),
      ParamSpec::integer("em_iterations", d.em_iterations).range(1, 1000).doc("EM iterations per fit"),
      ParamSpec::real("trim_fraction", d.trim_fraction).range(0, 0.49)
          .doc("least probable share of the samples left out of the refit (dirt seen while learning)"),
      ParamSpec::real("min_sigma", d.min_sigma).range(0.01, 100)
          .doc("smallest standard deviation of a component (8-bit Lab units)"),
      ParamSpec::real("offset_sigma", d.offset_sigma).range(0, 100)
          .doc("distance from the floor model that gives zero evidence (sigmas)"),
      ParamSpec::real("sigma_scale", d.sigma_scale).range(1e-6, 10)
          .doc("evidence per sigma (0.04: T_d 0.15 = 3.75 sigmas beyond the offset)"),
  };
  model.check = check_with(to_model_params);
  model.contract = [](const Params& p) {
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye)};
    c.writes = {SlotUse::named<cv::Mat>(p.get_string("output"))};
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
  fusion.params = {
      ParamSpec::strings("inputs", {"saliency_evidence", "colour_evidence"})
          .doc("slots of the CV_32F evidence maps to combine"),
      ParamSpec::reals("weights", {}).at_least(0).doc("one weight per input; empty = equal"),
      ParamSpec::enumeration("mode", "geometric_mean", {"mean", "geometric_mean", "min", "max", "gated"})
          .doc("mean: weighted sum; geometric_mean: all must agree; min: AND; max: OR; gated: the "
               "first input, weakened to gate_floor where the others see nothing"),
      ParamSpec::real("gate_floor", 0.5).range(0.01, 1)
          .doc("gated: share of the first input kept where the gate inputs are 0"),
      ParamSpec::real("gate_full", 0.15).range(1e-6, 10)
          .doc("gated: gate input value that keeps the first input in full"),
      ParamSpec::string("output", "dirt_saliency").doc("slot of the fused map"),
  };
  fusion.check = check_fusion;
  fusion.contract = [](const Params& p) {
    SlotContract c;
    for (const std::string& in : p.get_strings("inputs"))
      c.reads.push_back(SlotUse::named<cv::Mat>(in));
    c.writes = {SlotUse::named<cv::Mat>(p.get_string("output"))};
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

DIRTFLOW_PLUGIN("floor_model", "Floor appearance model and evidence fusion", dirtflow::plugins::register_plugins)
