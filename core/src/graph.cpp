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
#include <dirtflow/graph.h>
#include <dirtflow/plugin_loader.h>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <system_error>

namespace dirtflow {

namespace fs = std::filesystem;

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

std::string join(const std::vector<std::string>& items, const char* separator = ", ") {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) s += separator;
    s += items[i];
  }
  return s;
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

/// " (did you mean 'x'?)" or "".
std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string best = did_you_mean(word, candidates);
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

}  // namespace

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
  if (dot == std::string::npos || dot > eq) return fail("expected node.param=value (no '.' before '=')");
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

// ---------------------------------------------------------------------------
// YAML scalars by the YAML 1.2 core schema. Quoted scalars are strings, always:
// `threads: "4"` is a string, not a number.
// ---------------------------------------------------------------------------

bool is_plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  return "a map";
}

/// A scalar read as a number: its value, or none and whether it was a number too large (or,
/// for a double, too close to 0) for the type: "1e400" is a number, not a typo.
template <class T>
struct NumberRead {
  std::optional<T> value;
  bool out_of_range = false;
};

NumberRead<std::int64_t> read_int(const YAML::Node& n) {
  if (!is_plain_scalar(n)) return {};
  std::string s = n.Scalar();
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  if (s.empty()) return {};
  std::int64_t v = 0;
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc::result_out_of_range && ptr == end) return {std::nullopt, true};
  if (ec != std::errc() || ptr != end) return {};
  return {v};
}

NumberRead<double> read_number(const YAML::Node& n) {
  if (auto i = read_int(n).value) return {double(*i)};
  if (!is_plain_scalar(n)) return {};
  std::string s = n.Scalar();
  bool negative = false;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    negative = s[0] == '-';
    s.erase(0, 1);
  }
  if (s == ".inf" || s == ".Inf" || s == ".INF")
    return {negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity()};
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return {std::numeric_limits<double>::quiet_NaN()};
  // Only digits, '.', exponent: from_chars alone would also take "inf" and "nan".
  if (s.empty() || s.find_first_not_of("0123456789.eE+-") != std::string::npos ||
      s.find_first_of("0123456789") == std::string::npos)
    return {};
  double v = 0;
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc::result_out_of_range && ptr == end) return {std::nullopt, true};
  if (ec != std::errc() || ptr != end) return {};
  return {negative ? -v : v};
}

std::optional<std::int64_t> parse_int(const YAML::Node& n) { return read_int(n).value; }
std::optional<double> parse_number(const YAML::Node& n) { return read_number(n).value; }

/// Why `n` is not an integer / a number, for a parameter's error.
std::string not_an_integer(const YAML::Node& n) {
  if (read_int(n).out_of_range) return describe(n) + " is out of range for an integer (64 bits)";
  return "expected an integer, got " + describe(n);
}
std::string not_a_number(const YAML::Node& n) {
  if (read_number(n).out_of_range) return describe(n) + " is out of range for a number";
  return "expected a number, got " + describe(n);
}

