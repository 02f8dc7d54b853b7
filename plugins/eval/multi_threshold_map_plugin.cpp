// Plugin `multi_threshold_map`: the dirt threshold and the dirt map of a graph for a whole
// list of dirt thresholds T_d in one pass (stateful). Per frame: line band painted out once,
// then for every T_d: blobs (stages/threshold), world detections, DirtMap::add_frame
// (stages/dirt_map). The saliency upstream is computed once per frame. `dirtflow eval` puts
// this node in place of a graph's dirt_threshold and dirt_map nodes; it can also be used in a
// graph by hand:
//
//   - name: maps
//     plugin: multi_threshold_map
//     after: [normalise, lines]
//     params: {dirt_thresholds: [0.1, 0.15, 0.2], min_area_px: 4, footprint: filled}
#include <dirtflow/plugin.h>

#include <spdlog/spdlog.h>

#include "common/dirt_blob_params.h"
#include "common/dirt_map_params.h"
#include "common/plugin_support.h"
#include "common/slots.h"
#include "multi_threshold_map.h"
#include "segmentation/ground_segmentation.h"
#include "threshold/dirt_blobs.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::plugins {
namespace {

using stages::DirtMapParams;

// A node's parameters: the maps', the threshold's, and where the grid comes from.
struct MultiThresholdMapParams : DirtMapParams {
  std::vector<double> dirt_thresholds{0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50};
  stages::DirtThresholdParams threshold;
  bool remove_lines = true;
  std::vector<double> grid_origin{0.0, 0.0};
  std::vector<std::int64_t> grid_size{0, 0};
  std::vector<double> fallback_grid_origin{0.0, 0.0};
  std::vector<std::int64_t> fallback_grid_size{0, 0};
};

const ParamTable<MultiThresholdMapParams>& param_table() {
  static const auto table = [] {
    using S = MultiThresholdMapParams;
    ParamTable<S> t;
    t.reals("dirt_thresholds", &S::dirt_thresholds)
        .range(0, 1)
        .doc("the T_d to map, each into its own dirt map");
    t.include(&S::threshold, [] {
      ParamTable<stages::DirtThresholdParams> blobs;
      add_dirt_blob_params(blobs);
      return blobs;
    }());
    t.boolean("remove_lines", &S::remove_lines)
        .doc("zero the Hough line mask (slot line_mask) first");
    t.reals("grid_origin", &S::grid_origin)
        .size(2)
        .unit_of("m")
        .doc("world x, y of cell (0, 0)'s corner, with grid_size");
    t.integers("grid_size", &S::grid_size)
        .size(2)
        .range(0, 100000)
        .doc(
            "[cols, rows] of a fixed grid; [0, 0] = the scene's grid, else the fallback, else "
            "grow");
    t.reals("fallback_grid_origin", &S::fallback_grid_origin)
        .size(2)
        .unit_of("m")
        .doc("grid corner when the scene names no grid (the 2012 index's offset - 5 m)");
    t.integers("fallback_grid_size", &S::fallback_grid_size)
        .size(2)
        .range(0, 100000)
        .doc("[cols, rows] when the scene names no grid; [0, 0] = grow");
    t.real("dirty_ratio", &S::dirty_ratio)
        .range(0, 1)
        .doc("T_c of the maps (the evaluation sweeps 1 ... 100 % anyway)");
    add_dirt_map_common_params(t);
    return t;
  }();
  return table;
}

class MultiThresholdMapNode : public Node {
 public:
  explicit MultiThresholdMapNode(const NodeContext& ctx)
      : name_(ctx.node_name), run_(ctx.run), log_(ctx.log) {
    const MultiThresholdMapParams p = param_table().read(ctx.params);
    result_ = std::make_shared<MultiThresholdMaps>();
    result_->dirt_thresholds = p.dirt_thresholds;
    threshold_ = p.threshold;
    remove_lines_ = p.remove_lines;
    require_valid(threshold_.validate(), name_);

    DirtMapParams params = p;
    auto fixed_grid = [&](const std::vector<double>& o,
                          const std::vector<std::int64_t>& s) -> std::optional<stages::GridSpec> {
      if (s[0] <= 0 || s[1] <= 0) return std::nullopt;
      return stages::GridSpec{Eigen::Vector2d(o[0], o[1]), int(s[0]), int(s[1]), params.cell};
    };
    // Grid: a fixed one; else the scene's own (scene.yaml, the generator); else the fallback
    // (the 2012 index's 10 m x 10 m around the scene offset); else grow from empty.
    if (auto g = fixed_grid(p.grid_origin, p.grid_size)) {
      params.grid = *g;
    } else if (const auto* scene = run_.scene.find(slots::kScene); scene && scene->info.grid) {
      params.grid = *scene->info.grid;
      params.cell = scene->info.grid->cell;
    } else if (auto f = fixed_grid(p.fallback_grid_origin, p.fallback_grid_size)) {
      params.grid = *f;
    }
    require_valid(params.validate(), name_);
    for (double td : result_->dirt_thresholds) {
      (void)td;
      maps_.push_back(std::make_shared<stages::DirtMap>(params));
    }
    reference_rule_ = params.observations == stages::ObservationRule::floor_inliers;
  }

