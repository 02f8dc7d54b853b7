// Plugin `periodic_texture_suppression`: evidence that repeats with the floor's own period
// (tiles, prints, parquet) is texture, not dirt. Adapter over stages/periodicity.
#include <dirtflow/plugin.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "periodicity/periodic_texture.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

// A node's parameters: the stage's, plus the slots it reads and writes.
struct PeriodicTextureNodeParams : stages::PeriodicTextureParams {
  std::string input = "saliency_evidence";
  std::string output = slots::kDirtSaliency.name;
  std::string echo_output;  // empty = none
};

const ParamTable<PeriodicTextureNodeParams>& param_table() {
  static const auto table = [] {
    using S = PeriodicTextureNodeParams;
    ParamTable<S> t;
    t.string("input", &S::input).doc("slot of the CV_32F evidence (D_s units)");
    t.string("output", &S::output).doc("slot of the suppressed evidence");
    t.string("echo_output", &S::echo_output)
        .doc(
            "slot for the echo map (the evidence of each pixel's twins), for frame_debug_writer; "
            "empty = none");
    t.real("scale", &S::scale)
        .range(0.05, 1)
        .doc("working size of the period estimate, fraction of the bird's-eye size");
    t.real("highpass_sigma_m", &S::highpass_sigma_m)
        .range(0.001, 1)
        .unit_of("m")
        .doc("Gaussian blur subtracted from the grey view before the autocorrelation");
    t.real("min_period_m", &S::min_period_m)
        .range(0.005, 10)
        .unit_of("m")
        .doc("shortest period looked for");
    t.real("max_period_m", &S::max_period_m)
        .range(0.005, 10)
        .unit_of("m")
        .doc("longest period looked for");
    t.real("min_correlation", &S::min_correlation)
        .range(0, 1)
        .doc("autocorrelation coefficient at which a lag is a period of the floor");
    t.real("min_relative_correlation", &S::min_relative_correlation)
        .range(0, 1)
        .doc("share of the best lag's coefficient another lag needs to be a period too");
    t.real("min_overlap", &S::min_overlap)
        .range(0.01, 1)
        .doc("share of the floor that must overlap its shifted copy for a lag to count");
    t.integer("max_periods", &S::max_periods)
        .range(0, 16)
        .doc("strongest periods used (one per +-v pair); 0 = off");
    t.real("echo_radius_m", &S::echo_radius_m)
        .range(0, 0.5)
        .unit_of("m")
        .doc("a twin is the largest evidence this close to p +- period");
    t.real("min_evidence", &S::min_evidence)
        .at_least(0)
        .doc("evidence below this passes untouched (no twin search)");
    t.real("keep_ratio", &S::keep_ratio)
        .range(0, 100)
        .doc("twin / evidence up to which the evidence is kept in full");
    t.real("drop_ratio", &S::drop_ratio)
        .range(0, 100)
        .doc("twin / evidence from which the evidence is dropped (linear in between)");
    return t;
  }();
  return table;
}

class PeriodicTextureNode : public Node {
 public:
  explicit PeriodicTextureNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(param_table().read(ctx.params)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    const cv::Mat& evidence = frame.get(Slot<cv::Mat>{params_.input.c_str()});
    auto& workspace = workspaces_.local();
    const double ppm = view.mapping.pixels_per_metre;
    const auto periods =
        stages::estimate_floor_periods(view.image, view.valid_mask, ppm, params_, workspace);
    cv::Mat echo;
    cv::Mat out =
        stages::suppress_periodic_texture(evidence, view.valid_mask, periods, ppm, params_,
                                          workspace, params_.echo_output.empty() ? nullptr : &echo);
    frame.set(Slot<cv::Mat>{params_.output.c_str()}, std::move(out));
    if (!params_.echo_output.empty())
      frame.set(Slot<cv::Mat>{params_.echo_output.c_str()}, std::move(echo));
  }

 private:
  std::string name_;
  PeriodicTextureNodeParams params_;  // owns the slot names for the lifetime of the node
  PerThread<stages::PeriodicTextureWorkspace> workspaces_;
};

std::string check_node(const Params& params) {
  const PeriodicTextureNodeParams p = param_table().read(params);
  if (p.input == p.output) return "output '" + p.output + "' is also the input";
  const std::string& echo = p.echo_output;
  if (!echo.empty() && (echo == p.output || echo == p.input))
    return "echo_output '" + echo + "' must differ from input and output";
  return p.validate();
}

void register_plugins(Registry& registry) {
  PluginSpec spec;
  spec.name = "periodic_texture_suppression";
  spec.description =
      "Drops evidence that repeats with the floor's own period (tiles, prints, parquet): texture, "
      "not dirt.";
  spec.params = param_table().schema();
  spec.check = check_node;
  spec.contract = [](const Params& p) {
    const PeriodicTextureNodeParams n = param_table().read(p);
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye), SlotUse::named<cv::Mat>(n.input)};
    c.writes = {SlotUse::named<cv::Mat>(n.output)};
    if (!n.echo_output.empty()) c.writes.push_back(SlotUse::named<cv::Mat>(n.echo_output));
    return c;
  };
  spec.slots = spec.contract(Params::defaults(spec.params));
  spec.example =
      "- name: periodic\n"
      "  plugin: periodic_texture_suppression\n"
      "  after: [normalise]\n"
      "  params: {input: saliency_evidence, output: dirt_saliency, echo_output: periodic_echo}\n";
  spec.create_node = [](const NodeContext& ctx) {
    return std::make_unique<PeriodicTextureNode>(ctx);
  };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("periodicity", "Periodic floor texture suppression",
                dirtflow::plugins::register_plugins)