std::optional<bool> parse_bool(const YAML::Node& n) {
  if (!is_plain_scalar(n)) return std::nullopt;
  const std::string& s = n.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

struct Converted {
  std::optional<ParamValue> value;
  std::string error;
};

/// A YAML value as the declared type of `spec`, range/choices checked.
Converted convert_param(const YAML::Node& v, const ParamSpec& spec) {
  auto fail = [](std::string why) { return Converted{std::nullopt, std::move(why)}; };
  ParamValue value;
  switch (spec.type) {
    case ParamType::kBool:
      if (auto b = parse_bool(v)) value = *b;
      else return fail("expected true or false, got " + describe(v));
      break;
    case ParamType::kInt:
      if (auto i = parse_int(v)) value = *i;
      else return fail(not_an_integer(v));
      break;
    case ParamType::kDouble:
      if (auto d = parse_number(v)) value = *d;
      else return fail(not_a_number(v));
      break;
    case ParamType::kString:
      if (v.IsScalar()) value = v.Scalar();
      else return fail("expected a string, got " + describe(v));
      break;
    case ParamType::kEnum:
      if (v.IsScalar()) value = v.Scalar();
      else return fail("expected one of " + spec.type_description() + ", got " + describe(v));
      break;
    case ParamType::kDoubleList:
    case ParamType::kIntList:
    case ParamType::kStringList: {
      const char* what = spec.type == ParamType::kDoubleList ? "numbers"
                         : spec.type == ParamType::kIntList  ? "integers"
                                                             : "strings";
      if (!v.IsSequence()) return fail(std::string("expected a list of ") + what + ", got " + describe(v));
      std::vector<double> doubles;
      std::vector<std::int64_t> ints;
      std::vector<std::string> strings;
      for (std::size_t i = 0; i < v.size(); ++i) {
        const YAML::Node e = v[i];
        const std::string at = "element " + std::to_string(i + 1) + ": ";
        if (spec.type == ParamType::kDoubleList) {
          if (auto d = parse_number(e)) doubles.push_back(*d);
          else return fail(at + not_a_number(e));
        } else if (spec.type == ParamType::kIntList) {
          if (auto n = parse_int(e)) ints.push_back(*n);
          else return fail(at + not_an_integer(e));
        } else {
          if (e.IsScalar()) strings.push_back(e.Scalar());
          else return fail(at + "expected a string, got " + describe(e));
        }
      }
      if (spec.type == ParamType::kDoubleList) value = std::move(doubles);
      else if (spec.type == ParamType::kIntList) value = std::move(ints);
      else value = std::move(strings);
      break;
    }
  }
  if (std::string why = spec.check(value); !why.empty()) return fail(why);
  return Converted{std::move(value), {}};
}

bool is_snake_case(const std::string& s) {
  if (s.empty() || s[0] < 'a' || s[0] > 'z') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

/// How errors name a node: "source", "node 'warp'", "sink 'map_out'".
std::string label_of(const NodeConfig& n) {
  if (n.name == kSourceNodeName) return "source";
  return (n.is_sink ? "sink '" : "node '") + n.name + "'";
}

// ---------------------------------------------------------------------------
// Pass 5, per node: what validate_node() checks once a node's values are read. Shared by the
// reader and by graphs changed after loading.
// ---------------------------------------------------------------------------

struct NodeCheck {
  std::vector<Diagnostic> errors;
  bool params_ok = true;
  std::optional<SlotContract> slots;  ///< none when the plugin could not declare them
};

/// Required parameters, the plugin's own cross-parameter rules (canny_low <= canny_high, ...)
/// and the slot contract for `params`. `params_ok` false: a value was refused already, so the
/// rules are not asked and a contract that cannot be declared is no news.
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

/// A node that may write into the output folder, as the reader and validate_graph see it.
struct OutputWriter {
  std::string label;
  SourceLocation where;
  const PluginSpec* spec;
  const Params* params;
};

// Two nodes writing one name into the output folder would overwrite each other (the last to
// finish wins) or mix their files, so every file and folder a node declares is its own.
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
    for (const std::string& name : names) {
      std::string key = name;
      while (!key.empty() && key.back() == '/') key.pop_back();
      if (key.empty() || !own.insert(key).second) continue;
      const auto [first, inserted] = owner.emplace(key, &n);
      if (inserted) continue;
      const OutputWriter& other = *first->second;
      out.push_back({n.where, n.label + " and " + other.label + " (line " +
                                  std::to_string(other.where.line) + ") both write '" + name +
                                  "' into the output folder; give one of them another " +
                                  (name.back() == '/' ? "folder" : "file") + " name"});
    }
  }
}

// ---------------------------------------------------------------------------
// Pass 2: duplicate keys and nesting depth, on the parser's event stream.
// ---------------------------------------------------------------------------

/// Thrown by the event handler at the first list or map nested deeper than kMaxGraphNesting,
/// which ends the parse there (before yaml-cpp recurses any further).
struct NestingTooDeep {
  YAML::Mark mark;
};

class DuplicateKeyFinder : public YAML::EventHandler {
 public:
  using Report = std::function<void(const YAML::Mark&, std::string)>;
  explicit DuplicateKeyFinder(Report report) : report_(std::move(report)) {}

