// Plugins `spectral_residual_saliency` (ours: reference, paper and phase-only
// arithmetic) and `opencv_saliency` (OpenCV contrib's StaticSaliencySpectralResidual,
// an independent implementation to compare against). Adapters over stages/saliency.
#include <dirtflow/plugin.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "normalise/artificial_dirt.h"
#include "saliency/opencv_spectral_residual.h"
#include "saliency/spectral_residual.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

using stages::SpectralResidualParams;

// A node's parameters: the stage's, plus the slot the map goes to and M.
struct SpectralResidualNodeParams : SpectralResidualParams {
  std::string output = slots::kSaliency.name;
  double max_expected_response = 0;  // 0 = the variant's measured default
};
struct OpenCvNodeParams : stages::OpenCvSpectralResidualParams {
  double max_expected_response = 1.0;
};

// The floor-restriction parameters both plugins share.
template <class S>
void add_mask_params(ParamTable<S>& t) {
  t.boolean("restrict_to_mask", &S::restrict_to_mask)
      .doc("zero the map outside the eroded floor mask");
  t.integer("mask_dilate_iterations", &S::mask_dilate_iterations)
      .range(0, 200)
      .doc("3x3 dilations of the floor mask (per 640 px of width)");
  t.integer("mask_erode_iterations", &S::mask_erode_iterations)
      .range(0, 500)
      .doc("3x3 erosions of the floor mask, removing its strong edge (per 640 px)");
  t.integer("mask_vertical_erode_iterations", &S::mask_vertical_erode_iterations)
      .range(0, 500)
      .doc("further 3x1 vertical erosions (per 640 px)");
  t.boolean("scale_mask_with_width", &S::scale_mask_with_width)
      .doc("scale the iteration counts by width/640");
  t.boolean("zero_border", &S::zero_border)
      .doc("zero a band at the image border; false keeps it (the reference in effect)");
  t.real("border_fraction", &S::border_fraction)
      .range(0, 0.5)
      .doc("border band: W*f left/right, H*f top/bottom");
}

const ParamTable<SpectralResidualNodeParams>& spectral_table() {
  static const auto table = [] {
    using S = SpectralResidualNodeParams;
    ParamTable<S> t;
    t.string("output", &S::output)
        .doc("slot of the map (another name lets a graph run several scales side by side)");
    t.enumeration("variant", &S::variant, {"reference", "paper", "phase_only"},
                  stages::parse_saliency_variant)
        .doc(
            "reference: |Re| unscaled, not squared, channel mean; paper: sum of |d|^2; "
            "phase_only: PFT (no residual)");
    t.real("image_size_ratio", &S::image_size_ratio)
        .range(0.01, 1)
        .doc("downscale before the DFT (reference 0.25: 640x480 -> 160x120)");
    t.enumeration("downscale", &S::downscale, {"bilinear", "area"}, stages::parse_downscale_method)
        .doc("bilinear (reference) or area: anti-aliased, fine texture and noise average out");
    t.enumeration("channels", &S::channels, {"bgr", "grey"}, stages::parse_saliency_channels)
        .doc(
            "bgr: a transform per colour channel (reference); grey: one on their grey, a third of "
            "the DFTs, blind to an item that differs in colour only");
    t.integer("blur_iterations", &S::blur_iterations)
        .range(0, 100)
        .doc("3x3 Gaussian passes at the small size");
    t.real("blur_sigma", &S::blur_sigma)
        .range(0, 10)
        .unit_of("px")
        .doc("sigma of the 3x3 Gaussian; 0 = OpenCV's fixed [1/4 1/2 1/4] taps (reference)");
    t.real("log_epsilon", &S::log_epsilon)
        .range(0, 1)
        .doc("log(A + eps) guard for zero amplitudes; 0 = none (reference; log 0 = -88, finite)");
    t.real("max_expected_response", &S::max_expected_response)
        .range(0, 1e15)
        .doc(
            "M: the largest artificial-dirt response expected, in this variant's raw units; "
            "0 = the variant's measured default (reference 1500)");
    t.real("edge_padding", &S::edge_padding)
        .range(0, 0.5)
        .doc(
            "mirror the small image by this fraction of its size before the DFT, so the jump "
            "between opposite edges is no saliency; 0 = none (reference)");
    add_mask_params(t);
    return t;
  }();
  return table;
}

