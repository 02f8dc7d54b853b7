// Plugin `periodic_texture_suppression`: evidence that repeats with the floor's own period
// (tiles, prints, parquet) is texture, not dirt. Adapter over stages/periodicity.
#include <dirtflow/plugin.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "periodicity/periodic_texture.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

stages::PeriodicTextureParams to_stage_params(const Params& p) {
  stages::PeriodicTextureParams s;
  s.scale = p.get_double("scale");
  s.highpass_sigma_m = p.get_double("highpass_sigma_m");
  s.min_period_m = p.get_double("min_period_m");
  s.max_period_m = p.get_double("max_period_m");
  s.min_correlation = p.get_double("min_correlation");
  s.min_relative_correlation = p.get_double("min_relative_correlation");
  s.min_overlap = p.get_double("min_overlap");
  s.max_periods = int(p.get_int("max_periods"));
  s.echo_radius_m = p.get_double("echo_radius_m");
  s.min_evidence = p.get_double("min_evidence");
  s.keep_ratio = p.get_double("keep_ratio");
  s.drop_ratio = p.get_double("drop_ratio");
  return s;
}

class PeriodicTextureNode : public Node {
 public:
  explicit PeriodicTextureNode(const NodeContext& ctx)
      : name_(ctx.node_name),
        input_name_(ctx.params.get_string("input")),
        output_name_(ctx.params.get_string("output")),
        echo_name_(ctx.params.get_string("echo_output")),
        params_(to_stage_params(ctx.params)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    const cv::Mat& evidence = frame.get(Slot<cv::Mat>{input_name_.c_str()});
    auto& workspace = workspaces_.local();
    const double ppm = view.mapping.pixels_per_metre;
    const auto periods =
        stages::estimate_floor_periods(view.image, view.valid_mask, ppm, params_, workspace);
    cv::Mat echo;
    cv::Mat out = stages::suppress_periodic_texture(evidence, view.valid_mask, periods, ppm, params_,
                                                    workspace, echo_name_.empty() ? nullptr : &echo);
    frame.set(Slot<cv::Mat>{output_name_.c_str()}, std::move(out));
    if (!echo_name_.empty()) frame.set(Slot<cv::Mat>{echo_name_.c_str()}, std::move(echo));
  }

 private:
  std::string name_;
  std::string input_name_;  // the slot names, owned for the lifetime of the node
  std::string output_name_;
  std::string echo_name_;
  stages::PeriodicTextureParams params_;
  PerThread<stages::PeriodicTextureWorkspace> workspaces_;
};

std::string check_node(const Params& p) {
  if (p.get_string("input") == p.get_string("output"))
    return "output '" + p.get_string("output") + "' is also the input";
  const std::string& echo = p.get_string("echo_output");
  if (!echo.empty() && (echo == p.get_string("output") || echo == p.get_string("input")))
    return "echo_output '" + echo + "' must differ from input and output";
  return check_with(to_stage_params)(p);
}

void register_plugins(Registry& registry) {
  const stages::PeriodicTextureParams d;
  PluginSpec spec;
  spec.name = "periodic_texture_suppression";
  spec.description =
      "Drops evidence that repeats with the floor's own period (tiles, prints, parquet): texture, not dirt.";
  spec.params = {
      ParamSpec::string("input", "saliency_evidence").doc("slot of the CV_32F evidence (D_s units)"),
      ParamSpec::string("output", slots::kDirtSaliency.name).doc("slot of the suppressed evidence"),
      ParamSpec::string("echo_output", "")
          .doc("slot for the echo map (the evidence of each pixel's twins), for frame_debug_writer; empty = none"),
      ParamSpec::real("scale", d.scale).range(0.05, 1)
          .doc("working size of the period estimate, fraction of the bird's-eye size"),
      ParamSpec::real("highpass_sigma_m", d.highpass_sigma_m).range(0.001, 1).unit_of("m")
          .doc("Gaussian blur subtracted from the grey view before the autocorrelation"),
      ParamSpec::real("min_period_m", d.min_period_m).range(0.005, 10).unit_of("m")
          .doc("shortest period looked for"),
      ParamSpec::real("max_period_m", d.max_period_m).range(0.005, 10).unit_of("m")
          .doc("longest period looked for"),
      ParamSpec::real("min_correlation", d.min_correlation).range(0, 1)
          .doc("autocorrelation coefficient at which a lag is a period of the floor"),
      ParamSpec::real("min_relative_correlation", d.min_relative_correlation).range(0, 1)
          .doc("share of the best lag's coefficient another lag needs to be a period too"),
      ParamSpec::real("min_overlap", d.min_overlap).range(0.01, 1)
          .doc("share of the floor that must overlap its shifted copy for a lag to count"),
      ParamSpec::integer("max_periods", d.max_periods).range(0, 16)
          .doc("strongest periods used (one per +-v pair); 0 = off"),
      ParamSpec::real("echo_radius_m", d.echo_radius_m).range(0, 0.5).unit_of("m")
          .doc("a twin is the largest evidence this close to p +- period"),
      ParamSpec::real("min_evidence", d.min_evidence).at_least(0)
          .doc("evidence below this passes untouched (no twin search)"),
      ParamSpec::real("keep_ratio", d.keep_ratio).range(0, 100)
          .doc("twin / evidence up to which the evidence is kept in full"),
      ParamSpec::real("drop_ratio", d.drop_ratio).range(0, 100)
          .doc("twin / evidence from which the evidence is dropped (linear in between)"),
  };
  spec.check = check_node;
  spec.contract = [](const Params& p) {
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye), SlotUse::named<cv::Mat>(p.get_string("input"))};
    c.writes = {SlotUse::named<cv::Mat>(p.get_string("output"))};
    if (!p.get_string("echo_output").empty())
      c.writes.push_back(SlotUse::named<cv::Mat>(p.get_string("echo_output")));
    return c;
  };
  spec.slots = spec.contract(Params::defaults(spec.params));
  spec.example =
      "- name: periodic\n"
      "  plugin: periodic_texture_suppression\n"
      "  after: [normalise]\n"
      "  params: {input: saliency_evidence, output: dirt_saliency, echo_output: periodic_echo}\n";
  spec.create_node = [](const NodeContext& ctx) { return std::make_unique<PeriodicTextureNode>(ctx); };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("periodicity", "Periodic floor texture suppression", dirtflow::plugins::register_plugins)
