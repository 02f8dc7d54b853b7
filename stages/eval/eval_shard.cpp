#include "eval/eval_shard.h"

#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace dirtflow::stages {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "dirtflow eval shard";
constexpr int kFormatVersion = 1;

// ---- lossless values --------------------------------------------------------------------

bool valid_utf8(const std::string& s) {
  try {
    (void)json(s).dump();
    return true;
  } catch (const json::type_error&) {
    return false;
  }
}

json text_json(const std::string& s) {
  if (valid_utf8(s)) return s;
  static const char* kHex = "0123456789abcdef";
  std::string hex;
  for (unsigned char c : s) hex += std::string{kHex[c >> 4], kHex[c & 15]};
  return json{{"hex", hex}};
}

json real_json(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;  // nlohmann writes the shortest text that reads back exactly
}

// Reads field `key` of `j`, naming `where` + key on a missing field or a wrong type.
class Reader {
 public:
  Reader(const json& j, std::string where) : j_(j), where_(std::move(where)) {
    if (!j_.is_object()) fail("", "expected an object");
  }
  const json& at(const std::string& key) const {
    auto it = j_.find(key);
    if (it == j_.end()) fail(key, "missing");
    return *it;
  }
  std::string text(const std::string& key) const { return text_of(at(key), key); }
  double real(const std::string& key) const { return real_of(at(key), key); }
  bool boolean(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_boolean()) fail(key, "expected true or false");
    return v.get<bool>();
  }
  template <class T>
  T integer(const std::string& key) const {
    return integer_of<T>(at(key), key);
  }
  const json& array(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_array()) fail(key, "expected a list");
    return v;
  }
  std::string path(const std::string& key) const { return where_ + (key.empty() ? "" : "." + key); }

  std::string text_of(const json& v, const std::string& key) const {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_object() && v.size() == 1 && v.contains("hex") && v["hex"].is_string()) {
      const std::string hex = v["hex"].get<std::string>();
      if (hex.size() % 2 != 0) fail(key, "odd number of hex digits");
      std::string out;
      for (std::size_t i = 0; i < hex.size(); i += 2) {
        int byte = 0;
        for (int k = 0; k < 2; ++k) {
          const char c = hex[i + k];
          const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
          if (d < 0) fail(key, "not a hex digit: '" + std::string(1, c) + "'");
          byte = byte * 16 + d;
        }
        out += char(byte);
      }
      return out;
    }
    fail(key, "expected text");
  }
  double real_of(const json& v, const std::string& key) const {
    if (v.is_number()) return v.get<double>();
    if (v == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (v == "inf") return std::numeric_limits<double>::infinity();
    if (v == "-inf") return -std::numeric_limits<double>::infinity();
    fail(key, "expected a number");
  }
  template <class T>
  T integer_of(const json& v, const std::string& key) const {
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u <= std::uint64_t(std::numeric_limits<T>::max())) return T(u);
    } else if (v.is_number_integer()) {
      const auto i = v.get<std::int64_t>();
      if (std::numeric_limits<T>::is_signed ? i >= std::int64_t(std::numeric_limits<T>::min()) &&
                                                  i <= std::int64_t(std::numeric_limits<T>::max())
                                            : i >= 0)
        return T(i);
    } else {
      fail(key, "expected an integer");
    }
    fail(key, "integer out of range: " + v.dump());
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::invalid_argument(path(key) + ": " + what);
  }

 private:
  const json& j_;
  std::string where_;
};

// The four counts of a curve, each as a list over T_c = 1 ... 100 %.
constexpr std::pair<const char*, std::int64_t CellCounts::*> kCountFields[] = {
    {"tp", &CellCounts::tp},
    {"fp", &CellCounts::fp},
    {"tn", &CellCounts::tn},
    {"fn", &CellCounts::fn}};

json curve_json(const CellCurve& c) {
  json out = json::object();
  for (const auto& [field, member] : kCountFields) {
    json a = json::array();
    for (const CellCounts& k : c.counts) a.push_back(k.*member);
    out[field] = std::move(a);
  }
  return out;
}

