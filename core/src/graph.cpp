// Graph files: reading, validation in passes, and the validated GraphConfig.
//
// The passes (each collects every error it finds; one ConfigError at the end):
//   1. YAML syntax (stops here: nothing else can be read)
//   2. duplicate keys, found on the event stream (yaml-cpp 0.7 keeps both pairs of a
//      duplicated key and lookups return one of them silently); nesting deeper than
//      kMaxGraphNesting stops here
//   3. schema: unknown keys, wrong types, missing keys; plugin_path folders loaded
//   4. plugins resolved against the registry, kinds checked
//   5. parameters against each plugin's schema, then the --set overrides
//      (and the files each node writes into the output folder: no name twice)
//   6. wiring: names, `after`, duplicates, cycles, a topological order
//   7. slots and run-scoped values (only when passes 4-6 left a complete graph): every read
//      written upstream, types agree, no two unordered nodes touch the same slot; every
//      run-scoped value a node needs published upstream in time, by one node only
//
// A graph changed after loading (--input, an input list entry, dirtflow eval) goes through the
// same per-node checks (validate_node) and passes 5 and 7 again (validate_graph).
//
// YAML is read through const nodes only and by iterating maps ourselves, so a missing
// key never throws a position-less yaml-cpp exception and nothing gets inserted.
//
// This file holds the reader and the public functions; the YAML value grammar is in
// graph_values.cpp, passes 2 in graph_keys.cpp, the node checks of pass 5 and pass 7 in
// graph_checks.cpp (graph_internal.h declares what they share).
#include <dirtflow/graph.h>
#include <dirtflow/plugin_loader.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <system_error>

#include "graph_internal.h"

namespace dirtflow {

namespace fs = std::filesystem;
using namespace graph_internal;

std::string graph_internal::join(const std::vector<std::string>& items, const char* separator) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) s += separator;
    s += items[i];
  }
  return s;
}

// ---------------------------------------------------------------------------
// Small public helpers
// ---------------------------------------------------------------------------

std::string SourceLocation::str() const {
  std::string s = file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  return s;
}

std::string Diagnostic::str() const {
  const std::string w = where.str();
  return (w.empty() ? std::string() : w + ": ") + "error: " + message;
}

