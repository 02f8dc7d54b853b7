// What the graph reader (graph.cpp) shares with the files that hold its other parts: the YAML
// value grammar (graph_values.cpp), duplicate keys and nesting depth (graph_keys.cpp), and the
// checks of nodes, output files, slots and run-scoped values (graph_checks.cpp). Internal to
// the core library; not installed.
#pragma once

#include <dirtflow/graph.h>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace dirtflow::graph_internal {

/// The items with `separator` between them ("a, b, c").
std::string join(const std::vector<std::string>& items, const char* separator = ", ");
/// " (did you mean 'x'?)" or "".
std::string suggestion(const std::string& word, const std::vector<std::string>& candidates);
/// "<label>: unknown parameter 'x' (did you mean 'y'?)" and what the plugin has, or the sentence
/// saying where a retired parameter's fact lives now. For the reader and for GraphEdit.
std::string unknown_param_message(const std::string& label, const PluginSpec& spec,
                                  const std::string& name);

// ---- YAML values (graph_values.cpp) ----

/// A scalar that was not quoted or tagged: only these may be numbers or booleans.
bool is_plain_scalar(const YAML::Node& n);
/// For an error: "'text'", "a list", "a map" or "nothing".
std::string describe(const YAML::Node& n);
std::optional<std::int64_t> parse_int(const YAML::Node& n);
std::optional<double> parse_number(const YAML::Node& n);
std::optional<bool> parse_bool(const YAML::Node& n);

struct Converted {
  std::optional<ParamValue> value;
  std::string error;
};

/// A YAML value as the declared type of `spec`, range/choices checked.
Converted convert_param(const YAML::Node& v, const ParamSpec& spec);

// ---- duplicate keys and nesting (graph_keys.cpp) ----

/// Thrown by the event handler at the first list or map nested deeper than kMaxGraphNesting,
/// which ends the parse there (before yaml-cpp recurses any further).
struct NestingTooDeep {
  YAML::Mark mark;
};

/// Reports every duplicated key of a map in the first YAML document of `text`, at the duplicate;
/// throws NestingTooDeep at the first list or map nested deeper than kMaxGraphNesting and
/// YAML::ParserException on a syntax error.
void find_duplicate_keys(const std::string& text,
                         const std::function<void(const YAML::Mark&, std::string)>& report);

// ---- checks (graph_checks.cpp) ----

/// How errors name a node: "source", "node 'warp'", "sink 'map_out'".
std::string label_of(const NodeConfig& n);

struct NodeCheck {
  std::vector<Diagnostic> errors;
  bool params_ok = true;
  std::optional<SlotContract> slots;  ///< none when the plugin could not declare them
};

/// Required parameters, the plugin's own cross-parameter rules (canny_low <= canny_high, ...)
/// and the slot contract for `params`. `params_ok` false: a value was refused already, so the
/// rules are not asked and a contract that cannot be declared is no news.
NodeCheck check_node(const PluginSpec& spec, const Params& params, const std::string& label,
                     const SourceLocation& where, bool params_ok);

/// A node that may write into the output folder, as the reader and validate_graph see it.
struct OutputWriter {
  std::string label;
  SourceLocation where;
  const PluginSpec* spec;
  const Params* params;
};

/// Every file or folder that two writers both name, at the second.
void check_output_files(const std::vector<OutputWriter>& writers, std::vector<Diagnostic>& out);

/// Pass 7: every slot read written upstream with the same type, no two unordered nodes touching
/// one slot, every run-scoped value needed published upstream in time by one node.
/// `registry` names the plugins that would publish a missing value.
void check_slots(const NodeConfig& source, const std::vector<NodeConfig>& nodes,
                 const Registry& registry, std::vector<Diagnostic>& out);

}  // namespace dirtflow::graph_internal
