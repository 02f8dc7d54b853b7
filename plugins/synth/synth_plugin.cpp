// Plugin `synthetic_scene`: a source that renders a robot camera driving over a
// dirty floor, frame by frame in memory, with exact ground truth published to
// the run's scene. Every SynthParams field is a parameter (`dirtflow describe
// synthetic_scene`). Adapter over stages/synth.
#include <dirtflow/plugin.h>

#include <spdlog/spdlog.h>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "synth/synthetic_scene.h"
#include "synth_params_schema.h"

namespace dirtflow::plugins {
namespace {

class SyntheticSource : public Source {
 public:
  explicit SyntheticSource(const NodeContext& ctx) : scene_(synth_params_from(ctx.params)) {
    slots::Scene scene;
    scene.info.name = scene_.scene_name();
    scene.info.floor = scene_.floor_name();
    scene.info.dirt = scene_.dirt_group();
    scene.info.grid = scene_.grid();
    scene.labels = scene_.labels();
    scene.has_labels = true;
    ctx.run.scene.set(slots::kScene, std::move(scene));
    ctx.log->info("scene {}: {} frames, {} dirt items", scene_.scene_name(), scene_.frame_count(),
                  scene_.labels().size());
  }

  bool next(Frame& frame) override {
    if (next_ >= scene_.frame_count()) return false;
    stages::SyntheticFrame rendered;
    scene_.render(next_++, rendered, workspace_);
    frame.timestamp = rendered.timestamp;
    frame.world_from_camera = rendered.world_from_camera;
    frame.cloud = std::move(rendered.cloud);
    frame.intrinsics = scene_.intrinsics();
    return true;
  }
  std::optional<std::size_t> size_hint() const override {
    return std::size_t(scene_.frame_count());
  }

 private:
  stages::SyntheticScene scene_;
  stages::SynthWorkspace workspace_;
  int next_ = 0;
};

void register_plugins(Registry& registry) {
  PluginSpec spec;
  spec.name = "synthetic_scene";
  spec.kind = PluginKind::kSource;
  spec.description =
      "Renders a Kinect-like camera on a robot driving over a dirty floor, with exact ground truth.";
  spec.params = synth_param_schema();
  spec.check = [](const Params& p) {
    try {
      synth_params_from(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  spec.example =
      "source:\n"
      "  plugin: synthetic_scene\n"
      "  params: {floor: kitchen, dirt: paper2, seed: 7, frame_count: 150}\n";
  spec.slots.scene_provides = {SlotUse::of(slots::kScene)};
  spec.create_source = [](const NodeContext& ctx) {
    return std::make_unique<SyntheticSource>(ctx);
  };
  registry.add(std::move(spec));

  register_synth_command(registry);
}

}  // namespace
}  // namespace dirtflow::plugins

DIRTFLOW_PLUGIN("synth", "Synthetic dirty-floor scenes", dirtflow::plugins::register_plugins)