namespace {

std::string join_diagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::string s;
  for (const auto& d : diagnostics) {
    if (!s.empty()) s += '\n';
    s += d.str();
  }
  return s.empty() ? std::string("invalid graph configuration") : s;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string graph_internal::suggestion(const std::string& word,
                                       const std::vector<std::string>& candidates) {
  const std::string best = did_you_mean(word, candidates);
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

std::string graph_internal::unknown_param_message(const std::string& label, const PluginSpec& spec,
                                                  const std::string& name) {
  for (const auto& [retired, now] : spec.retired_params)
    if (retired == name)
      return label + ": parameter '" + name + "' of plugin '" + spec.name + "' was removed: " + now;
  std::vector<std::string> known;
  for (const auto& p : spec.params) known.push_back(p.name);
  std::string msg = label + ": unknown parameter '" + name + "'";
  std::string s = suggestion(name, known);
  if (!s.empty()) return msg + s;
  if (known.empty()) return msg + "; plugin '" + spec.name + "' has no parameters";
  return msg + "; plugin '" + spec.name + "' has: " + join(known);
}

ConfigError::ConfigError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    // A distance equal to the length of either word is a full replacement, not a typo
    // ("a" is not a misspelling of "b").
    if (d > limit || d >= std::max(word.size(), c.size())) continue;
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  if (!best.empty() || word.size() < 3) return best;
  // A name left unfinished ("camera_tilt" for "camera_tilt_deg"): the one candidate
  // it begins.
  for (const auto& c : candidates) {
    if (c.size() > word.size() && c.compare(0, word.size(), word) == 0) {
      if (!best.empty()) return {};  // more than one: no guess
      best = c;
    }
  }
  return best;
}

ParamOverride parse_override(const std::string& text) {
  const SourceLocation where{"--set '" + text + "'", 0, 0};
  auto fail = [&](const std::string& why) -> ParamOverride {
    throw ConfigError({Diagnostic{where, why}});
  };
  const std::size_t eq = text.find('=');
  const std::size_t dot = text.find('.');
  if (eq == std::string::npos) return fail("expected node.param=value (no '=')");
  if (dot == std::string::npos || dot > eq)
    return fail("expected node.param=value (no '.' before '=')");
  ParamOverride o;
  o.node = text.substr(0, dot);
  o.param = text.substr(dot + 1, eq - dot - 1);
  o.value = text.substr(eq + 1);
  o.text = text;
  if (o.node.empty()) return fail("expected node.param=value (no node name before '.')");
  if (o.param.empty()) return fail("expected node.param=value (no parameter name after '.')");
  if (o.value.find_first_not_of(" \t") == std::string::npos)
    return fail("expected node.param=value (no value after '=')");
  return o;
}

namespace {

bool is_snake_case(const std::string& s) {
  if (s.empty() || s[0] < 'a' || s[0] > 'z') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

// ---------------------------------------------------------------------------
// The reader: passes 1-7 over one YAML text.
// ---------------------------------------------------------------------------

struct Entry {
  std::string key;
  YAML::Node key_node;
  YAML::Node value;
};

enum class Role { kSource, kNode, kSink };

struct RawNode {
  Role role = Role::kNode;
  int index = 0;  // 1-based within its list
  SourceLocation where;
  bool has_name = false;
  std::string name;
  SourceLocation name_where;
  bool has_plugin = false;
  std::string plugin;
  SourceLocation plugin_where;
  YAML::Node params;  // a map, or undefined
  bool after_given = false;
  std::vector<std::pair<std::string, SourceLocation>> after_raw;
  std::vector<std::string> after;  // resolved
  const PluginSpec* spec = nullptr;
  Params values;
  bool params_ok = true;
  SlotContract slots;

  /// Position in the file ("node 2"), for structural errors.
  std::string list_label() const {
    if (role == Role::kSource) return "source";
    return (role == Role::kSink ? "sink " : "node ") + std::to_string(index);
  }
  /// By name where known ("node 'segment'"), for everything else.
  std::string label() const {
    if (role == Role::kSource) return "source";
    if (!has_name) return list_label();
    return (role == Role::kSink ? "sink '" : "node '") + name + "'";
  }
};

class GraphReader {
 public:
  GraphReader(std::string display, fs::path base_dir, PluginLoader& loader,
              const std::vector<ParamOverride>& overrides)
      : display_(std::move(display)),
        base_dir_(std::move(base_dir)),
        loader_(loader),
        registry_(loader.registry()),
        overrides_(overrides) {}

  GraphConfig read(const std::string& text) {
    YAML::Node root = parse(text);  // passes 1 and 2
    read_schema(root);              // pass 3
    resolve_plugins();              // pass 4
    read_params();                  // pass 5
    check_output_files();           // pass 5, continued
    wire();                         // pass 6
    GraphConfig graph = build();
    if (wiring_complete_ && contracts_complete_) {  // pass 7
      check_slots(graph.source, graph.nodes, registry_, diagnostics_);
    }
    if (!diagnostics_.empty()) throw ConfigError(diagnostics_);
    return graph;
  }

 private:
  SourceLocation at(const YAML::Mark& m) const {
    if (m.is_null()) return {display_, 0, 0};
    return {display_, m.line + 1, m.column + 1};
  }
  SourceLocation at(const YAML::Node& n) const { return at(n.Mark()); }
  void error(const SourceLocation& where, std::string message) {
    diagnostics_.push_back({where, std::move(message)});
  }
  [[noreturn]] void fail() { throw ConfigError(diagnostics_); }

  // ---- passes 1 and 2 ----
  YAML::Node parse(const std::string& text) {
    try {
      find_duplicate_keys(
          text, [&](const YAML::Mark& m, std::string msg) { error(at(m), std::move(msg)); });
      return YAML::Load(text);
    } catch (const NestingTooDeep& e) {
      diagnostics_.clear();
      error(at(e.mark), "nesting deeper than " + std::to_string(kMaxGraphNesting) +
                            " levels of lists and maps; a graph needs a few");
      fail();
    } catch (const YAML::ParserException& e) {
      diagnostics_.clear();  // duplicate keys found before the syntax error only add noise
      error(at(e.mark), "YAML syntax: " + e.msg);
      fail();
    } catch (const YAML::Exception& e) {
      error(at(e.mark), "YAML: " + e.msg);
      fail();
    }
  }

  // ---- pass 3 helpers ----
  std::vector<Entry> entries(const YAML::Node& map, const std::string& context) {
    std::vector<Entry> out;
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) {
        error(at(it->first), "keys in " + context + " must be plain names");
        continue;
      }
      out.push_back({it->first.Scalar(), it->first, it->second});
    }
    return out;
  }
  static const Entry* find(const std::vector<Entry>& entries, const std::string& key) {
    const Entry* found = nullptr;
    for (const auto& e : entries)  // the last one, like yaml-cpp's documentation claims
      if (e.key == key) found = &e;
    return found;
  }
  void check_keys(const std::vector<Entry>& entries, const std::vector<std::string>& allowed,
                  const std::string& context) {
    for (const auto& e : entries) {
      if (std::find(allowed.begin(), allowed.end(), e.key) != allowed.end()) continue;
      std::string s = suggestion(e.key, allowed);
      if (s.empty()) s = "; expected one of: " + join(allowed);
      error(at(e.key_node), "unknown key '" + e.key + "' in " + context + s);
    }
  }
  std::optional<std::string> string_value(const Entry& e, const std::string& context) {
    if (e.value.IsScalar()) return e.value.Scalar();
    error(at(e.value), context + "'" + e.key + "' must be a string, got " + describe(e.value));
    return std::nullopt;
  }

