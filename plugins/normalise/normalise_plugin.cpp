// Plugin `artificial_dirt_normalise`: calibrates the saliency map against the
// response to four artificial dirt dots drawn on the same image, so that one
// dirt threshold works on clean and dirty floors alike (modes reference, paper),
// or against the floor around each pixel (mode local, no dots). Adapter over
// stages/normalise; works with any saliency plugin (it re-runs the upstream
// saliency through SaliencyOutput::raw_saliency).
#include <dirtflow/plugin.h>

#include <spdlog/spdlog.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "normalise/artificial_dirt.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

stages::ArtificialDirtParams to_stage_params(const Params& p) {
  stages::ArtificialDirtParams s;
  s.mode = parse_enum(p, "mode", stages::parse_normalisation_mode);
  s.max_expected_response = p.get_double("max_expected_response");
  s.dot_radius_px = p.get_double("dot_radius_px");
  s.scale_dots_with_width = p.get_bool("scale_dots_with_width");
  s.dot_shape = parse_enum(p, "dot_shape", stages::parse_dot_shape);
  s.dot_placement = parse_enum(p, "dot_placement", stages::parse_dot_placement);
  s.local_window_px = p.get_double("local_window_px");
  s.local_guard_px = p.get_double("local_guard_px");
  s.local_sigma_scale = p.get_double("local_sigma_scale");
  s.local_stats_ratio = p.get_double("local_stats_ratio");
  return s;
}

class NormaliseNode : public Node {
 public:
  explicit NormaliseNode(const NodeContext& ctx)
      : name_(ctx.node_name),
        input_name_(ctx.params.get_string("input")),
        output_name_(ctx.params.get_string("output")),
        params_(to_stage_params(ctx.params)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    const auto& saliency = frame.get(Slot<slots::SaliencyOutput>{input_name_.c_str()});
    // M: this node's setting if given, else the saliency implementation's.
    const double m = params_.max_expected_response > 0 ? params_.max_expected_response
                                                       : saliency.max_expected_response;
    stages::NormaliseInfo info;
    cv::Mat normalised = stages::normalise_saliency_with(
        view.image, view.valid_mask, saliency.map, saliency.restriction, saliency.raw_saliency,
        saliency.restriction_of, m, params_, workspaces_.local(), &info);
    if (!info.reason.empty()) return frame.skip(name_, info.reason);
    frame.set(Slot<cv::Mat>{output_name_.c_str()}, std::move(normalised));
  }

 private:
  std::string name_;
  std::string input_name_;   // the slot names, owned for the lifetime of the node
  std::string output_name_;
  stages::ArtificialDirtParams params_;
  PerThread<stages::NormaliseWorkspace> workspaces_;
};

void register_plugins(Registry& registry) {
  const stages::ArtificialDirtParams d;
  PluginSpec spec;
  spec.name = "artificial_dirt_normalise";
  spec.description = "Normalises saliency against the response to artificial dirt dots (paper eq. 15-17).";
  spec.params = {
      ParamSpec::string("input", slots::kSaliency.name).doc("slot of the saliency to normalise"),
      ParamSpec::string("output", slots::kDirtSaliency.name)
          .doc("slot of the normalised map (dirt_saliency, or an evidence slot for evidence_fusion)"),
      ParamSpec::enumeration("mode", stages::to_string(d.mode), {"reference", "paper", "local"})
          .doc("reference: (D - min D_a) min(1, max D_a / M) / (max D_a - min D_a), unclamped; "
               "paper: min(s (D - min D), r), eq. 15-17; "
               "local: sigmas above the ring of floor around each pixel (no dots)"),
      ParamSpec::real("max_expected_response", d.max_expected_response).range(0, 1e15)
          .doc("M in the saliency's raw units; 0 = the saliency plugin's value for its variant"),
      ParamSpec::real("dot_radius_px", d.dot_radius_px).range(0.5, 100).unit_of("px")
          .doc("radius of the dots per 640 px of width (reference ~3; the paper's 7x7 squares)"),
      ParamSpec::boolean("scale_dots_with_width", d.scale_dots_with_width).doc("scale the radius by width/640"),
      ParamSpec::enumeration("dot_shape", stages::to_string(d.dot_shape), {"disc", "square", "ellipse"})
          .doc("disc (filled), square (the paper's 7x7) or ellipse (the reference's r x r outline, r px thick)"),
      ParamSpec::enumeration("dot_placement", stages::to_string(d.dot_placement),
                             {"move_onto_floor", "fixed_in_mask"})
          .doc("move_onto_floor: dots off the restricted floor move onto it; fixed_in_mask: never "
               "moved, drawn into the floor mask too (reference)"),
      ParamSpec::real("local_window_px", d.local_window_px).range(3, 10000).unit_of("px")
          .doc("local mode: outer side of the ring of floor around each pixel, per 640 px of width"),
      ParamSpec::real("local_guard_px", d.local_guard_px).range(0, 10000).unit_of("px")
          .doc("local mode: inner side of that ring (left out: the item itself), per 640 px of width"),
      ParamSpec::real("local_sigma_scale", d.local_sigma_scale).range(1e-6, 10)
          .doc("local mode: D_s per standard deviation of the ring (0.04: T_d 0.15 = 3.75 sigma)"),
      ParamSpec::real("local_stats_ratio", d.local_stats_ratio).range(0.01, 1)
          .doc("local mode: size at which the ring statistics are taken (1 = full, exact)"),
  };
  spec.check = check_with(to_stage_params);
  spec.contract = [](const Params& p) {
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye),
               SlotUse::named<slots::SaliencyOutput>(p.get_string("input"))};
    c.writes = {SlotUse::named<cv::Mat>(p.get_string("output"))};
    return c;
  };
  spec.slots = spec.contract(Params::defaults(spec.params));
  spec.example =
      "- name: normalise\n"
      "  plugin: artificial_dirt_normalise\n"
      "  params: {mode: reference}\n";
  spec.create_node = [](const NodeContext& ctx) { return std::make_unique<NormaliseNode>(ctx); };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("normalise", "Normalisation against artificial dirt", dirtflow::plugins::register_plugins)
