// Plugin `floor_mosaic`: stitches the bird's-eye images into one picture of the
// floor in world coordinates (stateful), for the map picture a person looks at.
// Adapter over stages/mosaic.
#include <dirtflow/plugin.h>
#include <spdlog/spdlog.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "mosaic/floor_mosaic.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

// A node's parameters: the mosaic's, plus how often a frame is added.
struct FloorMosaicNodeParams : stages::FloorMosaicParams {
  std::int64_t every = 1;
};

const ParamTable<FloorMosaicNodeParams>& param_table() {
  static const auto table = [] {
    using S = FloorMosaicNodeParams;
    ParamTable<S> t;
    t.real("pixels_per_metre", &S::pixels_per_metre)
        .range(1, 1000)
        .unit_of("px/m")
        .doc("mosaic resolution");
    t.enumeration("blend", &S::blend, {"latest", "average"}, stages::parse_mosaic_blend)
        .doc("newest view wins, or the mean of all views");
    t.real("max_extent", &S::max_extent_m)
        .range(1, 1000)
        .unit_of("m")
        .doc("largest extent per axis");
    t.integer("every", &S::every).range(1, 1000).doc("add every n-th frame (cheaper on long runs)");
    return t;
  }();
  return table;
}

class FloorMosaicNode : public Node {
 public:
  explicit FloorMosaicNode(const NodeContext& ctx) : run_(ctx.run), log_(ctx.log) {
    const FloorMosaicNodeParams params = param_table().read(ctx.params);
    every_ = params.every;
    require_valid(params.validate(), ctx.node_name);
    mosaic_ = std::make_shared<stages::FloorMosaic>(params);
  }
  void process(Frame& frame) override {
    if (frame.index % std::uint64_t(every_) != 0) return;
    const auto& view = frame.get(slots::kBirdseye);
    if (auto why = mosaic_->add(view.image, view.valid_mask, view.mapping); !why.empty())
      log_->debug("frame {} not in the mosaic: {}", frame.index, why);
  }
  void finish() override {
    run_.scene.set(slots::kFloorMosaic, std::shared_ptr<const stages::FloorMosaic>(mosaic_));
  }

 private:
  RunContext& run_;
  std::shared_ptr<spdlog::logger> log_;
  std::shared_ptr<stages::FloorMosaic> mosaic_;
  std::int64_t every_ = 1;
};

void register_plugins(Registry& registry) {
  PluginSpec spec;
  spec.name = "floor_mosaic";
  spec.stateful = true;
  spec.description = "Stitches bird's-eye views into a world-aligned picture of the floor.";
  spec.params = param_table().schema();
  spec.slots.reads = {SlotUse::of(slots::kBirdseye)};
  spec.slots.finish_provides = {SlotUse::of(slots::kFloorMosaic)};
  spec.example =
      "- name: mosaic\n"
      "  plugin: floor_mosaic\n"
      "  after: [warp]\n"
      "  params: {pixels_per_metre: 100, blend: latest}\n";
  spec.create_node = [](const NodeContext& ctx) { return std::make_unique<FloorMosaicNode>(ctx); };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("mosaic", "Floor mosaic", dirtflow::plugins::register_plugins)
