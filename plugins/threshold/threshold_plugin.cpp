// Plugin `dirt_threshold`: thresholds the normalised dirt saliency (optionally
// without the Hough line band) into blobs, and maps them to world detections.
// Publishes its T_d into the run (slots::kDirtThreshold) for the writers that name or scale
// their outputs with it. Adapter over stages/threshold.
#include <dirtflow/plugin.h>

#include "common/dirt_blob_params.h"
#include "common/plugin_support.h"
#include "common/slots.h"
#include "threshold/dirt_blobs.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

// A node's parameters: the stage's, plus whether the line band is painted out first.
struct DirtThresholdNodeParams : stages::DirtThresholdParams {
  bool remove_lines = true;
};

const ParamTable<DirtThresholdNodeParams>& param_table() {
  static const auto table = [] {
    using S = DirtThresholdNodeParams;
    ParamTable<S> t;
    t.real("dirt_threshold", &S::dirt_threshold)
        .range(0, 1)
        .doc("T_d: normalised saliency above it is dirt (paper 0.15)");
    add_dirt_blob_params(t);
    t.boolean("remove_lines", &S::remove_lines)
        .doc("zero the Hough line mask (slot line_mask) first");
    return t;
  }();
  return table;
}

class DirtThresholdNode : public Node {
 public:
  explicit DirtThresholdNode(const NodeContext& ctx)
      : name_(ctx.node_name), params_(param_table().read(ctx.params)) {
    require_valid(params_.validate(), name_);
    // T_d is declared here only; the writers downstream take it from the run.
    ctx.run.scene.set(slots::kDirtThreshold, params_.dirt_threshold);
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    cv::Mat saliency = frame.get(slots::kDirtSaliency);
    if (params_.remove_lines) {
      // Paint the lines out of a copy: the slot's map stays as it was for others.
      saliency = saliency.clone();
      saliency.setTo(0.0f, frame.get(slots::kLineMask));
    }
    auto blobs = stages::find_dirt_blobs(saliency, view.valid_mask, params_, workspaces_.local(),
                                         view.image);
    frame.set(slots::kDetections, stages::to_world(blobs, view.mapping));
    frame.set(slots::kDirtBlobs, std::move(blobs));
  }

 private:
  std::string name_;
  DirtThresholdNodeParams params_;
  PerThread<stages::DirtThresholdWorkspace> workspaces_;
};

void register_plugins(Registry& registry) {
  PluginSpec spec;
  spec.name = "dirt_threshold";
  spec.description =
      "Dirt blobs where the normalised saliency exceeds T_d, as world rectangles with scores.";
  spec.params = param_table().schema();
  spec.check = check_with([](const Params& p) { return param_table().read(p); });
  spec.contract = [](const Params& p) {
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye), SlotUse::of(slots::kDirtSaliency)};
    if (param_table().read(p).remove_lines) c.reads.push_back(SlotUse::of(slots::kLineMask));
    c.writes = {SlotUse::of(slots::kDirtBlobs), SlotUse::of(slots::kDetections)};
    c.scene_provides = {SlotUse::of(slots::kDirtThreshold)};
    return c;
  };
  spec.example =
      "- name: threshold\n"
      "  plugin: dirt_threshold\n"
      "  after: [normalise, lines]\n"
      "  params: {dirt_threshold: 0.15, min_area_px: 4, remove_lines: true}\n";
  spec.create_node = [](const NodeContext& ctx) {
    return std::make_unique<DirtThresholdNode>(ctx);
  };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("threshold", "Dirt threshold and blobs", dirtflow::plugins::register_plugins)
