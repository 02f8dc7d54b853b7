// The checks a graph gets once its nodes are read: each node against its plugin, the files
// nodes write into the output folder, and the slots and run-scoped values along the wiring
// (graph_internal.h). Shared by the graph reader and validate_graph().
#include <dirtflow/plugin.h>

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <string_view>

#include "graph_internal.h"

namespace dirtflow::graph_internal {

std::string label_of(const NodeConfig& n) {
  if (n.name == kSourceNodeName) return "source";
  return (n.is_sink ? "sink '" : "node '") + n.name + "'";
}

// ---------------------------------------------------------------------------
// Pass 5, per node: what validate_node() checks once a node's values are read. Shared by the
// reader and by graphs changed after loading.
// ---------------------------------------------------------------------------

NodeCheck check_node(const PluginSpec& spec, const Params& params, const std::string& label,
                     const SourceLocation& where, bool params_ok) {
  NodeCheck c;
  c.params_ok = params_ok;
  for (const auto& p : spec.params) {
    if (p.default_value || params.has(p.name)) continue;
    c.errors.push_back({where, label + ": missing required parameter '" + p.name + "' (" +
                                   p.type_description() + ")"});
    c.params_ok = false;
  }
  if (c.params_ok && spec.check) {
    std::string why;
    try {
      why = spec.check(params);
    } catch (const std::exception& e) {
      why = e.what();
    }
    if (!why.empty()) {
      c.errors.push_back({where, label + ": " + why});
      c.params_ok = false;
    }
  }
  try {
    c.slots = spec.contract_for(params);
  } catch (const std::exception& e) {
    if (c.params_ok)
      c.errors.push_back(
          {where, label + ": plugin '" + spec.name + "' could not declare its slots: " + e.what()});
  }
  return c;
}

// ---------------------------------------------------------------------------
// Pass 5, continued: the files each node writes into the output folder.
// ---------------------------------------------------------------------------

namespace {

// The placeholder output_files() writes for the scene name, known only at run time.
constexpr std::string_view kScenePlaceholder = "<scene>";

// The scene name under which `pattern` (a name with "<scene>" in it) is `name`, or "" when no
// scene name makes them equal. "<scene>-dt<T_d>-pv.map" is "b-dt<T_d>-pv.map" for scene "b".
std::string scene_making_equal(const std::string& pattern, const std::string& name) {
  const std::size_t at = pattern.find(kScenePlaceholder);
  if (at == std::string::npos || name.find(kScenePlaceholder) != std::string::npos) return "";
  const std::string_view prefix = std::string_view(pattern).substr(0, at);
  const std::string_view suffix = std::string_view(pattern).substr(at + kScenePlaceholder.size());
  if (name.size() <= prefix.size() + suffix.size()) return "";
  if (name.compare(0, prefix.size(), prefix) != 0) return "";
  if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return "";
  std::string scene = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  // A scene name is one folder entry, and not another placeholder ("<T_d>").
  return scene.find_first_of("/<>") == std::string::npos ? scene : "";
}

std::string clash_message(const OutputWriter& n, const OutputWriter& other,
                          const std::string& name) {
  return n.label + " and " + other.label + " (line " + std::to_string(other.where.line) +
         ") both write '" + name + "' into the output folder";
}

}  // namespace

// Two nodes writing one name into the output folder would overwrite each other (the last to
// finish wins) or mix their files, so every file and folder a node declares is its own. A name
// with the run's scene in it ("<scene>-gt.map") is one file with a fixed name of that form when
// the scene is named so: a graph that works only on the scenes not named that is refused too.
void check_output_files(const std::vector<OutputWriter>& writers, std::vector<Diagnostic>& out) {
  std::map<std::string, const OutputWriter*> owner;  // by name, a folder's without its '/'
  for (const OutputWriter& n : writers) {
    if (!n.spec->output_files) continue;
    std::vector<std::string> names;
    try {
      names = n.spec->output_files(*n.params);
    } catch (const std::exception& e) {
      out.push_back({n.where, n.label + ": plugin '" + n.spec->name +
                                  "' could not name its output files: " + e.what()});
      continue;
    }
    std::set<std::string> own;
    std::vector<std::string> new_keys;
    for (const std::string& name : names) {
      std::string key = name;
      while (!key.empty() && key.back() == '/') key.pop_back();
      if (key.empty() || !own.insert(key).second) continue;
      const auto [first, inserted] = owner.emplace(key, &n);
      if (!inserted) {
        out.push_back({n.where, clash_message(n, *first->second, name) +
                                    "; give one of them another " +
                                    (name.back() == '/' ? "folder" : "file") + " name"});
        continue;
      }
      new_keys.push_back(key);
    }
    // The earlier writers' names against this one's, with the scene name as the unknown.
    for (const std::string& key : new_keys) {
      for (const auto& [other_key, other] : owner) {
        if (other == &n) continue;
        std::string scene = scene_making_equal(key, other_key);
        std::string fixed = other_key;
        if (scene.empty()) {
          scene = scene_making_equal(other_key, key);
          fixed = key;
        }
        if (scene.empty()) continue;
        out.push_back({n.where, clash_message(n, *other, fixed) + " when the scene is named '" +
                                    scene +
                                    "'; give both writers a fixed scene name, or another name"});
      }
    }
  }
}

// ---------------------------------------------------------------------------
// Pass 7: slots and run-scoped values. Shared by the reader and validate_graph.
// ---------------------------------------------------------------------------

/// The plugins that publish the run-scoped value `name` with their default parameters, for an
/// error about a graph that lacks one.
std::vector<std::string> publishers_of(const Registry& registry, const std::string& name) {
  std::vector<std::string> plugins;
  for (const PluginSpec* spec : registry.all()) {
    SlotContract c;
    try {
      c = spec->contract_for(Params::defaults(spec->params));
    } catch (const std::exception&) {
      continue;  // needs parameters to say; not a hint worth a guess
    }
    auto names = [&](const std::vector<SlotUse>& uses) {
      return std::any_of(uses.begin(), uses.end(),
                         [&](const SlotUse& u) { return u.name == name; });
    };
    if (names(c.scene_provides) || names(c.finish_provides)) plugins.push_back(spec->name);
  }
  return plugins;
}

void check_slots(const NodeConfig& source, const std::vector<NodeConfig>& nodes,
                 const Registry& registry, std::vector<Diagnostic>& out) {
  std::map<std::string, const NodeConfig*> by_name;
  by_name[source.name] = &source;
  for (const auto& n : nodes) by_name[n.name] = &n;

  // Every ancestor finishes before a node runs (joins wait for all upstream).
  std::map<std::string, std::set<std::string>> memo;
  std::function<const std::set<std::string>&(const std::string&)> ancestors =
      [&](const std::string& name) -> const std::set<std::string>& {
    if (auto it = memo.find(name); it != memo.end()) return it->second;
    std::set<std::string> result;
    memo[name];  // guards against cycles (the wiring pass rejects them before)
    if (auto it = by_name.find(name); it != by_name.end()) {
      for (const auto& up : it->second->after) {
        result.insert(up);
        const auto& more = ancestors(up);
        result.insert(more.begin(), more.end());
      }
    }
    return memo[name] = std::move(result);
  };
  auto upstream_of = [&](const std::string& a, const std::string& b) {  // a before b
    return ancestors(b).count(a) != 0;
  };

  std::vector<const NodeConfig*> all{&source};
  for (const auto& n : nodes) all.push_back(&n);
  struct Writer {
    const NodeConfig* node;
    std::string type;
  };
  std::map<std::string, std::vector<Writer>> writers;
  for (const auto* n : all) {
    std::set<std::string> seen;
    for (const auto& w : n->slots.writes)
      if (seen.insert(w.name).second) writers[w.name].push_back({n, w.type});
  }

  // Reads that no upstream node writes; the parallel check does not repeat them.
  std::set<std::pair<std::string, std::string>> unresolved;
  for (const auto& n : nodes) {
    std::set<std::string> seen;
    for (const auto& r : n.slots.reads) {
      if (!seen.insert(r.name).second) continue;
      std::vector<const Writer*> upstream, elsewhere;
      for (const auto& w : writers[r.name]) {
        if (w.node == &n) continue;
        (upstream_of(w.node->name, n.name) ? upstream : elsewhere).push_back(&w);
      }
      if (upstream.empty()) {
        unresolved.insert({n.name, r.name});
        std::string msg = "node '" + n.name + "' reads slot '" + r.name + "' (" + r.type +
                          ") but no upstream node writes it";
        for (const auto* w : elsewhere) {
          if (upstream_of(n.name, w->node->name))
            msg += "; '" + w->node->name + "' writes it but runs after '" + n.name + "'";
          else
            msg += "; '" + w->node->name + "' writes it but is not upstream; add it to 'after'";
        }
        out.push_back({n.where, msg});
        continue;
      }
      for (const auto* w : upstream) {
        if (w->type != r.type)
          out.push_back({n.where, "node '" + n.name + "' reads slot '" + r.name + "' as " + r.type +
                                      " but '" + w->node->name + "' writes it as " + w->type});
      }
    }
  }

  // Nodes that neither precede nor follow each other may run at the same time.
  for (std::size_t i = 1; i < all.size(); ++i) {
    for (std::size_t j = i + 1; j < all.size(); ++j) {
      const NodeConfig& a = *all[i];
      const NodeConfig& b = *all[j];
      if (upstream_of(a.name, b.name) || upstream_of(b.name, a.name)) continue;
      std::set<std::string> a_writes, b_writes, a_reads, b_reads;
      for (const auto& s : a.slots.writes) a_writes.insert(s.name);
      for (const auto& s : b.slots.writes) b_writes.insert(s.name);
      for (const auto& s : a.slots.reads)
        if (!unresolved.count({a.name, s.name})) a_reads.insert(s.name);
      for (const auto& s : b.slots.reads)
        if (!unresolved.count({b.name, s.name})) b_reads.insert(s.name);
      for (const auto& s : a_writes) {
        if (b_writes.count(s))
          out.push_back({b.where, "nodes '" + a.name + "' and '" + b.name + "' both write slot '" +
                                      s +
                                      "' and may run at the same time (neither is upstream of the "
                                      "other)"});
        if (b_reads.count(s))
          out.push_back({b.where, "node '" + a.name + "' writes slot '" + s + "' while node '" +
                                      b.name +
                                      "' may read it at the same time (neither is upstream "
                                      "of the other)"});
      }
      for (const auto& s : b_writes) {
        if (a_reads.count(s))
          out.push_back({b.where, "node '" + b.name + "' writes slot '" + s + "' while node '" +
                                      a.name +
                                      "' may read it at the same time (neither is upstream "
                                      "of the other)"});
      }
    }
  }

  // Run-scoped values (RunContext::scene). Nodes are created in topological order, the source
  // first, and finish in the same order: a value published by a factory is there for every
  // node downstream from its creation on, one published by finish() only for their finish().
  // There is one scene per run, so a second publisher would overwrite the first, wherever it
  // runs.
  struct Publisher {
    const NodeConfig* node;
    std::string type;
    bool at_finish;
  };
  std::map<std::string, std::vector<Publisher>> publishers;
  for (const auto* n : all) {
    for (const auto& v : n->slots.scene_provides) publishers[v.name].push_back({n, v.type, false});
    for (const auto& v : n->slots.finish_provides) publishers[v.name].push_back({n, v.type, true});
  }
  for (const auto& [name, list] : publishers) {
    for (std::size_t i = 1; i < list.size(); ++i)
      out.push_back({list[i].node->where, label_of(*list[i].node) + " and " +
                                              label_of(*list[0].node) +
                                              " both publish the run value '" + name +
                                              "'; one would overwrite the other, so keep one"});
  }
  auto check_need = [&](const NodeConfig& n, const SlotUse& need, bool at_finish) {
    std::vector<const Publisher*> in_time;
    std::string why;
    for (const Publisher& p : publishers[need.name]) {
      if (p.node == &n) continue;
      if (!upstream_of(p.node->name, n.name)) {
        why +=
            "; '" + p.node->name + "' publishes it but " +
            (upstream_of(n.name, p.node->name) ? "runs after '" + n.name + "'"
                                               : std::string("is not upstream; add it to 'after'"));
      } else if (p.at_finish && !at_finish) {
        why += "; '" + p.node->name + "' publishes it only when the run ends";
      } else {
        in_time.push_back(&p);
      }
    }
    const std::string when = at_finish ? "at the end of the run" : "from the start of the run";
    if (in_time.empty()) {
      if (why.empty()) {
        const auto plugins = publishers_of(registry, need.name);
        if (!plugins.empty()) why = "; add a node that does (plugin " + join(plugins, " or ") + ")";
      }
      out.push_back({n.where, label_of(n) + " needs the run value '" + need.name + "' (" +
                                  need.type + ") " + when + ", but no upstream node publishes it" +
                                  why});
      return;
    }
    for (const Publisher* p : in_time)
      if (p->type != need.type)
        out.push_back({n.where, label_of(n) + " reads the run value '" + need.name + "' as " +
                                    need.type + " but '" + p->node->name + "' publishes it as " +
                                    p->type});
  };
  for (const auto* n : all) {
    std::set<std::string> seen;
    for (const auto& v : n->slots.scene_reads)
      if (seen.insert(v.name).second) check_need(*n, v, false);
    for (const auto& v : n->slots.finish_reads)
      if (seen.insert(v.name).second) check_need(*n, v, true);
  }
}

}  // namespace dirtflow::graph_internal