CellCurve curve_from(const json& j, const std::string& where) {
  const Reader r(j, where);
  CellCurve c;
  for (const auto& [field, member] : kCountFields) {
    const json& a = r.array(field);
    if (a.size() != std::size_t(kMaxCellThreshold))
      r.fail(field,
             std::to_string(a.size()) + " entries, expected " + std::to_string(kMaxCellThreshold));
    for (int t = 0; t < kMaxCellThreshold; ++t)
      c.counts[t].*member =
          r.integer_of<std::int64_t>(a[t], std::string(field) + "[" + std::to_string(t) + "]");
  }
  return c;
}

ItemStatus status_from(const std::string& s, const Reader& r) {
  for (ItemStatus st :
       {ItemStatus::found, ItemStatus::missed, ItemStatus::not_observed, ItemStatus::outside_grid})
    if (to_string(st) == s) return st;
  r.fail("status", "unknown item status '" + s + "'");
}

// The first differences between two JSON values, as "path: a vs b".
void differences(const json& a, const json& b, const std::string& path,
                 std::vector<std::string>& out, std::size_t max) {
  if (out.size() >= max || a == b) return;
  auto shown = [](const json& v) {
    std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
    return s.size() > 80 ? s.substr(0, 77) + "..." : s;
  };
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      if (!b.contains(k))
        out.push_back(path + "." + k + ": only in the first");
      else
        differences(v, b[k], path + "." + k, out, max);
      if (out.size() >= max) return;
    }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k) && out.size() < max)
        out.push_back(path + "." + k + ": only in the second");
    return;
  }
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) {
      out.push_back(path + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) +
                    " entries");
    }
    for (std::size_t i = 0; i < std::min(a.size(), b.size()) && out.size() < max; ++i)
      differences(a[i], b[i], path + "[" + std::to_string(i) + "]", out, max);
    return;
  }
  out.push_back(path + ": " + shown(a) + " vs " + shown(b));
}

json graph_json(const ShardGraph& g) {
  json t = json::array();
  for (double d : g.dirt_thresholds) t.push_back(real_json(d));
  return {{"name", text_json(g.name)},
          {"dirt_thresholds", t},
          {"tolerance_cells", g.params.tolerance_cells},
          {"cell_threshold", g.params.cell_threshold},
          {"fixed_dirt_threshold", real_json(g.params.fixed_dirt_threshold)},
          {"target_recall", real_json(g.params.target_recall)}};
}

ShardGraph graph_from(const json& j, const std::string& where) {
  const Reader r(j, where);
  ShardGraph g;
  g.name = r.text("name");
  const json& t = r.array("dirt_thresholds");
  for (std::size_t i = 0; i < t.size(); ++i)
    g.dirt_thresholds.push_back(r.real_of(t[i], "dirt_thresholds[" + std::to_string(i) + "]"));
  g.params.tolerance_cells = r.integer<int>("tolerance_cells");
  g.params.cell_threshold = r.integer<int>("cell_threshold");
  g.params.fixed_dirt_threshold = r.real("fixed_dirt_threshold");
  g.params.target_recall = r.real("target_recall");
  return g;
}

std::string task_name(const ShardFile& f, std::size_t g, std::size_t s) {
  return (s < f.scenes.size() ? f.scenes[s] : "scene #" + std::to_string(s)) + " of " +
         (g < f.graphs.size() ? f.graphs[g].name : "graph #" + std::to_string(g));
}

std::string listed(const std::vector<std::string>& names, std::size_t max = 12) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < max; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > max) out += " and " + std::to_string(names.size() - max) + " more";
  return out;
}

std::string label(const ShardFile& f) { return f.source + " (shard " + f.shard.str() + ")"; }

}  // namespace

// ---- scene results ------------------------------------------------------------------------