  void read_schema(const YAML::Node& root) {
    if (!root.IsDefined() || root.IsNull()) {
      error({display_, 1, 1}, "the graph is empty (expected a map with 'source' and 'nodes')");
      fail();
    }
    if (!root.IsMap()) {
      error(at(root),
            "a graph must be a map with keys (name, source, nodes, ...), got " + describe(root));
      fail();
    }
    const auto top = entries(root, "graph");
    check_keys(top,
               {"name", "description", "threads", "max_in_flight", "plugin_path", "source", "nodes",
                "sinks"},
               "graph");
    if (const Entry* e = find(top, "name")) {
      if (auto s = string_value(*e, "")) name_ = *s;
    }
    if (const Entry* e = find(top, "description")) {
      if (auto s = string_value(*e, "")) description_ = *s;
    }
    if (const Entry* e = find(top, "threads")) {
      auto v = parse_int(e->value);
      if (v && *v >= 0 && *v <= kMaxThreads)
        threads_ = int(*v);
      else
        error(at(e->value), "'threads' must be an integer in [0, " + std::to_string(kMaxThreads) +
                                "] (0 = all cores), got " + describe(e->value));
    }
    if (const Entry* e = find(top, "max_in_flight")) {
      auto v = parse_int(e->value);
      if (v && *v >= 1 && *v <= kMaxInFlight)
        max_in_flight_ = int(*v);
      else
        error(at(e->value), "'max_in_flight' must be an integer in [1, " +
                                std::to_string(kMaxInFlight) + "], got " + describe(e->value));
    }
    if (const Entry* e = find(top, "plugin_path")) read_plugin_path(*e);

    if (const Entry* e = find(top, "source")) {
      RawNode source;
      source.role = Role::kSource;
      source.name = kSourceNodeName;
      source.has_name = true;
      read_node(e->value, source);
      source_ = std::move(source);
    } else {
      error(at(root), "the graph has no 'source'");
      wiring_complete_ = false;
    }
    for (Role role : {Role::kNode, Role::kSink}) {
      const char* key = role == Role::kNode ? "nodes" : "sinks";
      const Entry* e = find(top, key);
      if (!e || e->value.IsNull()) continue;
      if (!e->value.IsSequence()) {
        error(at(e->value),
              std::string("'") + key + "' must be a list of nodes, got " + describe(e->value));
        wiring_complete_ = false;
        continue;
      }
      for (std::size_t i = 0; i < e->value.size(); ++i) {
        RawNode n;
        n.role = role;
        n.index = int(i) + 1;
        read_node(e->value[i], n);
        nodes_.push_back(std::move(n));
      }
    }
  }

