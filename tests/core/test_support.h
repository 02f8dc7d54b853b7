// Helpers for engine tests: paths of the test plugin libraries and a builder of
// validated graphs without YAML (the YAML loader has tests of its own).
#pragma once

#include <dirtflow/graph.h>
#include <dirtflow/plugin_loader.h>

#include <filesystem>
#include <initializer_list>
#include <string>

namespace dirtflow::testing {

/// A test plugin library: the good one (test_nodes) or a broken one.
inline std::filesystem::path test_plugin(const std::string& name) {
  const std::filesystem::path dir(DIRTFLOW_TEST_PLUGIN_DIR);
  return (name == "test_nodes" ? dir : dir / "broken") / ("libdirtflow_" + name + ".so");
}

/// Builds a GraphConfig from (name, plugin, params, after) entries, resolving
/// specs from a registry and merging defaults, as the loader would.
class GraphBuilder {
 public:
  explicit GraphBuilder(const Registry& registry) : registry_(registry) { graph_.name = "test"; }

  GraphBuilder& source(const std::string& plugin,
                       std::initializer_list<std::pair<const char*, ParamValue>> params = {}) {
    graph_.source = make(kSourceNodeName, plugin, params, {});
    return *this;
  }
  GraphBuilder& node(const std::string& name, const std::string& plugin,
                     std::initializer_list<std::pair<const char*, ParamValue>> params,
                     std::vector<std::string> after) {
    graph_.nodes.push_back(make(name, plugin, params, std::move(after)));
    return *this;
  }
  GraphBuilder& threads(int n) {
    graph_.threads = n;
    return *this;
  }
  GraphBuilder& max_in_flight(int n) {
    graph_.max_in_flight = n;
    return *this;
  }
  GraphConfig build() const { return graph_; }

 private:
  NodeConfig make(const std::string& name, const std::string& plugin,
                  std::initializer_list<std::pair<const char*, ParamValue>> params,
                  std::vector<std::string> after) const {
    NodeConfig n;
    n.name = name;
    n.plugin = plugin;
    n.spec = registry_.find(plugin);
    if (!n.spec) throw std::runtime_error("test: unknown plugin " + plugin);
    n.params = Params::defaults(n.spec->params);
    for (const auto& [k, v] : params) n.params.set(k, v);
    n.after = std::move(after);
    n.slots = n.spec->contract_for(n.params);
    return n;
  }
  const Registry& registry_;
  GraphConfig graph_;
};

}  // namespace dirtflow::testing
