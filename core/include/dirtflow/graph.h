// YAML graph files: reading, validation and the validated graph description.
//
// A graph file:
//   name: ipa2013                 # optional, defaults to the file stem
//   description: ...              # optional
//   threads: 0                    # worker threads, 0 = all cores
//   max_in_flight: 4              # frames in the pipeline at once
//   plugin_path: [my/plugins]     # optional extra plugin folders (relative to the file)
//   source:  {plugin: synthetic_scene, params: {...}}
//   nodes:                        # processing nodes
//     - name: segment             # unique, snake_case
//       plugin: ground_ransac
//       after: [source]           # default: the previous node (the source for the first)
//       params: {...}
//   sinks:                        # like nodes; `after` defaults to every node without successor
//     - {name: map_writer, plugin: map_server_writer}
//
// Validation runs in passes and collects every error, each with its position
// (`file:line:col: error: message`, 1-based): YAML syntax; duplicate keys;
// unknown keys (with a did-you-mean); wrong types; values out of range; missing
// required values; unknown plugins (listing those available); `after` naming a
// node that does not exist; cycles; a slot read that no upstream node writes;
// two nodes that may run at the same time touching the same slot (write/write or
// write/read); slot type mismatches; a run-scoped value (SlotContract::scene_reads,
// finish_reads) that no upstream node publishes in time, or that two nodes publish; two nodes
// that write the same file or folder into the output folder (PluginSpec::output_files). Diagnostics
// come pass by pass; the slot pass runs only when the wiring is complete (every name, plugin and
// `after` resolved, no cycle). A sink's default `after` is every node (not sink) that no other node
// lists in `after`; the source when there are no nodes.
#pragma once

#include <dirtflow/params.h>
#include <dirtflow/plugin.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace dirtflow {

class PluginLoader;

/// A position in a graph file (1-based line and column; 0 = unknown).
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string str() const;  ///< "file:line:col"
};

struct Diagnostic {
  SourceLocation where;
  std::string message;
  std::string str() const;  ///< "file:line:col: error: message"
};

/// A configuration error: every diagnostic of every validation pass.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

inline constexpr const char* kSourceNodeName = "source";

struct NodeConfig {
  std::string name;
  std::string plugin;
  const PluginSpec* spec = nullptr;  ///< resolved plugin, owned by the Registry
  Params params;                     ///< validated, defaults merged
  std::vector<std::string> after;    ///< upstream node names ("source" for the source)
  SlotContract slots;                ///< the contract for these params
  bool is_sink = false;
  SourceLocation where;  ///< position of the node in the file
};

/// Most worker threads a run may ask for (graph `threads`, `--threads`): far above any machine
/// this runs on, low enough that a typo cannot exhaust the process's threads.
inline constexpr int kMaxThreads = 256;
/// Most frames in the pipeline at once (graph `max_in_flight`, `--max-in-flight`).
inline constexpr int kMaxInFlight = 1024;
/// Largest graph file read (bytes): a hand-written graph is a few kB.
inline constexpr std::uintmax_t kMaxGraphFileBytes = 4u << 20;
/// Deepest nesting of lists and maps in a graph file: a graph needs 4 or 5 levels, and a file
/// nested thousands deep would otherwise exhaust yaml-cpp's recursion ("bad file").
inline constexpr int kMaxGraphNesting = 64;

struct GraphConfig {
  std::string name;
  std::string description;
  std::filesystem::path file;
  int threads = 0;  ///< 0 = all cores
  int max_in_flight = 4;
  std::vector<std::filesystem::path> plugin_path;
  NodeConfig source;
  std::vector<NodeConfig> nodes;  ///< nodes then sinks, in a topological order
};

/// A `--set node.param=value` override. `node` may be "source". The value is read as
/// YAML (a scalar or a flow list such as "[1, 2]") and validated like a value in the
/// file. Errors about an override have no file position; they are located at the
/// argument itself and print as `--set 'segment.iterations=0': error: ...` (where.file
/// holds "--set '<text>'", line and column are 0).
struct ParamOverride {
  std::string node;
  std::string param;
  std::string value;  ///< YAML text of the value
  std::string text;   ///< the whole argument, for error messages
};
/// Parses "node.param=value"; throws ConfigError on a malformed argument.
ParamOverride parse_override(const std::string& text);

/// Reads and validates a graph file. Plugin folders named in the file are loaded
/// through `loader` before plugins are resolved. Throws ConfigError listing every
/// problem found.
GraphConfig load_graph_file(const std::filesystem::path& file, PluginLoader& loader,
                            const std::vector<ParamOverride>& overrides = {});
/// The same for YAML text; `display_name` is used as the file in positions, its
/// folder (possibly empty = the working directory) as the base of `plugin_path`, and
/// its stem as the default graph name.
GraphConfig load_graph_string(const std::string& yaml, const std::string& display_name,
                              PluginLoader& loader,
                              const std::vector<ParamOverride>& overrides = {});

/// Checks one node against its plugin as a graph file's nodes are checked once their values
/// are read: required parameters present, the plugin's own `check`, then its slot contract for
/// these parameters, stored in `node.slots`. Returns the errors, located at `node.where`.
std::vector<Diagnostic> validate_node(NodeConfig& node);

/// Validates a graph changed after it was loaded (GraphEdit::finish() calls it for every
/// rewrite: the source swapped for `--input`, an input list entry's source parameters,
/// `dirtflow eval`'s variants and scenes) with the checks a graph file gets: validate_node() for
/// the source and every node, then, when they pass, slots and run-scoped values along the wiring,
/// and the output files. Throws ConfigError listing every problem. `registry` names, in an error,
/// the plugins that publish a missing run-scoped value.
void validate_graph(GraphConfig& graph, const Registry& registry);

/// Replaces the source of a validated graph for the command line's `--input` and applies the
/// `source.*` entries of `overrides` to it: a GraphEdit with that one edit
/// (GraphEdit::replace_source_for_input, in graph_edit.h, says what it does), then
/// GraphEdit::finish(). Throws ConfigError and leaves `graph` unchanged when the new graph is
/// refused. Load such a graph with without_source_overrides(), so that the graph's own source
/// does not judge parameters meant for the input's reader.
void replace_source_for_input(GraphConfig& graph, const Registry& registry,
                              const std::filesystem::path& input,
                              const std::vector<ParamOverride>& overrides = {});

/// `overrides` less those for the source node.
std::vector<ParamOverride> without_source_overrides(const std::vector<ParamOverride>& overrides);

/// Converts YAML text ("0.5", "[1, 2]", "true", "kitchen") to a value of the
/// spec's type, range- and choice-checked; throws std::invalid_argument naming
/// the parameter. For tools that take parameters outside a graph file.
ParamValue parse_param_value(const ParamSpec& spec, const std::string& yaml_text);

/// Closest candidate by edit distance, or empty if nothing is close.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace dirtflow