  void read_plugin_path(const Entry& e) {
    std::vector<YAML::Node> items;
    if (e.value.IsScalar()) {
      items.push_back(e.value);
    } else if (e.value.IsSequence()) {
      for (std::size_t i = 0; i < e.value.size(); ++i) items.push_back(e.value[i]);
    } else {
      error(at(e.value),
            "'plugin_path' must be a folder or a list of folders, got " + describe(e.value));
      return;
    }
    for (const auto& item : items) {
      if (!item.IsScalar()) {
        error(at(item), "'plugin_path' entries must be folder names, got " + describe(item));
        continue;
      }
      fs::path dir = item.Scalar();
      if (dir.is_relative()) dir = base_dir_ / dir;
      std::error_code ec;
      if (!fs::is_directory(dir, ec)) {
        error(at(item), "plugin folder '" + item.Scalar() + "' not found (looked for '" +
                            dir.string() + "')");
        continue;
      }
      plugin_path_.push_back(dir);
      try {
        loader_.load_directory(dir);
      } catch (const std::exception& ex) {
        error(at(item), "cannot load plugins from '" + dir.string() + "': " + ex.what());
      }
    }
  }

  void read_node(const YAML::Node& map, RawNode& n) {
    n.where = at(map);
    if (!map.IsMap()) {
      error(at(map),
            n.list_label() + " must be a map (" +
                (n.role == Role::kSource ? "plugin, params" : "name, plugin, params, after") +
                "), got " + describe(map));
      wiring_complete_ = false;
      return;
    }
    const std::string context = n.list_label();
    const auto es = entries(map, context);
    if (n.role == Role::kSource)
      check_keys(es, {"plugin", "params"}, context);
    else
      check_keys(es, {"name", "plugin", "params", "after"}, context);

    if (n.role != Role::kSource) {
      if (const Entry* e = find(es, "name")) {
        if (auto s = string_value(*e, context + ": ")) {
          n.name = *s;
          n.has_name = true;
          n.name_where = at(e->value);
        }
      } else {
        error(at(map), context + " has no 'name'");
      }
      if (!n.has_name) wiring_complete_ = false;
    }
    if (const Entry* e = find(es, "plugin")) {
      if (auto s = string_value(*e, context + ": ")) {
        n.plugin = *s;
        n.has_plugin = true;
        n.plugin_where = at(e->value);
      }
    } else {
      error(at(map), context + " has no 'plugin'");
    }
    if (!n.has_plugin) contracts_complete_ = false;
    if (const Entry* e = find(es, "params")) {
      if (e->value.IsMap())
        n.params = e->value;
      else if (!e->value.IsNull())
        error(at(e->value), context +
                                ": 'params' must be a map of parameter names to values, got " +
                                describe(e->value));
    }
    if (const Entry* e = find(es, "after")) {
      if (e->value.IsNull()) return;  // `after:` left empty = the default
      n.after_given = true;
      std::vector<YAML::Node> items;
      if (e->value.IsScalar()) {
        items.push_back(e->value);
      } else if (e->value.IsSequence()) {
        for (std::size_t i = 0; i < e->value.size(); ++i) items.push_back(e->value[i]);
        if (items.empty()) {
          error(at(e->value), context + ": 'after' is empty; name at least one node (or 'source')");
          wiring_complete_ = false;
        }
      } else {
        error(at(e->value), context +
                                ": 'after' must be a node name or a list of node names, got " +
                                describe(e->value));
        wiring_complete_ = false;
      }
      for (const auto& item : items) {
        if (item.IsScalar()) {
          n.after_raw.emplace_back(item.Scalar(), at(item));
        } else {
          error(at(item), context + ": 'after' entries must be node names, got " + describe(item));
          wiring_complete_ = false;
        }
      }
    }
  }

