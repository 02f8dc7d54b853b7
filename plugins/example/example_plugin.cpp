// The README's plugin example, built with the project: a node that skips frames
// too dark to see dirt in. Copy this folder to start a plugin of your own.
#include <dirtflow/param_table.h>
#include <dirtflow/plugin.h>

#include <opencv2/core.hpp>

namespace {

// The node's parameters, each declared once in param_table() below.
struct ExposureParams {
  double min_mean = 20.0;  // green channel, 0..255
};

const dirtflow::ParamTable<ExposureParams>& param_table() {
  static const auto table = [] {
    dirtflow::ParamTable<ExposureParams> t;
    t.real("min_mean", &ExposureParams::min_mean).range(0, 255).doc("smallest mean green value");
    return t;
  }();
  return table;
}

class ExposureCheck : public dirtflow::Node {
 public:
  explicit ExposureCheck(const dirtflow::NodeContext& ctx)
      : name_(ctx.node_name), params_(param_table().read(ctx.params)) {}

  // Called for every frame that no upstream node skipped; may run on several
  // threads at once (this node keeps no per-frame state).
  void process(dirtflow::Frame& frame) override {
    const double mean = cv::mean(frame.cloud.colour)[1];  // green channel, 0..255
    if (mean < params_.min_mean) frame.skip(name_, "too dark: mean " + std::to_string(mean));
  }

 private:
  std::string name_;
  ExposureParams params_;
};

void register_plugins(dirtflow::Registry& registry) {
  dirtflow::PluginSpec spec;
  spec.name = "exposure_check";
  spec.description = "Skips frames whose colour image is too dark to find dirt in.";
  spec.params = param_table().schema();
  spec.example = "- name: exposure\n  plugin: exposure_check\n  params: {min_mean: 20}\n";
  spec.create_node = [](const dirtflow::NodeContext& ctx) {
    return std::make_unique<ExposureCheck>(ctx);
  };
  registry.add(std::move(spec));
}

}  // namespace

DIRTFLOW_PLUGIN("example", "The README's example plugin", register_plugins)