const ParamTable<OpenCvNodeParams>& opencv_table() {
  static const auto table = [] {
    using S = OpenCvNodeParams;
    ParamTable<S> t;
    t.integer("resized_width", &S::resized_width)
        .range(8, 4096)
        .unit_of("px")
        .doc("OpenCV's working width");
    t.integer("resized_height", &S::resized_height)
        .range(8, 4096)
        .unit_of("px")
        .doc("OpenCV's working height");
    t.real("max_expected_response", &S::max_expected_response)
        .range(1e-9, 1e15)
        .doc("M in OpenCV's units (its map is scaled to [0, 1] per image)");
    add_mask_params(t);
    return t;
  }();
  return table;
}

class SpectralResidualNode : public Node {
 public:
  explicit SpectralResidualNode(const NodeContext& ctx)
      : name_(ctx.node_name),
        params_(spectral_table().read(ctx.params)),
        max_response_(params_.max_expected_response > 0
                          ? params_.max_expected_response
                          : stages::default_max_response(params_.variant)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    stages::check_saliency_inputs(view.image, view.valid_mask, name_);
    auto& ws = workspaces_.local();
    slots::SaliencyOutput out;
    // Fresh matrices: they travel on with the frame.
    stages::compute_raw_saliency(view.image, params_, ws, out.map);
    stages::compute_restriction_mask(view.image.size(), view.valid_mask, params_, ws,
                                     out.restriction);
    stages::apply_restriction_mask(out.map, out.restriction);
    out.settings = static_cast<const SpectralResidualParams&>(params_);
    out.max_expected_response = max_response_;
    out.variant = stages::to_string(params_.variant);
    frame.set(Slot<slots::SaliencyOutput>{params_.output.c_str()}, std::move(out));
  }

 private:
  std::string name_;
  SpectralResidualNodeParams params_;  // owns the output slot's name for the node's lifetime
  double max_response_ = 0;
  PerThread<stages::SaliencyWorkspace> workspaces_;
};

class OpenCvSaliencyNode : public Node {
 public:
  explicit OpenCvSaliencyNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(opencv_table().read(ctx.params)) {
    require_valid(params_.validate(), name_);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    stages::check_saliency_inputs(view.image, view.valid_mask, name_);
    auto& ws = workspaces_.local();
    slots::SaliencyOutput out;
    stages::compute_opencv_raw_saliency(view.image, params_, ws, out.map);
    stages::compute_restriction_mask(view.image.size(), view.valid_mask,
                                     params_.restriction_params(), ws.mask_workspace,
                                     out.restriction);
    stages::apply_restriction_mask(out.map, out.restriction);
    out.settings = static_cast<const stages::OpenCvSpectralResidualParams&>(params_);
    out.max_expected_response = params_.max_expected_response;
    out.variant = "opencv";
    frame.set(slots::kSaliency, std::move(out));
  }

 private:
  std::string name_;
  OpenCvNodeParams params_;
  PerThread<stages::OpenCvSaliencyWorkspace> workspaces_;
};

void register_plugins(Registry& registry) {
  PluginSpec sr;
  sr.name = "spectral_residual_saliency";
  sr.description =
      "Spectral residual saliency per colour channel (Hou & Zhang 2007), floor-restricted.";
  sr.params = spectral_table().schema();
  sr.check = check_with([](const Params& p) { return spectral_table().read(p); });
  sr.contract = [](const Params& p) {
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye)};
    c.writes = {SlotUse::named<slots::SaliencyOutput>(spectral_table().read(p).output)};
    return c;
  };
  sr.slots = sr.contract(Params::defaults(sr.params));
  sr.example =
      "- name: saliency\n"
      "  plugin: spectral_residual_saliency\n"
      "  params: {variant: reference, image_size_ratio: 0.25, blur_iterations: 3}\n";
  sr.create_node = [](const NodeContext& ctx) {
    return std::make_unique<SpectralResidualNode>(ctx);
  };
  registry.add(std::move(sr));

  PluginSpec cv;
  cv.name = "opencv_saliency";
  cv.description =
      "OpenCV contrib's StaticSaliencySpectralResidual (grey, 64x64), floor-restricted.";
  cv.params = opencv_table().schema();
  cv.check = check_with([](const Params& p) { return opencv_table().read(p); });
  cv.slots.reads = {SlotUse::of(slots::kBirdseye)};
  cv.slots.writes = {SlotUse::of(slots::kSaliency)};
  cv.example =
      "- name: saliency\n"
      "  plugin: opencv_saliency\n"
      "  params: {resized_width: 64, resized_height: 64}\n";
  cv.create_node = [](const NodeContext& ctx) { return std::make_unique<OpenCvSaliencyNode>(ctx); };
  registry.add(std::move(cv));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("saliency", "Spectral residual saliency", dirtflow::plugins::register_plugins)
