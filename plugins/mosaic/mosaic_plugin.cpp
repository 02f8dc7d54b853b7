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

class FloorMosaicNode : public Node {
 public:
  explicit FloorMosaicNode(const NodeContext& ctx) : run_(ctx.run), log_(ctx.log) {
    const Params& p = ctx.params;
    stages::FloorMosaicParams params;
    params.pixels_per_metre = p.get_double("pixels_per_metre");
    params.blend = parse_enum(p, "blend", stages::parse_mosaic_blend);
    params.max_extent_m = p.get_double("max_extent");
    every_ = p.get_int("every");
    require_valid(params.validate(), ctx.node_name);
    mosaic_ = std::make_shared<stages::FloorMosaic>(params);
  }
  void process(Frame& frame) override {
    if (frame.index % std::uint64_t(every_) != 0) return;
    const auto& view = frame.get(slots::kBirdseye);
    if (auto why = mosaic_->add(view.image, view.valid_mask, view.mapping); !why.empty())
      log_->debug("frame {} not in the mosaic: {}", frame.index, why);
  }
  void finish() override { run_.scene.set(slots::kFloorMosaic, std::shared_ptr<const stages::FloorMosaic>(mosaic_)); }

 private:
  RunContext& run_;
  std::shared_ptr<spdlog::logger> log_;
  std::shared_ptr<stages::FloorMosaic> mosaic_;
  std::int64_t every_ = 1;
};

void register_plugins(Registry& registry) {
  const stages::FloorMosaicParams d;
  PluginSpec spec;
  spec.name = "floor_mosaic";
  spec.stateful = true;
  spec.description = "Stitches bird's-eye views into a world-aligned picture of the floor.";
  spec.params = {
      ParamSpec::real("pixels_per_metre", d.pixels_per_metre).range(1, 1000).unit_of("px/m")
          .doc("mosaic resolution"),
      ParamSpec::enumeration("blend", stages::to_string(d.blend), {"latest", "average"})
          .doc("newest view wins, or the mean of all views"),
      ParamSpec::real("max_extent", d.max_extent_m).range(1, 1000).unit_of("m").doc("largest extent per axis"),
      ParamSpec::integer("every", 1).range(1, 1000).doc("add every n-th frame (cheaper on long runs)"),
  };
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