  // ---- pass 4 ----
  void resolve_plugin(RawNode& n) {
    if (!n.has_plugin) return;
    n.spec = registry_.find(n.plugin);
    if (!n.spec) {
      contracts_complete_ = false;
      std::string msg = n.label() + ": unknown plugin '" + n.plugin + "'" +
                        suggestion(n.plugin, registry_.names());
      const auto names = registry_.names();
      msg += names.empty() ? "; no plugins are loaded" : "; available: " + join(names);
      if (!loader_.errors().empty())
        msg += "; libraries that failed to load: " + join(loader_.errors(), "; ");
      error(n.plugin_where, msg);
      return;
    }
    const PluginKind kind = n.spec->kind;
    if (n.role == Role::kSource && kind != PluginKind::kSource) {
      error(n.plugin_where,
            "source: plugin '" + n.plugin + "' is a " + to_string(kind) + ", not a source");
    } else if (n.role != Role::kSource && kind == PluginKind::kSource) {
      error(n.plugin_where,
            n.label() + ": plugin '" + n.plugin + "' is a source; a graph has one, under 'source'");
    }
  }
  void resolve_plugins() {
    if (source_) resolve_plugin(*source_);
    for (auto& n : nodes_) resolve_plugin(n);
  }

  // ---- pass 5 ----
  RawNode* node_named(const std::string& name) {
    if (source_ && name == kSourceNodeName) return &*source_;
    for (auto& n : nodes_)
      if (n.has_name && n.name == name) return &n;
    return nullptr;
  }
  std::vector<std::string> all_names() const {
    std::vector<std::string> names;
    if (source_) names.push_back(kSourceNodeName);
    for (const auto& n : nodes_)
      if (n.has_name) names.push_back(n.name);
    return names;
  }
  std::string unknown_param(const RawNode& n, const std::string& name) {
    return unknown_param_message(n.label(), *n.spec, name);
  }

  void read_params_of(RawNode& n) {
    n.values = Params::defaults(n.spec->params);
    if (n.params.IsDefined() && n.params.IsMap()) {
      for (const auto& e : entries(n.params, n.label() + " params")) {
        const ParamSpec* p = find_param(n.spec->params, e.key);
        if (!p) {
          error(at(e.key_node), unknown_param(n, e.key));
          n.params_ok = false;
          continue;
        }
        Converted c = convert_param(e.value, *p);
        if (c.value) {
          n.values.set(p->name, std::move(*c.value));
        } else {
          error(at(e.value), n.label() + ": parameter '" + p->name + "': " + c.error);
          n.params_ok = false;
        }
      }
    }
  }

  void apply_override(const ParamOverride& o) {
    const SourceLocation where{"--set '" + o.text + "'", 0, 0};
    RawNode* n = node_named(o.node);
    if (!n) {
      const auto names = all_names();
      error(where, "unknown node '" + o.node + "'" + suggestion(o.node, names) +
                       "; nodes: " + join(names));
      return;
    }
    if (!n->spec) return;  // its unknown plugin is reported already
    const ParamSpec* p = find_param(n->spec->params, o.param);
    if (!p) {
      error(where, unknown_param(*n, o.param));
      return;
    }
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      error(where, n->label() + ": parameter '" + p->name + "': cannot read value '" + o.value +
                       "': " + e.msg);
      return;
    }
    Converted c = convert_param(value, *p);
    if (c.value) {
      n->values.set(p->name, std::move(*c.value));
    } else {
      error(where, n->label() + ": parameter '" + p->name + "': " + c.error);
      n->params_ok = false;
    }
  }

