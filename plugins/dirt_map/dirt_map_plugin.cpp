// Plugin `dirt_map`: accumulates each frame's detections and the floor it saw
// into a world grid of detection and observation counters (stateful: frames
// arrive in capture order). Publishes the map to the run's scene at the end for
// the writers (declared in its contract, so a writer without a map is refused before the run).
// Adapter over stages/dirt_map.
#include <dirtflow/plugin.h>

#include <spdlog/spdlog.h>

#include "common/dirt_map_params.h"
#include "common/plugin_support.h"
#include "common/slots.h"
#include "dirt_map/dirt_map.h"
#include "segmentation/ground_segmentation.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

using stages::DirtMapParams;

// A node's parameters: the map's, plus a fixed grid given by its corner and size.
struct DirtMapNodeParams : DirtMapParams {
  std::vector<double> grid_origin{0.0, 0.0};
  std::vector<std::int64_t> grid_size{0, 0};  // [0, 0] = the scene's grid, else grow
};

const ParamTable<DirtMapNodeParams>& param_table() {
  static const auto table = [] {
    using S = DirtMapNodeParams;
    ParamTable<S> t;
    add_dirt_map_common_params(t);
    t.reals("grid_origin", &S::grid_origin)
        .size(2)
        .unit_of("m")
        .doc("world x, y of cell (0, 0)'s corner, with grid_size");
    t.integers("grid_size", &S::grid_size)
        .size(2)
        .range(0, 100000)
        .doc("[cols, rows] of a fixed grid; [0, 0] = the scene's grid if it has one, else grow");
    t.real("dirty_ratio", &S::dirty_ratio)
        .range(0, 1)
        .doc("T_c: dirty when detections/observations >= it");
    t.integer("history_frames", &S::history_frames)
        .range(0, 64)
        .doc("sliding window per cell, so cleaned spots disappear; 0 = off");
    t.real("history_dirty_fraction", &S::history_dirty_fraction)
        .range(0, 1)
        .doc("with history: dirty when more than this fraction of the window saw dirt");
    return t;
  }();
  return table;
}

class DirtMapNode : public Node {
 public:
  explicit DirtMapNode(const NodeContext& ctx)
      : name_(ctx.node_name), run_(ctx.run), log_(ctx.log) {
    const DirtMapNodeParams node_params = param_table().read(ctx.params);
    DirtMapParams params = node_params;
    const auto& size = node_params.grid_size;
    if (size[0] > 0 && size[1] > 0) {
      const auto& origin = node_params.grid_origin;
      params.grid.origin = {origin[0], origin[1]};
      params.grid.cols = int(size[0]);
      params.grid.rows = int(size[1]);
      params.grid.cell = params.cell;
    } else if (const auto* scene = run_.scene.find(slots::kScene); scene && scene->info.grid) {
      // The scene's own grid (scene.yaml, the generator): comparable with its ground truth.
      params.grid = *scene->info.grid;
      params.cell = scene->info.grid->cell;
    }
    require_valid(params.validate(), name_);
    map_ = std::make_shared<stages::DirtMap>(params);
    reference_rule_ = params.observations == stages::ObservationRule::floor_inliers;
    if (auto* live = run_.scene.find(slots::kLiveDirtMap); live && *live) {
      std::lock_guard lock((*live)->mutex);
      if (!(*live)->map) {
        (*live)->map = map_;
        (*live)->node = name_;
        live_ = *live;
      }
    }
  }

  void process(Frame& frame) override {
    const auto& view = frame.get(slots::kBirdseye);
    const auto& detections = frame.get(slots::kDetections);
    std::unique_lock<std::mutex> live_lock;
    if (live_) live_lock = std::unique_lock(live_->mutex);
    stages::DirtMapUpdate update;
    if (reference_rule_) {
      const auto& floor = frame.get(slots::kFloor);
      update = map_->add_frame(detections, view.mapping, view.valid_mask, frame.cloud.points,
                               floor.floor_mask);
    } else {
      update = map_->add_frame(detections, view.mapping, view.valid_mask);
    }
    if (!update.ok) return frame.skip(name_, update.reason);
    if (!update.reason.empty()) log_->debug("frame {}: {}", frame.index, update.reason);
  }

  void finish() override {
    log_->info("{} frames mapped into {}x{} cells of {} m", map_->frames(), map_->grid().cols,
               map_->grid().rows, map_->grid().cell);
    run_.scene.set(slots::kDirtMap, std::shared_ptr<const stages::DirtMap>(map_));
  }

 private:
  std::string name_;
  RunContext& run_;
  std::shared_ptr<spdlog::logger> log_;
  std::shared_ptr<stages::DirtMap> map_;
  std::shared_ptr<slots::LiveDirtMap> live_;  // when a live publisher reads the map
  bool reference_rule_ = false;
};

void register_plugins(Registry& registry) {
  PluginSpec spec;
  spec.name = "dirt_map";
  spec.kind = PluginKind::kStage;
  spec.stateful = true;
  spec.description =
      "World grid of detection and observation counters; dirty where their ratio >= T_c.";
  spec.params = param_table().schema();
  spec.contract = [](const Params& p) {
    const DirtMapNodeParams n = param_table().read(p);
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye), SlotUse::of(slots::kDetections)};
    if (n.observations == stages::ObservationRule::floor_inliers)
      c.reads.push_back(SlotUse::of(slots::kFloor));
    // Without a grid of its own and without growing, the map is the scene's grid: the source
    // must publish a scene. A growing map only starts from the scene's grid when there is one
    // (a live source has none).
    const bool own_grid = n.grid_size[0] > 0 && n.grid_size[1] > 0;
    if (!own_grid && !n.grow_to_fit) c.scene_reads = {SlotUse::of(slots::kScene)};
    c.finish_provides = {SlotUse::of(slots::kDirtMap)};  // for the map writers
    return c;
  };
  spec.example =
      "- name: map\n"
      "  plugin: dirt_map\n"
      "  params: {cell: 0.05, footprint: filled, observations: visible_view, dirty_ratio: 0.25}\n";
  spec.create_node = [](const NodeContext& ctx) { return std::make_unique<DirtMapNode>(ctx); };
  registry.add(std::move(spec));
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("dirt_map", "Dirt mapping in a world grid", dirtflow::plugins::register_plugins)