json scene_eval_json(const SceneEval& s) {
  json notes = json::array();
  for (const auto& n : s.notes) notes.push_back(text_json(n));
  json thresholds = json::array();
  for (const ThresholdEval& t : s.thresholds) {
    const ObjectCounts& k = t.objects.counts;
    json items = json::array();
    for (const ItemResult& it : t.objects.items)
      items.push_back({{"name", text_json(it.name)},
                       {"x", real_json(it.centre.x())},
                       {"y", real_json(it.centre.y())},
                       {"status", to_string(it.status)}});
    thresholds.push_back({{"dirt_threshold", real_json(t.dirt_threshold)},
                          {"ipa", curve_json(t.ipa)},
                          {"strict", curve_json(t.strict)},
                          {"objects",
                           {{"items", k.items},
                            {"found", k.found},
                            {"not_observed", k.not_observed},
                            {"outside_grid", k.outside_grid},
                            {"dirty_regions", k.dirty_regions},
                            {"false_alarms", k.false_alarms},
                            {"observed_m2", real_json(k.observed_m2)}}},
                          {"items", std::move(items)}});
  }
  return {{"name", text_json(s.name)},          {"floor", text_json(s.floor)},
          {"dirt", text_json(s.dirt)},          {"counted", s.counted},
          {"problem", text_json(s.problem)},    {"notes", std::move(notes)},
          {"frames_in", s.frames_in},           {"frames_used", s.frames_used},
          {"thresholds", std::move(thresholds)}};
}

SceneEval scene_eval_from_json(const json& j) {
  const Reader r(j, "scene");
  SceneEval s;
  s.name = r.text("name");
  const Reader named(j, "scene " + s.name);
  s.floor = named.text("floor");
  s.dirt = named.text("dirt");
  s.counted = named.boolean("counted");
  s.problem = named.text("problem");
  const json& notes = named.array("notes");
  for (std::size_t i = 0; i < notes.size(); ++i)
    s.notes.push_back(named.text_of(notes[i], "notes[" + std::to_string(i) + "]"));
  s.frames_in = named.integer<std::uint64_t>("frames_in");
  s.frames_used = named.integer<std::uint64_t>("frames_used");
  const json& thresholds = named.array("thresholds");
  for (std::size_t i = 0; i < thresholds.size(); ++i) {
    const std::string where = named.path("thresholds[" + std::to_string(i) + "]");
    const Reader tr(thresholds[i], where);
    ThresholdEval t;
    t.dirt_threshold = tr.real("dirt_threshold");
    t.ipa = curve_from(tr.at("ipa"), tr.path("ipa"));
    t.strict = curve_from(tr.at("strict"), tr.path("strict"));
    const Reader o(tr.at("objects"), tr.path("objects"));
    ObjectCounts& k = t.objects.counts;
    k.items = o.integer<int>("items");
    k.found = o.integer<int>("found");
    k.not_observed = o.integer<int>("not_observed");
    k.outside_grid = o.integer<int>("outside_grid");
    k.dirty_regions = o.integer<int>("dirty_regions");
    k.false_alarms = o.integer<int>("false_alarms");
    k.observed_m2 = o.real("observed_m2");
    const json& items = tr.array("items");
    for (std::size_t n = 0; n < items.size(); ++n) {
      const Reader ir(items[n], tr.path("items[" + std::to_string(n) + "]"));
      ItemResult item;
      item.name = ir.text("name");
      item.centre = {ir.real("x"), ir.real("y")};
      item.status = status_from(ir.text("status"), ir);
      t.objects.items.push_back(std::move(item));
    }
    s.thresholds.push_back(std::move(t));
  }
  return s;
}

// ---- shards -----------------------------------------------------------------------------

std::string ShardSpec::str() const { return std::to_string(index) + "/" + std::to_string(count); }

ShardSpec parse_shard(const std::string& text) {
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("--shard: '" + text + "' is not K/N (for example 2/8)");
    return std::stoi(s);
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos)
    throw std::invalid_argument("--shard: '" + text + "' is not K/N (for example 2/8)");
  ShardSpec s{number(text.substr(0, slash)), number(text.substr(slash + 1))};
  if (s.count < 1 || s.count > 100000 || s.index < 1 || s.index > s.count)
    throw std::invalid_argument("--shard: '" + text + "': need 1 <= K <= N <= 100000");
  return s;
}