  void read_params() {
    std::vector<RawNode*> resolved;
    if (source_ && source_->spec) resolved.push_back(&*source_);
    for (auto& n : nodes_)
      if (n.spec) resolved.push_back(&n);
    for (RawNode* n : resolved) read_params_of(*n);
    for (const auto& o : overrides_) apply_override(o);
    // Required values, the plugin's own rules, the slot contract: what validate_node() checks.
    for (RawNode* n : resolved) {
      NodeCheck c = check_node(*n->spec, n->values, n->label(), n->where, n->params_ok);
      diagnostics_.insert(diagnostics_.end(), c.errors.begin(), c.errors.end());
      n->params_ok = c.params_ok;
      if (c.slots)
        n->slots = std::move(*c.slots);
      else
        contracts_complete_ = false;
    }
  }

  void check_output_files() {
    std::vector<OutputWriter> writers;
    std::vector<const RawNode*> all;
    if (source_) all.push_back(&*source_);
    for (const auto& n : nodes_) all.push_back(&n);
    for (const RawNode* n : all)
      if (n->spec && n->params_ok) writers.push_back({n->label(), n->where, n->spec, &n->values});
    graph_internal::check_output_files(writers, diagnostics_);
  }

  // ---- pass 6 ----
  void wire() {
    std::map<std::string, const RawNode*> first;
    for (const auto& n : nodes_) {
      if (!n.has_name) continue;
      if (n.name == kSourceNodeName) {
        error(n.name_where,
              n.list_label() + ": the name 'source' is reserved for the graph's source");
        wiring_complete_ = false;
        continue;
      }
      if (!is_snake_case(n.name))
        error(n.name_where,
              n.list_label() + ": node name '" + n.name + "' must be snake_case ([a-z][a-z0-9_]*)");
      auto [it, inserted] = first.emplace(n.name, &n);
      if (!inserted) {
        error(n.name_where, "duplicate node name '" + n.name + "' (first used at line " +
                                std::to_string(it->second->name_where.line) + ")");
        wiring_complete_ = false;
      }
    }
    const std::vector<std::string> names = all_names();
    auto known = [&](const std::string& s) { return s == kSourceNodeName || first.count(s) != 0; };

    // Explicit `after`, then the defaults: nodes follow the previous node; sinks follow
    // every node that no other node follows.
    const RawNode* previous = nullptr;
    for (auto& n : nodes_) {
      if (n.role != Role::kNode) continue;
      if (n.after_given) {
        resolve_after(n, names, known);
      } else if (!previous) {
        n.after = {kSourceNodeName};
      } else if (previous->has_name) {
        n.after = {previous->name};
      } else {
        wiring_complete_ = false;
      }
      previous = &n;
    }
    std::set<std::string> followed;
    for (const auto& n : nodes_)
      if (n.role == Role::kNode) followed.insert(n.after.begin(), n.after.end());
    std::vector<std::string> terminals;
    for (const auto& n : nodes_)
      if (n.role == Role::kNode && n.has_name && !followed.count(n.name))
        terminals.push_back(n.name);
    if (terminals.empty()) terminals.push_back(kSourceNodeName);
    for (auto& n : nodes_) {
      if (n.role != Role::kSink) continue;
      if (n.after_given)
        resolve_after(n, names, known);
      else
        n.after = terminals;
    }
    find_cycles();
    if (wiring_complete_) order_ = topological_order();
  }