  void process(Frame& frame) override {
    ++result_->frames_seen;
    const auto& view = frame.get(slots::kBirdseye);
    cv::Mat saliency = frame.get(slots::kDirtSaliency);
    if (remove_lines_) {
      saliency = saliency.clone();  // the slot's map stays as it was for others
      saliency.setTo(0.0f, frame.get(slots::kLineMask));
    }
    const stages::FloorSegmentation* floor = reference_rule_ ? &frame.get(slots::kFloor) : nullptr;
    for (std::size_t i = 0; i < maps_.size(); ++i) {
      stages::DirtThresholdParams tp = threshold_;
      tp.dirt_threshold = result_->dirt_thresholds[i];
      const auto blobs =
          stages::find_dirt_blobs(saliency, view.valid_mask, tp, workspace_, view.image);
      const auto detections = stages::to_world(blobs, view.mapping);
      const auto update = floor ? maps_[i]->add_frame(detections, view.mapping, view.valid_mask,
                                                      frame.cloud.points, floor->floor_mask)
                                : maps_[i]->add_frame(detections, view.mapping, view.valid_mask);
      if (!update.ok) {
        // Same view for every T_d: the first map refusing the frame means all do.
        if (result_->skip_reasons.size() < 5)
          result_->skip_reasons.push_back("frame " + std::to_string(frame.index) + ": " +
                                          update.reason);
        return frame.skip(name_, update.reason);
      }
    }
    ++result_->frames_mapped;
  }

  void finish() override {
    for (const auto& m : maps_) result_->maps.push_back(m);
    log_->info("{} of {} frames mapped for {} dirt thresholds", result_->frames_mapped,
               result_->frames_seen, maps_.size());
    run_.scene.set(kMultiThresholdMaps, std::shared_ptr<const MultiThresholdMaps>(result_));
  }

 private:
  std::string name_;
  RunContext& run_;
  std::shared_ptr<spdlog::logger> log_;
  std::shared_ptr<MultiThresholdMaps> result_;
  std::vector<std::shared_ptr<stages::DirtMap>> maps_;
  stages::DirtThresholdParams threshold_;
  stages::DirtThresholdWorkspace workspace_;  // serial node: one is enough
  bool remove_lines_ = true;
  bool reference_rule_ = false;
};

}  // namespace

void register_multi_threshold_map(Registry& registry) {
  PluginSpec spec;
  spec.name = "multi_threshold_map";
  spec.kind = PluginKind::kStage;
  spec.stateful = true;
  spec.description =
      "Dirt threshold + dirt map for a list of T_d in one pass (what `dirtflow eval` runs).";
  spec.params = param_table().schema();
  spec.check = [](const Params& p) -> std::string {
    if (param_table().read(p).dirt_thresholds.empty()) return "dirt_thresholds is empty";
    return {};
  };
  spec.contract = [](const Params& p) {
    const MultiThresholdMapParams n = param_table().read(p);
    SlotContract c;
    c.reads = {SlotUse::of(slots::kBirdseye), SlotUse::of(slots::kDirtSaliency)};
    if (n.remove_lines) c.reads.push_back(SlotUse::of(slots::kLineMask));
    if (n.observations == stages::ObservationRule::floor_inliers)
      c.reads.push_back(SlotUse::of(slots::kFloor));
    c.scene_reads = {SlotUse::of(slots::kScene)};  // its grid, when grid_size is [0, 0]
    c.finish_provides = {SlotUse::of(kMultiThresholdMaps)};
    return c;
  };
  spec.example =
      "- name: maps\n"
      "  plugin: multi_threshold_map\n"
      "  after: [normalise, lines]\n"
      "  params: {dirt_thresholds: [0.1, 0.15, 0.2], min_area_px: 4, footprint: filled}\n";
  spec.create_node = [](const NodeContext& ctx) {
    return std::make_unique<MultiThresholdMapNode>(ctx);
  };
  registry.add(std::move(spec));
}

namespace {
void register_plugins(Registry& registry) {
  register_multi_threshold_map(registry);
  register_eval_command(registry);
}
}  // namespace

}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("eval", "Evaluation: many dirt thresholds in one pass, and `dirtflow eval`",
                dirtflow::plugins::register_plugins)
