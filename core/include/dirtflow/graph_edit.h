// Changing a graph after it was loaded: the one way the command line (`--input`, an input list's
// entries), `dirtflow eval` (its variants, its scenes) and tools rewrite a GraphConfig.
//
// A GraphEdit holds a copy of a validated graph. Each edit checks what it can at once (the node
// exists, the plugin has the parameter, the value has its type and range) and records what is
// wrong at the edit's own position (`--set '<text>'`, `--input '<path>'`, a scene's name);
// nothing is half applied. finish() then runs validate_graph() on the result: every node's own
// `check`, the slots along the wiring, the run-scoped values and the output files, as a graph
// file gets them. A graph leaves a GraphEdit valid or not at all: finish() throws ConfigError
// with every problem, each naming its node and parameter.
//
//   GraphEdit edit(graph, registry);
//   edit.replace_source_for_input("run1.bag", overrides);            // --input, --set source.*
//   edit.set_param("saliency", "blur_iterations", "3", {"--sweep 'saliency...'", 0, 0});
//   GraphConfig changed = edit.finish();                              // or ConfigError
#pragma once

#include <dirtflow/graph.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace dirtflow {

class GraphEdit {
 public:
  /// `registry` resolves plugins named by the edits and must outlive the GraphEdit.
  GraphEdit(GraphConfig graph, const Registry& registry);

  /// The graph as edited so far (not validated yet).
  const GraphConfig& graph() const { return graph_; }

  /// The node called `name` ("source" for the source), or nullptr.
  const NodeConfig* find_node(const std::string& name) const;
  /// The names of the nodes (the source excluded) whose plugin is `plugin`, in graph order.
  std::vector<std::string> nodes_of_plugin(const std::string& plugin) const;
  /// The one node of plugin `plugin`; throws ConfigError (at the graph file) when the graph has
  /// none or several: an edit meant for "the" threshold node must not pick one by chance.
  const NodeConfig& only_node_of_plugin(const std::string& plugin) const;

  /// Sets `node.param` from YAML text ("0.5", "[1, 2]", "office"), read and range-checked like a
  /// value in a graph file. An unknown node or parameter, or a refused value, is an error at
  /// `where`.
  void set_param(const std::string& node, const std::string& param, const std::string& yaml_text,
                 const SourceLocation& where);
  /// A `--set node.param=value` argument: set_param() located at `--set '<text>'`.
  void apply(const ParamOverride& override);
  /// Sets a value the program computed or read from elsewhere (not text in a graph file),
  /// type- and range-checked against the plugin's schema. A refused value is an error at
  /// `where` when given (where the value came from: a ROS private parameter), else at the node.
  void set_value(const std::string& node, const std::string& param, ParamValue value,
                 const std::optional<SourceLocation>& where = std::nullopt);

  /// Makes `plugin` the source. The same plugin keeps the graph's parameters; another starts
  /// from its defaults. An unknown plugin, or one that is not a source, is an error at `where`.
  void use_source(const std::string& plugin, const SourceLocation& where);
  /// Replaces the source for the command line's `--input`: the first source plugin that
  /// accepts `input` reads it, its input parameter set to the path (the same plugin keeps the
  /// graph's parameters, another starts from its defaults). Then the `source.*` entries of
  /// `overrides` go on top: one the chosen plugin does not have is an error at `--set '<text>'`,
  /// never silently dropped. No reader for the path is an error at `--input '<path>'`; so is
  /// what the chosen plugin's own `check` refuses. finish() adds to an error about another
  /// node which source was chosen.
  void replace_source_for_input(const std::filesystem::path& input,
                                const std::vector<ParamOverride>& overrides = {});

  /// A node of plugin `plugin` called `name` with the plugin's defaults, for replace_nodes().
  /// Throws ConfigError (at the graph file) when the plugin is not loaded or is a source.
  NodeConfig new_node(const std::string& name, const std::string& plugin) const;
  /// Puts `node` where the first of `names` is, and removes the named nodes and every node
  /// downstream of them (what consumed their output has nothing to read any more).
  void replace_nodes(const std::vector<std::string>& names, NodeConfig node);
  /// Removes every sink, and any node downstream of one.
  void remove_sinks();

  /// The edited graph, validated as a graph file is; throws ConfigError listing every problem
  /// of the edits, or (when the edits themselves were fine) of the validation.
  GraphConfig finish();

 private:
  NodeConfig* node_named(const std::string& name);
  void set_checked(NodeConfig& node, const ParamSpec& spec, ParamValue value,
                   const SourceLocation& where);

  GraphConfig graph_;
  const Registry& registry_;
  std::vector<Diagnostic> errors_;
  /// Set by replace_source_for_input: where its errors are, and the note for the others.
  std::string input_where_;
  std::string input_note_;
};

}  // namespace dirtflow
