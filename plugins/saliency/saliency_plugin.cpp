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

// The floor-restriction parameters both plugins share.
void add_mask_params(ParamSchema& schema, const SpectralResidualParams& d) {
  schema.push_back(ParamSpec::boolean("restrict_to_mask", d.restrict_to_mask)
                       .doc("zero the map outside the eroded floor mask"));
  schema.push_back(ParamSpec::integer("mask_dilate_iterations", d.mask_dilate_iterations).range(0, 200)
                       .doc("3x3 dilations of the floor mask (per 640 px of width)"));
  schema.push_back(ParamSpec::integer("mask_erode_iterations", d.mask_erode_iterations).range(0, 500)
                       .doc("3x3 erosions of the floor mask, removing its strong edge (per 640 px)"));
  schema.push_back(ParamSpec::integer("mask_vertical_erode_iterations", d.mask_vertical_erode_iterations)
                       .range(0, 500).doc("further 3x1 vertical erosions (per 640 px)"));
  schema.push_back(ParamSpec::boolean("scale_mask_with_width", d.scale_mask_with_width)
                       .doc("scale the iteration counts by width/640"));
  schema.push_back(ParamSpec::boolean("zero_border", d.zero_border)
                       .doc("zero a band at the image border; false keeps it (the reference in effect)"));
  schema.push_back(ParamSpec::real("border_fraction", d.border_fraction).range(0, 0.5)
                       .doc("border band: W*f left/right, H*f top/bottom"));
}

template <class P>
void read_mask_params(const Params& p, P& out) {
  out.restrict_to_mask = p.get_bool("restrict_to_mask");
  out.mask_dilate_iterations = int(p.get_int("mask_dilate_iterations"));
  out.mask_erode_iterations = int(p.get_int("mask_erode_iterations"));
  out.mask_vertical_erode_iterations = int(p.get_int("mask_vertical_erode_iterations"));
  out.scale_mask_with_width = p.get_bool("scale_mask_with_width");
  out.zero_border = p.get_bool("zero_border");
  out.border_fraction = p.get_double("border_fraction");
}

SpectralResidualParams to_spectral_params(const Params& p) {
  SpectralResidualParams s;
  s.variant = parse_enum(p, "variant", stages::parse_saliency_variant);
  s.image_size_ratio = p.get_double("image_size_ratio");
  s.downscale = parse_enum(p, "downscale", stages::parse_downscale_method);
  s.blur_iterations = int(p.get_int("blur_iterations"));
  s.blur_sigma = p.get_double("blur_sigma");
  s.log_epsilon = p.get_double("log_epsilon");
  s.edge_padding = p.get_double("edge_padding");
  read_mask_params(p, s);
  return s;
}

stages::OpenCvSpectralResidualParams to_opencv_params(const Params& p) {
  stages::OpenCvSpectralResidualParams s;
  s.resized_width = int(p.get_int("resized_width"));
  s.resized_height = int(p.get_int("resized_height"));
  read_mask_params(p, s);
  return s;
}

class SpectralResidualNode : public Node {
 public:
  explicit SpectralResidualNode(const NodeContext& ctx)
      : name_(ctx.node_name),
        output_name_(ctx.params.get_string("output")),
        params_(to_spectral_params(ctx.params)) {
    require_valid(params_.validate(), name_);
    const double m = ctx.params.get_double("max_expected_response");
    max_response_ = m > 0 ? m : stages::default_max_response(params_.variant);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    stages::check_saliency_inputs(view.image, view.valid_mask, name_);
    auto& ws = workspaces_.local();
    slots::SaliencyOutput out;
    // Fresh matrices: they travel on with the frame.
    stages::compute_raw_saliency(view.image, params_, ws, out.map);
    stages::compute_restriction_mask(view.image.size(), view.valid_mask, params_, ws, out.restriction);
    stages::apply_restriction_mask(out.map, out.restriction);
    out.raw_saliency = [this](const cv::Mat& bgr, cv::Mat& raw) {
      stages::compute_raw_saliency(bgr, params_, workspaces_.local(), raw);
    };
    out.restriction_of = [this](const cv::Mat& mask, cv::Mat& restriction) {
      stages::compute_restriction_mask(mask.size(), mask, params_, workspaces_.local(), restriction);
    };
    out.max_expected_response = max_response_;
    out.variant = stages::to_string(params_.variant);
    frame.set(Slot<slots::SaliencyOutput>{output_name_.c_str()}, std::move(out));
  }

 private:
  std::string name_;
  std::string output_name_;  // owns the slot name for the lifetime of the node
  SpectralResidualParams params_;
  double max_response_ = 0;
  PerThread<stages::SaliencyWorkspace> workspaces_;
};