  template <class Known>
  void resolve_after(RawNode& n, const std::vector<std::string>& names, Known known) {
    for (const auto& [up, where] : n.after_raw) {
      if (n.has_name && up == n.name) {
        error(where, n.label() + " lists itself in 'after' (cycle: " + up + " -> " + up + ")");
        wiring_complete_ = false;
      } else if (!known(up)) {
        std::vector<std::string> others;
        for (const auto& s : names)
          if (!n.has_name || s != n.name) others.push_back(s);
        error(where, n.label() + ": 'after' names unknown node '" + up + "'" +
                         suggestion(up, others) + "; nodes: " + join(others));
        wiring_complete_ = false;
      } else if (std::find(n.after.begin(), n.after.end(), up) == n.after.end()) {
        n.after.push_back(up);
      }
    }
  }

  int index_of(const std::string& name) const {
    if (name == kSourceNodeName) return -1;  // the source, even if a node misuses its name
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      if (nodes_[i].has_name && nodes_[i].name == name) return int(i);
    return -1;
  }

  void find_cycles() {
    enum Color { kWhite, kGray, kBlack };
    std::vector<Color> color(nodes_.size(), kWhite);
    std::vector<int> stack;
    std::set<std::set<int>> reported;
    std::function<void(int)> visit = [&](int i) {
      color[i] = kGray;
      stack.push_back(i);
      for (const auto& up : nodes_[i].after) {
        const int j = index_of(up);
        if (j < 0 || j == i) continue;  // the source, or a self-loop reported already
        if (color[j] == kGray) {
          // stack: ... j ... i, each entry downstream of the next; print in flow order.
          auto from = std::find(stack.begin(), stack.end(), j);
          std::vector<int> cycle(from, stack.end());
          if (reported.insert(std::set<int>(cycle.begin(), cycle.end())).second) {
            std::string path = nodes_[j].name;
            for (auto it = cycle.rbegin(); it != cycle.rend(); ++it)
              path += " -> " + nodes_[*it].name;
            error(nodes_[j].where, "cycle: " + path);
          }
          wiring_complete_ = false;
        } else if (color[j] == kWhite) {
          visit(j);
        }
      }
      stack.pop_back();
      color[i] = kBlack;
    };
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      if (color[i] == kWhite) visit(int(i));
  }

  // Kahn's algorithm, always taking the earliest ready node in file order.
  std::vector<int> topological_order() const {
    std::vector<int> order;
    std::vector<bool> placed(nodes_.size(), false);
    std::set<std::string> done{kSourceNodeName};
    while (order.size() < nodes_.size()) {
      bool progress = false;
      for (std::size_t i = 0; i < nodes_.size(); ++i) {
        if (placed[i]) continue;
        const auto& after = nodes_[i].after;
        if (!std::all_of(after.begin(), after.end(), [&](const auto& s) { return done.count(s); }))
          continue;
        placed[i] = true;
        order.push_back(int(i));
        done.insert(nodes_[i].name);
        progress = true;
        break;
      }
      if (!progress) break;  // unreachable: cycles were rejected
    }
    return order;
  }

  // ---- result ----
  NodeConfig to_config(const RawNode& n) const {
    NodeConfig c;
    c.name = n.name;
    c.plugin = n.plugin;
    c.spec = n.spec;
    c.params = n.values;
    c.after = n.after;
    c.slots = n.slots;
    c.is_sink = n.role == Role::kSink;
    c.where = n.where;
    return c;
  }

  GraphConfig build() const {
    GraphConfig g;
    g.name = name_.empty() ? fs::path(display_).stem().string() : name_;
    g.description = description_;
    g.threads = threads_;
    g.max_in_flight = max_in_flight_;
    g.plugin_path = plugin_path_;
    if (source_) g.source = to_config(*source_);
    if (wiring_complete_)
      for (int i : order_) g.nodes.push_back(to_config(nodes_[std::size_t(i)]));
    return g;
  }

  std::string display_;
  fs::path base_dir_;
  PluginLoader& loader_;
  Registry& registry_;
  const std::vector<ParamOverride>& overrides_;
  std::vector<Diagnostic> diagnostics_;

