// Plugin `artificial_dirt_normalise`: calibrates the saliency map against the
// response to four artificial dirt dots drawn on the same image, so that one
// dirt threshold works on clean and dirty floors alike (modes reference, paper),
// or against the floor around each pixel (mode local, no dots). Adapter over
// stages/normalise; works with any saliency plugin (it re-runs the upstream
// saliency, described by SaliencyOutput::settings, on the image with the dots).
#include <dirtflow/plugin.h>

#include <spdlog/spdlog.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "normalise/artificial_dirt.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

// A node's parameters: the stage's, plus the slots it reads and writes.
struct NormaliseNodeParams : stages::ArtificialDirtParams {
  std::string input = slots::kSaliency.name;
  std::string output = slots::kDirtSaliency.name;
};

const ParamTable<NormaliseNodeParams>& param_table() {
  static const auto table = [] {
    using S = NormaliseNodeParams;
    ParamTable<S> t;
    t.string("input", &S::input).doc("slot of the saliency to normalise");
    t.string("output", &S::output)
        .doc("slot of the normalised map (dirt_saliency, or an evidence slot for evidence_fusion)");
    t.enumeration("mode", &S::mode, {"reference", "paper", "local"},
                  stages::parse_normalisation_mode)
        .doc(
            "reference: (D - min D_a) min(1, max D_a / M) / (max D_a - min D_a), unclamped; "
            "paper: min(s (D - min D), r), eq. 15-17; "
            "local: sigmas above the ring of floor around each pixel (no dots)");
    t.real("max_expected_response", &S::max_expected_response)
        .range(0, 1e15)
        .doc("M in the saliency's raw units; 0 = the saliency plugin's value for its variant");
    t.real("dot_radius_px", &S::dot_radius_px)
        .range(0.5, 100)
        .unit_of("px")
        .doc("radius of the dots per 640 px of width (reference ~3; the paper's 7x7 squares)");
    t.boolean("scale_dots_with_width", &S::scale_dots_with_width)
        .doc("scale the radius by width/640");
    t.enumeration("dot_shape", &S::dot_shape, {"disc", "square", "ellipse"},
                  stages::parse_dot_shape)
        .doc(
            "disc (filled), square (the paper's 7x7) or ellipse (the reference's r x r outline, "
            "r px thick)");
    t.enumeration("dot_placement", &S::dot_placement, {"move_onto_floor", "fixed_in_mask"},
                  stages::parse_dot_placement)
        .doc(
            "move_onto_floor: dots off the restricted floor move onto it; fixed_in_mask: never "
            "moved, drawn into the floor mask too (reference)");
    t.real("local_window_px", &S::local_window_px)
        .range(3, 10000)
        .unit_of("px")
        .doc("local mode: outer side of the ring of floor around each pixel, per 640 px of width");
    t.real("local_guard_px", &S::local_guard_px)
        .range(0, 10000)
        .unit_of("px")
        .doc(
            "local mode: inner side of that ring (left out: the item itself), per 640 px of "
            "width");
    t.real("local_sigma_scale", &S::local_sigma_scale)
        .range(1e-6, 10)
        .doc("local mode: D_s per standard deviation of the ring (0.04: T_d 0.15 = 3.75 sigma)");
    t.real("local_stats_ratio", &S::local_stats_ratio)
        .range(0.01, 1)
        .doc("local mode: size at which the ring statistics are taken (1 = full, exact)");
    return t;
  }();
  return table;
}

class NormaliseNode : public Node {
 public:
  explicit NormaliseNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(param_table().read(ctx.params)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    const auto& saliency = frame.get(Slot<slots::SaliencyOutput>{params_.input.c_str()});
    // M: this node's setting if given, else the saliency implementation's.
    const double m = params_.max_expected_response > 0 ? params_.max_expected_response
                                                       : saliency.max_expected_response;
    Workspace& ws = workspaces_.local();
    const auto raw_saliency = [&](const cv::Mat& bgr, cv::Mat& raw) {
      stages::compute_raw_saliency(bgr, saliency.settings, ws.saliency, raw);
    };
    const auto restriction_of = [&](const cv::Mat& mask, cv::Mat& restriction) {
      stages::compute_restriction_mask(mask, saliency.settings, ws.saliency, restriction);
    };
    stages::NormaliseInfo info;
    cv::Mat normalised = stages::normalise_saliency_with(
        view.image, view.valid_mask, saliency.map, saliency.restriction, raw_saliency,
        restriction_of, m, params_, ws.normalise, &info);
    if (!info.reason.empty()) return frame.skip(name_, info.reason);
    frame.set(Slot<cv::Mat>{params_.output.c_str()}, std::move(normalised));
  }

 private:
  std::string name_;
  // The saliency repeated on the image with dots needs its own buffers beside normalisation's.
  struct Workspace {
    stages::NormaliseWorkspace normalise;
    stages::AnySaliencyWorkspace saliency;
  };
  NormaliseNodeParams params_;  // owns the slot names for the lifetime of the node
  PerThread<Workspace> workspaces_;
};

void register_plugins(Registry& registry) {
  PluginSpec spec;
  spec.name = "artificial_dirt_normalise";
  spec.description =
      "Normalises saliency against the response to artificial dirt dots (paper eq. 15-17).";
  spec.params = param_table().schema();
  spec.check = check_with([](const Params& p) { return param_table().read(p); });
  spec.contract = [](const Params& p) {
    const NormaliseNodeParams n = param_table().read(p);
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye), SlotUse::named<slots::SaliencyOutput>(n.input)};
    c.writes = {SlotUse::named<cv::Mat>(n.output)};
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

DIRTFLOW_PLUGIN("normalise", "Normalisation against artificial dirt",
                dirtflow::plugins::register_plugins)
