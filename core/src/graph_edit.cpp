// GraphEdit: every rewrite of a loaded graph, checked per edit and then as a whole
// (validate_graph). See graph_edit.h.
#include <dirtflow/graph_edit.h>

#include <algorithm>
#include <system_error>
#include <utility>

#include "graph_internal.h"

namespace dirtflow {

namespace fs = std::filesystem;
using namespace graph_internal;

namespace {

std::vector<std::string> node_names(const GraphConfig& graph) {
  std::vector<std::string> names{kSourceNodeName};
  for (const auto& n : graph.nodes) names.push_back(n.name);
  return names;
}

std::vector<std::string> param_names(const PluginSpec& spec) {
  std::vector<std::string> names;
  for (const auto& p : spec.params) names.push_back(p.name);
  return names;
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

GraphEdit::GraphEdit(GraphConfig graph, const Registry& registry)
    : graph_(std::move(graph)), registry_(registry) {}

const NodeConfig* GraphEdit::find_node(const std::string& name) const {
  if (name == kSourceNodeName) return &graph_.source;
  for (const auto& n : graph_.nodes)
    if (n.name == name) return &n;
  return nullptr;
}

NodeConfig* GraphEdit::node_named(const std::string& name) {
  return const_cast<NodeConfig*>(std::as_const(*this).find_node(name));
}

std::vector<std::string> GraphEdit::nodes_of_plugin(const std::string& plugin) const {
  std::vector<std::string> names;
  for (const auto& n : graph_.nodes)
    if (n.plugin == plugin) names.push_back(n.name);
  return names;
}

const NodeConfig& GraphEdit::only_node_of_plugin(const std::string& plugin) const {
  const std::vector<std::string> names = nodes_of_plugin(plugin);
  const SourceLocation where{graph_.file.string(), 0, 0};
  if (names.empty())
    throw ConfigError({{where, "graph " + graph_.name + " has no " + plugin + " node"}});
  if (names.size() > 1)
    throw ConfigError(
        {{where, "graph " + graph_.name + " has " + std::to_string(names.size()) + " " + plugin +
                     " nodes (" + join(names) + "); this needs exactly one"}});
  return *find_node(names.front());
}

void GraphEdit::set_checked(NodeConfig& node, const ParamSpec& spec, ParamValue value,
                            const SourceLocation& where) {
  if (std::string why = spec.check(value); !why.empty()) {
    errors_.push_back({where, label_of(node) + ": parameter '" + spec.name + "': " + why});
    return;
  }
  node.params.set(spec.name, std::move(value));
}

void GraphEdit::set_param(const std::string& node, const std::string& param,
                          const std::string& yaml_text, const SourceLocation& where) {
  NodeConfig* n = node_named(node);
  if (!n) {
    const auto names = node_names(graph_);
    errors_.push_back({where, "unknown node '" + node + "'" + suggestion(node, names) +
                                  "; nodes: " + join(names)});
    return;
  }
  const ParamSpec* spec = n->spec ? find_param(n->spec->params, param) : nullptr;
  if (!spec) {
    errors_.push_back({where, n->spec
                                  ? unknown_param_message(label_of(*n), *n->spec, param)
                                  : label_of(*n) + ": plugin '" + n->plugin + "' is not loaded"});
    return;
  }
  try {
    n->params.set(spec->name, parse_param_value(*spec, yaml_text));
  } catch (const std::invalid_argument& e) {
    errors_.push_back({where, label_of(*n) + ": " + e.what()});
  }
}

void GraphEdit::apply(const ParamOverride& override) {
  set_param(override.node, override.param, override.value, {"--set '" + override.text + "'", 0, 0});
}

void GraphEdit::set_value(const std::string& node, const std::string& param, ParamValue value,
                          const std::optional<SourceLocation>& where) {
  NodeConfig* n = node_named(node);
  if (!n) {
    errors_.push_back({where.value_or(SourceLocation{graph_.file.string(), 0, 0}),
                       "unknown node '" + node + "'; nodes: " + join(node_names(graph_))});
    return;
  }
  const ParamSpec* spec = n->spec ? find_param(n->spec->params, param) : nullptr;
  if (!spec) {
    errors_.push_back({where.value_or(n->where),
                       n->spec ? unknown_param_message(label_of(*n), *n->spec, param)
                               : label_of(*n) + ": plugin '" + n->plugin + "' is not loaded"});
    return;
  }
  set_checked(*n, *spec, std::move(value), where.value_or(n->where));
}

void GraphEdit::use_source(const std::string& plugin, const SourceLocation& where) {
  const PluginSpec* spec = registry_.find(plugin);
  if (!spec || spec->kind != PluginKind::kSource) {
    errors_.push_back(
        {where, spec ? "plugin '" + plugin + "' is a " + to_string(spec->kind) + ", not a source"
                     : "source plugin '" + plugin + "' is not loaded"});
    return;
  }
  if (graph_.source.plugin == spec->name) return;
  graph_.source.plugin = spec->name;
  graph_.source.spec = spec;
  graph_.source.params = Params::defaults(spec->params);
}

void GraphEdit::replace_source_for_input(const fs::path& input,
                                         const std::vector<ParamOverride>& overrides) {
  const SourceLocation where{"--input '" + input.string() + "'", 0, 0};
  std::vector<std::string> sources;
  const PluginSpec* chosen = nullptr;
  for (const PluginSpec* spec : registry_.all()) {
    if (spec->kind != PluginKind::kSource) continue;
    sources.push_back(spec->name);
    if (chosen || !spec->accepts_input) continue;
    try {
      if (spec->accepts_input(input)) chosen = spec;
    } catch (const std::exception&) {
      // A source that cannot even inspect the path does not read it.
    }
  }
  if (!chosen) {
    // What the path is, so that a typo or a folder of the wrong kind is told from a missing plugin.
    std::error_code ec;
    const fs::file_status status = fs::status(input, ec);
    std::string what;
    if (!fs::exists(status))
      what = " (it does not exist)";
    else if (fs::is_directory(status))
      what = " (a folder without rgb.txt, so no sequence folder)";
    errors_.push_back({where, "no source plugin reads '" + input.string() + "'" + what +
                                  "; sources: " +
                                  (sources.empty() ? std::string("none loaded") : join(sources))});
    return;
  }
  const ParamSpec* input_spec = find_param(chosen->params, chosen->input_param);
  if (!input_spec ||
      (input_spec->type != ParamType::kString && input_spec->type != ParamType::kEnum)) {
    errors_.push_back({where, "source plugin '" + chosen->name + "' accepts '" + input.string() +
                                  "' but declares no string parameter '" + chosen->input_param +
                                  "'"});
    return;
  }

  NodeConfig source;
  source.name = kSourceNodeName;
  source.plugin = chosen->name;
  source.spec = chosen;
  // The same plugin keeps the graph's settings; another starts from its defaults. Either
  // way the `--set source.*` overrides go on top.
  source.params = graph_.source.plugin == chosen->name ? graph_.source.params
                                                       : Params::defaults(chosen->params);
  source.where = where;
  std::vector<Diagnostic> errors;
  // The command line's `--set source.*` are meant for whatever reads the input, so they
  // follow it (or fail) whichever plugin that is.
  const std::vector<std::string> names = param_names(*chosen);
  for (const auto& o : overrides) {
    if (o.node != kSourceNodeName || o.param == chosen->input_param) continue;
    const SourceLocation at{"--set '" + o.text + "'", 0, 0};
    const ParamSpec* spec = find_param(chosen->params, o.param);
    if (!spec) {
      const std::string near = did_you_mean(o.param, names);
      errors.push_back({at, "source plugin '" + chosen->name + "' (chosen for --input '" +
                                input.string() + "') has no parameter '" + o.param + "'" +
                                (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                                "; parameters: " + (names.empty() ? "none" : join(names))});
      continue;
    }
    try {
      source.params.set(spec->name, parse_param_value(*spec, o.value));
    } catch (const std::invalid_argument& e) {
      errors.push_back({at, "source '" + chosen->name + "': " + e.what()});
    }
  }
  source.params.set(chosen->input_param, input.string());
  if (std::string why = input_spec->check(source.params.at(chosen->input_param)); !why.empty())
    errors.push_back(
        {where, "source '" + chosen->name + "': parameter '" + chosen->input_param + "': " + why});
  errors_.insert(errors_.end(), errors.begin(), errors.end());
  if (!errors.empty()) return;
  // The rest (the plugin's own rules, such as a bag without a cloud topic; the slots it writes;
  // the run-scoped values it publishes) is judged with the whole graph, by finish().
  graph_.source = std::move(source);
  input_where_ = where.file;
  input_note_ = " (with source '" + chosen->name + "' chosen for --input)";
}

NodeConfig GraphEdit::new_node(const std::string& name, const std::string& plugin) const {
  const PluginSpec* spec = registry_.find(plugin);
  const SourceLocation where{graph_.file.string(), 0, 0};
  if (!spec)
    throw ConfigError({{where, "graph " + graph_.name + ": plugin '" + plugin +
                                   "' is not loaded; available: " + join(registry_.names())}});
  if (spec->kind == PluginKind::kSource)
    throw ConfigError(
        {{where, "graph " + graph_.name + ": plugin '" + plugin + "' is a source, not a node"}});
  NodeConfig node;
  node.name = name;
  node.plugin = spec->name;
  node.spec = spec;
  node.params = Params::defaults(spec->params);
  node.is_sink = spec->kind == PluginKind::kSink;
  return node;
}

void GraphEdit::replace_nodes(const std::vector<std::string>& names, NodeConfig node) {
  if (names.empty()) return;
  std::vector<std::string> removed = names;
  std::vector<NodeConfig> kept;
  bool placed = false;
  for (auto& n : graph_.nodes) {
    if (n.name == names.front()) {
      kept.push_back(node);  // still topological: it takes the place of the first it replaces
      placed = true;
      continue;
    }
    const bool downstream = std::any_of(n.after.begin(), n.after.end(),
                                        [&](const std::string& a) { return contains(removed, a); });
    if (contains(names, n.name) || downstream) {
      removed.push_back(n.name);
      continue;
    }
    kept.push_back(std::move(n));
  }
  if (!placed) {
    errors_.push_back({{graph_.file.string(), 0, 0},
                       "graph " + graph_.name + " has no node '" + names.front() + "' to replace"});
    return;
  }
  graph_.nodes = std::move(kept);
}

void GraphEdit::remove_sinks() {
  std::vector<std::string> removed;
  std::vector<NodeConfig> kept;
  for (auto& n : graph_.nodes) {
    const bool downstream = std::any_of(n.after.begin(), n.after.end(),
                                        [&](const std::string& a) { return contains(removed, a); });
    if (n.is_sink || downstream) {
      removed.push_back(n.name);
      continue;
    }
    kept.push_back(std::move(n));
  }
  graph_.nodes = std::move(kept);
}

GraphConfig GraphEdit::finish() {
  // Edits that failed on their own leave nothing coherent to validate as a whole.
  if (!errors_.empty()) throw ConfigError(errors_);
  try {
    validate_graph(graph_, registry_);
  } catch (const ConfigError& e) {
    std::vector<Diagnostic> errors;
    for (Diagnostic d : e.diagnostics()) {
      // About another node than an --input's source: say which source made it so.
      if (!input_where_.empty() && d.where.file != input_where_) d.message += input_note_;
      errors.push_back(std::move(d));
    }
    throw ConfigError(std::move(errors));
  }
  return graph_;
}

void replace_source_for_input(GraphConfig& graph, const Registry& registry, const fs::path& input,
                              const std::vector<ParamOverride>& overrides) {
  GraphEdit edit(graph, registry);
  edit.replace_source_for_input(input, overrides);
  graph = edit.finish();
}

}  // namespace dirtflow