class OpenCvSaliencyNode : public Node {
 public:
  explicit OpenCvSaliencyNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(to_opencv_params(ctx.params)) {
    require_valid(params_.validate(), name_);
    max_response_ = ctx.params.get_double("max_expected_response");
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    stages::check_saliency_inputs(view.image, view.valid_mask, name_);
    auto& ws = workspaces_.local();
    slots::SaliencyOutput out;
    stages::compute_opencv_raw_saliency(view.image, params_, ws, out.map);
    stages::compute_restriction_mask(view.image.size(), view.valid_mask, params_.restriction_params(),
                                     ws.mask_workspace, out.restriction);
    stages::apply_restriction_mask(out.map, out.restriction);
    out.raw_saliency = [this](const cv::Mat& bgr, cv::Mat& raw) {
      stages::compute_opencv_raw_saliency(bgr, params_, workspaces_.local(), raw);
    };
    out.restriction_of = [this](const cv::Mat& mask, cv::Mat& restriction) {
      stages::compute_restriction_mask(mask.size(), mask, params_.restriction_params(),
                                       workspaces_.local().mask_workspace, restriction);
    };
    out.max_expected_response = max_response_;
    out.variant = "opencv";
    frame.set(slots::kSaliency, std::move(out));
  }

 private:
  std::string name_;
  stages::OpenCvSpectralResidualParams params_;
  double max_response_ = 1.0;
  PerThread<stages::OpenCvSaliencyWorkspace> workspaces_;
};

void register_plugins(Registry& registry) {
  const SpectralResidualParams d;
  PluginSpec sr;
  sr.name = "spectral_residual_saliency";
  sr.description = "Spectral residual saliency per colour channel (Hou & Zhang 2007), floor-restricted.";
  sr.params = {
      ParamSpec::string("output", slots::kSaliency.name)
          .doc("slot of the map (another name lets a graph run several scales side by side)"),
      ParamSpec::enumeration("variant", stages::to_string(d.variant), {"reference", "paper", "phase_only"})
          .doc("reference: |Re| unscaled, not squared, channel mean; paper: sum of |d|^2; "
               "phase_only: PFT (no residual)"),
      ParamSpec::real("image_size_ratio", d.image_size_ratio).range(0.01, 1)
          .doc("downscale before the DFT (reference 0.25: 640x480 -> 160x120)"),
      ParamSpec::enumeration("downscale", stages::to_string(d.downscale), {"bilinear", "area"})
          .doc("bilinear (reference) or area: anti-aliased, fine texture and noise average out"),
      ParamSpec::integer("blur_iterations", d.blur_iterations).range(0, 100)
          .doc("3x3 Gaussian passes at the small size"),
      ParamSpec::real("blur_sigma", d.blur_sigma).range(0, 10).unit_of("px")
          .doc("sigma of the 3x3 Gaussian; 0 = OpenCV's fixed [1/4 1/2 1/4] taps (reference)"),
      ParamSpec::real("log_epsilon", d.log_epsilon).range(0, 1)
          .doc("log(A + eps) guard for zero amplitudes; 0 = none (reference; log 0 = -88, finite)"),
      ParamSpec::real("max_expected_response", 0.0).range(0, 1e15)
          .doc("M: the largest artificial-dirt response expected, in this variant's raw units; "
               "0 = the variant's measured default (reference 1500)"),
      ParamSpec::real("edge_padding", d.edge_padding).range(0, 0.5)
          .doc("mirror the small image by this fraction of its size before the DFT, so the jump "
               "between opposite edges is no saliency; 0 = none (reference)"),
  };
  add_mask_params(sr.params, d);
  sr.check = check_with(to_spectral_params);
  sr.contract = [](const Params& p) {
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye)};
    c.writes = {SlotUse::named<slots::SaliencyOutput>(p.get_string("output"))};
    return c;
  };
  sr.slots = sr.contract(Params::defaults(sr.params));
  sr.example =
      "- name: saliency\n"
      "  plugin: spectral_residual_saliency\n"
      "  params: {variant: reference, image_size_ratio: 0.25, blur_iterations: 3}\n";
  sr.create_node = [](const NodeContext& ctx) { return std::make_unique<SpectralResidualNode>(ctx); };
  registry.add(std::move(sr));

  const stages::OpenCvSpectralResidualParams o;
  PluginSpec cv;
  cv.name = "opencv_saliency";
  cv.description = "OpenCV contrib's StaticSaliencySpectralResidual (grey, 64x64), floor-restricted.";
  cv.params = {
      ParamSpec::integer("resized_width", o.resized_width).range(8, 4096).unit_of("px")
          .doc("OpenCV's working width"),
      ParamSpec::integer("resized_height", o.resized_height).range(8, 4096).unit_of("px")
          .doc("OpenCV's working height"),
      ParamSpec::real("max_expected_response", 1.0).range(1e-9, 1e15)
          .doc("M in OpenCV's units (its map is scaled to [0, 1] per image)"),
  };
  add_mask_params(cv.params, SpectralResidualParams{});
  cv.check = check_with(to_opencv_params);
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