std::pair<std::size_t, std::size_t> shard_range(const ShardSpec& shard, std::size_t task_count) {
  const auto n = std::size_t(shard.count), k = std::size_t(shard.index);
  return {(k - 1) * task_count / n, k * task_count / n};
}

int shard_of_task(std::size_t task, std::size_t task_count, int count) {
  for (int k = 1; k <= count; ++k) {
    const auto [first, last] = shard_range({k, count}, task_count);
    if (task >= first && task < last) return k;
  }
  return 0;
}

std::string shard_json(const ShardFile& f) {
  json graphs = json::array(), scenes = json::array(), tasks = json::array();
  for (const auto& g : f.graphs) graphs.push_back(graph_json(g));
  for (const auto& s : f.scenes) scenes.push_back(text_json(s));
  for (const auto& t : f.tasks)
    tasks.push_back(
        {{"graph", t.graph}, {"scene", t.scene}, {"result", scene_eval_json(t.result)}});
  json root{{"format", kFormat},
            {"version", kFormatVersion},
            {"shard", {{"index", f.shard.index}, {"count", f.shard.count}}},
            {"study", f.study},
            {"graphs", std::move(graphs)},
            {"scenes", std::move(scenes)},
            {"tasks", std::move(tasks)}};
  // Every text of ours is valid UTF-8 (text_json); `replace` only guards the study's.
  return root.dump(1, ' ', false, json::error_handler_t::replace) + "\n";
}

ShardFile read_shard_json(const std::string& text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(source + ": not a shard file (not JSON: " + e.what() + ")");
  }
  if (!root.is_object() || root.value("format", json()) != kFormat)
    throw std::invalid_argument(source + ": not a dirtflow eval shard file (no \"format\": \"" +
                                kFormat + "\")");
  if (root.value("version", json()) != kFormatVersion)
    throw std::invalid_argument(source + ": shard file version " +
                                root.value("version", json()).dump() +
                                ", this dirtflow reads version " + std::to_string(kFormatVersion));
  try {
    const Reader r(root, "shard file");
    ShardFile f;
    f.source = source;
    const Reader sr(r.at("shard"), "shard");
    f.shard.index = sr.integer<int>("index");
    f.shard.count = sr.integer<int>("count");
    if (f.shard.count < 1 || f.shard.index < 1 || f.shard.index > f.shard.count)
      sr.fail("", "not a shard K/N: " + f.shard.str());
    f.study = r.at("study");
    const json& graphs = r.array("graphs");
    for (std::size_t i = 0; i < graphs.size(); ++i)
      f.graphs.push_back(graph_from(graphs[i], "graphs[" + std::to_string(i) + "]"));
    const json& scenes = r.array("scenes");
    for (std::size_t i = 0; i < scenes.size(); ++i)
      f.scenes.push_back(r.text_of(scenes[i], "scenes[" + std::to_string(i) + "]"));
    const json& tasks = r.array("tasks");
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const Reader tr(tasks[i], "tasks[" + std::to_string(i) + "]");
      ShardTask t;
      t.graph = tr.integer<std::size_t>("graph");
      t.scene = tr.integer<std::size_t>("scene");
      t.result = scene_eval_from_json(tr.at("result"));
      f.tasks.push_back(std::move(t));
    }
    return f;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
}

// ---- merge ------------------------------------------------------------------------------

namespace {
std::string joined(const std::vector<std::string>& problems) {
  std::string out;
  for (const auto& p : problems) out += (out.empty() ? "" : "\n") + p;
  return out;
}
}  // namespace

MergeError::MergeError(std::vector<std::string> problems)
    : std::runtime_error(joined(problems)), problems_(std::move(problems)) {}

