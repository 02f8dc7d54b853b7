// Runs one plugin's node on hand-made frames, without a graph file and without TBB (the way
// MediaPipe's CalculatorRunner and GStreamer's GstHarness test one element): the node is built
// from an inline YAML map of parameters, validated as a graph file's node would be
// (validate_node), and each frame given to process() comes back with what the node wrote.
//
//   NodeHarness h(loader.registry(), "dirt_threshold", "{dirt_threshold: 0.2}");
//   h.run().scene.set(...);       // run-scoped values the node reads when created
//   Frame frame;  frame.set(slots::kBirdseye, view);  ...
//   h.process(frame);             // frame.get(slots::kDetections)
//   h.finish();
#pragma once

#include <dirtflow/graph.h>
#include <dirtflow/log.h>
#include <dirtflow/plugin.h>

#include <yaml-cpp/yaml.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace dirtflow::testing {

class NodeHarness {
 public:
  /// Throws std::invalid_argument with every validation error of the parameters.
  NodeHarness(const Registry& registry, const std::string& plugin,
              const std::string& params_yaml = "{}") {
    config_.name = plugin;
    config_.plugin = plugin;
    config_.spec = registry.find(plugin);
    config_.is_sink = config_.spec && config_.spec->kind == PluginKind::kSink;
    if (!config_.spec) throw std::invalid_argument("no plugin '" + plugin + "'");
    if (config_.spec->kind == PluginKind::kSource)
      throw std::invalid_argument("plugin '" + plugin + "' is a source: NodeHarness runs nodes");
    config_.params = Params::defaults(config_.spec->params);
    const YAML::Node values = YAML::Load(params_yaml);
    if (!values.IsMap()) throw std::invalid_argument("parameters must be a YAML map");
    for (const auto& kv : values) {
      const std::string name = kv.first.as<std::string>();
      const ParamSpec* spec = find_param(config_.spec->params, name);
      if (!spec)
        throw std::invalid_argument("plugin '" + plugin + "' has no parameter '" + name + "'");
      config_.params.set(name, parse_param_value(*spec, YAML::Dump(kv.second)));
    }
    std::string errors;
    for (const Diagnostic& d : validate_node(config_)) errors += d.message + "\n";
    if (!errors.empty()) throw std::invalid_argument(errors);
  }

  /// The node's run: set the run-scoped values it reads (scene, T_d...) before the first
  /// process(); read what its finish() published afterwards.
  RunContext& run() { return run_; }
  const Params& params() const { return config_.params; }
  /// What the node declared for these parameters (the slots it reads and writes).
  const SlotContract& contract() const { return config_.slots; }

  /// The node, created on first use (a factory that throws fails the caller's test).
  Node& node() {
    if (!node_) {
      NodeContext ctx{config_.name, config_.params, node_logger(config_.name), run_};
      node_ = config_.spec->create_node(ctx);
    }
    return *node_;
  }

  /// Runs the node on `frame` as the engine would on a frame no node skipped: an exception
  /// propagates (the engine would mark the frame failed).
  Frame& process(Frame& frame) {
    node().process(frame);
    return frame;
  }
  void finish() { node().finish(); }

 private:
  NodeConfig config_;
  RunContext run_;
  std::unique_ptr<Node> node_;
};

}  // namespace dirtflow::testing