  void OnDocumentStart(const YAML::Mark&) override { stack_.clear(); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { item(mark, nullptr); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { item(mark, nullptr); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    item(mark, &value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    item(mark, nullptr);
    enter(mark, false);
  }
  void OnSequenceEnd() override { stack_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    item(mark, nullptr);
    enter(mark, true);
  }
  void OnMapEnd() override { stack_.pop_back(); }

 private:
  struct Level {
    bool is_map = false;
    bool expect_key = true;
    std::map<std::string, YAML::Mark> keys;
  };

  void enter(const YAML::Mark& mark, bool is_map) {
    if (static_cast<int>(stack_.size()) >= kMaxGraphNesting) throw NestingTooDeep{mark};
    stack_.push_back(Level{is_map, true, {}});
  }

  // Every item of a map alternates key, value; a container item is toggled when it
  // starts, its own events go to its own level.
  void item(const YAML::Mark& mark, const std::string* scalar) {
    if (stack_.empty() || !stack_.back().is_map) return;
    Level& level = stack_.back();
    if (level.expect_key && scalar) {
      auto [it, inserted] = level.keys.emplace(*scalar, mark);
      if (!inserted)
        report_(mark, "duplicate key '" + *scalar + "' (first defined at line " +
                          std::to_string(it->second.line + 1) + ")");
    }
    level.expect_key = !level.expect_key;
  }

  Report report_;
  std::vector<Level> stack_;
};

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
          out.push_back({b.where, "nodes '" + a.name + "' and '" + b.name + "' both write slot '" + s +
                                      "' and may run at the same time (neither is upstream of the "
                                      "other)"});
        if (b_reads.count(s))
          out.push_back({b.where, "node '" + a.name + "' writes slot '" + s + "' while node '" +
                                      b.name + "' may read it at the same time (neither is upstream "
                                      "of the other)"});
      }
      for (const auto& s : b_writes) {
        if (a_reads.count(s))
          out.push_back({b.where, "node '" + b.name + "' writes slot '" + s + "' while node '" +
                                      a.name + "' may read it at the same time (neither is upstream "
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
    YAML::Node root = parse(text);                    // passes 1 and 2
    read_schema(root);                                // pass 3
    resolve_plugins();                                // pass 4
    read_params();                                    // pass 5
    check_output_files();                             // pass 5, continued
    wire();                                           // pass 6
    GraphConfig graph = build();
    if (wiring_complete_ && contracts_complete_) {    // pass 7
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
      std::istringstream stream(text);
      YAML::Parser parser(stream);
      DuplicateKeyFinder finder(
          [&](const YAML::Mark& m, std::string msg) { error(at(m), std::move(msg)); });
      parser.HandleNextDocument(finder);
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
      error(at(root), "a graph must be a map with keys (name, source, nodes, ...), got " +
                          describe(root));
      fail();
    }
    const auto top = entries(root, "graph");
    check_keys(top, {"name", "description", "threads", "max_in_flight", "plugin_path", "source",
                     "nodes", "sinks"},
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
        error(at(e->value), std::string("'") + key + "' must be a list of nodes, got " + describe(e->value));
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
      error(at(e.value), "'plugin_path' must be a folder or a list of folders, got " + describe(e.value));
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
      error(at(map), n.list_label() + " must be a map (" +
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
        error(at(e->value), context + ": 'params' must be a map of parameter names to values, got " +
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
        error(at(e->value), context + ": 'after' must be a node name or a list of node names, got " +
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
      error(n.plugin_where, "source: plugin '" + n.plugin + "' is a " + to_string(kind) +
                                ", not a source");
    } else if (n.role != Role::kSource && kind == PluginKind::kSource) {
      error(n.plugin_where, n.label() + ": plugin '" + n.plugin +
                                "' is a source; a graph has one, under 'source'");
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
  const ParamSpec* find_param(const PluginSpec& spec, const std::string& name) {
    for (const auto& p : spec.params)
      if (p.name == name) return &p;
    return nullptr;
  }
  std::string unknown_param(const RawNode& n, const std::string& name) {
    for (const auto& [retired, now] : n.spec->retired_params)
      if (retired == name)
        return n.label() + ": parameter '" + name + "' of plugin '" + n.plugin +
               "' was removed: " + now;
    std::vector<std::string> known;
    for (const auto& p : n.spec->params) known.push_back(p.name);
    std::string msg = n.label() + ": unknown parameter '" + name + "'";
    std::string s = suggestion(name, known);
    if (!s.empty()) return msg + s;
    if (known.empty()) return msg + "; plugin '" + n.plugin + "' has no parameters";
    return msg + "; plugin '" + n.plugin + "' has: " + join(known);
  }

  void read_params_of(RawNode& n) {
    n.values = Params::defaults(n.spec->params);
    if (n.params.IsDefined() && n.params.IsMap()) {
      for (const auto& e : entries(n.params, n.label() + " params")) {
        const ParamSpec* p = find_param(*n.spec, e.key);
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
      error(where, "unknown node '" + o.node + "'" + suggestion(o.node, names) + "; nodes: " + join(names));
      return;
    }
    if (!n->spec) return;  // its unknown plugin is reported already
    const ParamSpec* p = find_param(*n->spec, o.param);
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
    dirtflow::check_output_files(writers, diagnostics_);
  }

  // ---- pass 6 ----
  void wire() {
    std::map<std::string, const RawNode*> first;
    for (const auto& n : nodes_) {
      if (!n.has_name) continue;
      if (n.name == kSourceNodeName) {
        error(n.name_where, n.list_label() + ": the name 'source' is reserved for the graph's source");
        wiring_complete_ = false;
        continue;
      }
      if (!is_snake_case(n.name))
        error(n.name_where, n.list_label() + ": node name '" + n.name +
                                "' must be snake_case ([a-z][a-z0-9_]*)");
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
      if (n.role == Role::kNode && n.has_name && !followed.count(n.name)) terminals.push_back(n.name);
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
        error(where, n.label() + ": 'after' names unknown node '" + up + "'" + suggestion(up, others) +
                         "; nodes: " + join(others));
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
            for (auto it = cycle.rbegin(); it != cycle.rend(); ++it) path += " -> " + nodes_[*it].name;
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
  if (in.bad()) throw ConfigError({Diagnostic{{file.string(), 0, 0}, "cannot read the graph file"}});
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

void replace_source_for_input(GraphConfig& graph, const Registry& registry, const fs::path& input,
                              const std::vector<ParamOverride>& overrides) {
  const SourceLocation where{"--input '" + input.string() + "'", 0, 0};
  std::vector<std::string> sources;
  const PluginSpec* chosen = nullptr;
  for (const PluginSpec* spec : registry.all()) {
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
    throw ConfigError({Diagnostic{where, "no source plugin reads '" + input.string() + "'; sources: " +
                                             (sources.empty() ? std::string("none loaded") : join(sources))}});
  }
  const ParamSpec* input_spec = nullptr;
  for (const auto& p : chosen->params)
    if (p.name == chosen->input_param) input_spec = &p;
  if (!input_spec || (input_spec->type != ParamType::kString && input_spec->type != ParamType::kEnum)) {
    throw ConfigError({Diagnostic{where, "source plugin '" + chosen->name + "' accepts '" + input.string() +
                                             "' but declares no string parameter '" +
                                             chosen->input_param + "'"}});
  }

  NodeConfig source;
  source.name = kSourceNodeName;
  source.plugin = chosen->name;
  source.spec = chosen;
  // The same plugin keeps the graph's settings; another starts from its defaults. Either
  // way the `--set source.*` overrides go on top.
  source.params = graph.source.plugin == chosen->name ? graph.source.params : Params::defaults(chosen->params);
  source.where = where;
  std::vector<Diagnostic> errors;
  {
    // The command line's `--set source.*` are meant for whatever reads the input, so they
    // follow it (or fail) whichever plugin that is.
    std::vector<std::string> names;
    for (const auto& p : chosen->params) names.push_back(p.name);
    for (const auto& o : overrides) {
      if (o.node != kSourceNodeName || o.param == chosen->input_param) continue;
      const SourceLocation at{"--set '" + o.text + "'", 0, 0};
      const ParamSpec* spec = nullptr;
      for (const auto& p : chosen->params)
        if (p.name == o.param) spec = &p;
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
  }
  source.params.set(chosen->input_param, input.string());
  if (std::string why = input_spec->check(source.params.at(chosen->input_param)); !why.empty())
    errors.push_back({where, "source '" + chosen->name + "': parameter '" + chosen->input_param + "': " + why});
  // Then the graph with this source goes through the checks a graph file gets: the source
  // plugin's own rules (a bag without a cloud topic), the slots it writes, the run-scoped
  // values it publishes.
  GraphConfig with_input = graph;
  with_input.source = std::move(source);
  if (errors.empty()) {
    try {
      validate_graph(with_input, registry);
    } catch (const ConfigError& e) {
      for (Diagnostic d : e.diagnostics()) {
        if (d.where.file != where.file)  // about another node: say which source made it so
          d.message += " (with source '" + chosen->name + "' chosen for --input)";
        errors.push_back(std::move(d));
      }
    }
  }
  if (!errors.empty()) throw ConfigError(std::move(errors));
  graph = std::move(with_input);
}

}  // namespace dirtflow