std::vector<GraphEval> merge_shards(const std::vector<ShardFile>& shards) {
  if (shards.empty()) throw MergeError({"no shard files given"});
  std::vector<std::string> problems;
  const ShardFile& first = shards.front();

  // One study: the same split, the same graphs, scenes and identity.
  for (std::size_t i = 1; i < shards.size(); ++i) {
    const ShardFile& f = shards[i];
    if (f.shard.count != first.shard.count)
      problems.push_back(label(f) + " and " + label(first) +
                         " split the study into different numbers of shards");
    std::vector<std::string> diff;
    differences(first.study, f.study, "study", diff, 4);
    json ga = json::array(), gb = json::array();
    for (const auto& g : first.graphs) ga.push_back(graph_json(g));
    for (const auto& g : f.graphs) gb.push_back(graph_json(g));
    differences(ga, gb, "graphs", diff, 6);
    json sa = json::array(), sb = json::array();
    for (const auto& s : first.scenes) sa.push_back(text_json(s));
    for (const auto& s : f.scenes) sb.push_back(text_json(s));
    differences(sa, sb, "scenes", diff, 8);
    if (!diff.empty())
      problems.push_back(label(f) + " belongs to another study than " + label(first) + ": " +
                         listed(diff));
  }
  if (!problems.empty()) throw MergeError(problems);

  // Each shard once.
  const int count = first.shard.count;
  std::map<int, std::size_t> by_index;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    auto [it, inserted] = by_index.emplace(shards[i].shard.index, i);
    if (!inserted)
      problems.push_back("shard " + shards[i].shard.str() +
                         " given twice: " + shards[it->second].source + " and " + shards[i].source);
  }
  if (!problems.empty()) throw MergeError(problems);

  // Each task once, in the shard it belongs to; none missing.
  const std::size_t G = first.graphs.size(), S = first.scenes.size(), T = G * S;
  std::vector<long> owner(T, -1);
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const ShardFile& f = shards[i];
    const auto [lo, hi] = shard_range(f.shard, T);
    for (const ShardTask& t : f.tasks) {
      if (t.graph >= G || t.scene >= S) {
        problems.push_back(label(f) + ": task (graph " + std::to_string(t.graph) + ", scene " +
                           std::to_string(t.scene) + ") is not in the study (" + std::to_string(G) +
                           " graphs, " + std::to_string(S) + " scenes)");
        continue;
      }
      const std::size_t task = t.scene * G + t.graph;
      if (task < lo || task >= hi)
        problems.push_back(
            label(f) + " holds " + task_name(f, t.graph, t.scene) + ", which belongs to shard " +
            std::to_string(shard_of_task(task, T, count)) + "/" + std::to_string(count));
      if (t.result.name != first.scenes[t.scene])
        problems.push_back(label(f) + ": the result for " + task_name(f, t.graph, t.scene) +
                           " is named '" + t.result.name + "'");
      if (owner[task] >= 0)
        problems.push_back(task_name(f, t.graph, t.scene) + " is in both " +
                           shards[std::size_t(owner[task])].source + " and " + f.source);
      else
        owner[task] = long(i);
    }
  }
  std::map<int, std::vector<std::string>> missing;  // shard -> its missing tasks
  for (std::size_t task = 0; task < T; ++task)
    if (owner[task] < 0)
      missing[shard_of_task(task, T, count)].push_back(task_name(first, task % G, task / G));
  for (const auto& [k, names] : missing) {
    const std::string shard = std::to_string(k) + "/" + std::to_string(count);
    auto given = by_index.find(k);
    if (given == by_index.end())
      problems.push_back("shard " + shard + " is missing (no file given for it): its " +
                         std::to_string(names.size()) + " task(s) " + listed(names));
    else
      problems.push_back(label(shards[given->second]) + " lacks " + std::to_string(names.size()) +
                         " of its task(s): " + listed(names));
  }
  if (!problems.empty()) throw MergeError(problems);

  std::vector<GraphEval> graphs(G);
  for (std::size_t g = 0; g < G; ++g) {
    graphs[g].graph = first.graphs[g].name;
    graphs[g].dirt_thresholds = first.graphs[g].dirt_thresholds;
    graphs[g].params = first.graphs[g].params;
    graphs[g].scenes.resize(S);
  }
  for (const ShardFile& f : shards)
    for (const ShardTask& t : f.tasks) graphs[t.graph].scenes[t.scene] = t.result;
  return graphs;
}

}  // namespace dirtflow::stages