  std::string name_, description_;
  int threads_ = 0;
  int max_in_flight_ = 4;
  std::vector<fs::path> plugin_path_;
  std::optional<RawNode> source_;
  std::vector<RawNode> nodes_;  // nodes, then sinks, in file order
  std::vector<int> order_;
  bool wiring_complete_ = true;
  bool contracts_complete_ = true;
};

}  // namespace

GraphConfig load_graph_string(const std::string& yaml, const std::string& display_name,
                              PluginLoader& loader, const std::vector<ParamOverride>& overrides) {
  GraphReader reader(display_name, fs::path(display_name).parent_path(), loader, overrides);
  return reader.read(yaml);
}

GraphConfig load_graph_file(const fs::path& file, PluginLoader& loader,
                            const std::vector<ParamOverride>& overrides) {
  // Only a regular file of a sensible size is read: /dev/zero, a FIFO or a folder would hang,
  // grow without bound or read as an empty graph.
  auto refuse = [&](const std::string& why) {
    return ConfigError({Diagnostic{{file.string(), 0, 0}, why}});
  };
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status)) throw refuse("the graph file does not exist");
  if (fs::is_directory(status)) throw refuse("is a folder, not a graph file");
  if (!fs::is_regular_file(status))
    throw refuse("is not a regular file (a device, FIFO or socket); give a YAML graph file");
  if (const auto size = fs::file_size(file, ec); !ec && size > kMaxGraphFileBytes)
    throw refuse("the graph file is " + std::to_string(size) + " bytes; more than " +
                 std::to_string(kMaxGraphFileBytes) + " is not a graph");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError({Diagnostic{{file.string(), 0, 0}, "cannot open the graph file"}});
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw ConfigError({Diagnostic{{file.string(), 0, 0}, "cannot read the graph file"}});
  GraphReader reader(file.string(), fs::absolute(file).parent_path(), loader, overrides);
  GraphConfig graph = reader.read(text.str());
  graph.file = file;
  return graph;
}

std::vector<ParamOverride> without_source_overrides(const std::vector<ParamOverride>& overrides) {
  std::vector<ParamOverride> out;
  for (const auto& o : overrides)
    if (o.node != kSourceNodeName) out.push_back(o);
  return out;
}

ParamValue parse_param_value(const ParamSpec& spec, const std::string& yaml_text) {
  YAML::Node node;
  try {
    node = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("parameter '" + spec.name + "': cannot read value '" + yaml_text +
                                "': " + e.msg);
  }
  Converted c = convert_param(node, spec);
  if (!c.value) throw std::invalid_argument("parameter '" + spec.name + "': " + c.error);
  return std::move(*c.value);
}

std::vector<Diagnostic> validate_node(NodeConfig& node) {
  const std::string label = label_of(node);
  if (!node.spec) return {{node.where, label + ": plugin '" + node.plugin + "' is not loaded"}};
  NodeCheck c = check_node(*node.spec, node.params, label, node.where, true);
  if (c.slots) node.slots = std::move(*c.slots);
  return std::move(c.errors);
}

void validate_graph(GraphConfig& graph, const Registry& registry) {
  std::vector<Diagnostic> errors;
  auto check = [&](NodeConfig& n) {
    auto d = validate_node(n);
    errors.insert(errors.end(), d.begin(), d.end());
  };
  check(graph.source);
  for (auto& n : graph.nodes) check(n);
  // As in a graph file: the wiring is judged only on nodes that passed on their own.
  if (errors.empty()) {
    std::vector<OutputWriter> writers{
        {label_of(graph.source), graph.source.where, graph.source.spec, &graph.source.params}};
    for (const auto& n : graph.nodes) writers.push_back({label_of(n), n.where, n.spec, &n.params});
    check_output_files(writers, errors);
    check_slots(graph.source, graph.nodes, registry, errors);
  }
  if (!errors.empty()) throw ConfigError(std::move(errors));
}

}  // namespace dirtflow
