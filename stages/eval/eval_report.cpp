#include "eval/eval_report.h"

#include "io/config_files.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {
namespace {

std::string fmt(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::string EvalParams::validate() const {
  std::string e;
  if (tolerance_cells < 0 || tolerance_cells > 1000) e += "tolerance_cells must be in [0, 1000]; ";
  if (cell_threshold < 1 || cell_threshold > kMaxCellThreshold)
    e += "cell_threshold must be in [1, 100]; ";
  if (!(fixed_dirt_threshold >= 0 && fixed_dirt_threshold <= 1))
    e += "fixed_dirt_threshold must be in [0, 1]; ";
  if (!(target_recall >= 0 && target_recall <= 1)) e += "target_recall must be in [0, 1]; ";
  if (!e.empty()) e.resize(e.size() - 2);
  return e;
}

SceneEval evaluate_scene(SceneEval scene, const std::vector<ThresholdGrids>& maps,
                         const DirtLabels& labels, LabelRaster raster, const EvalParams& params) {
  if (auto e = params.validate(); !e.empty()) throw std::invalid_argument("evaluation: " + e);
  scene.thresholds.clear();
  bool noted_outside = false;
  for (const auto& m : maps) {
    if (m.grid.empty() || m.detections.rows != m.grid.rows || m.detections.cols != m.grid.cols)
      throw std::invalid_argument("evaluation: scene " + scene.name + ": T_d " +
                                  format_double(m.dirt_threshold) + ": grids do not match");
    ThresholdEval t;
    t.dirt_threshold = m.dirt_threshold;
    const cv::Mat gt = rasterise_labels(labels, m.grid, raster);
    t.ipa = cell_curve(m.detections, m.observations, gt, {params.tolerance_cells});
    t.strict = cell_curve(m.detections, m.observations, gt, {0});
    const cv::Mat dirty = dirty_cells(m.detections, m.observations, params.cell_threshold);
    t.objects =
        object_metric(dirty, m.observations, labels, m.grid, raster, {params.tolerance_cells});
    if (!noted_outside && t.objects.counts.outside_grid > 0) {
      std::string names;
      for (const auto& item : t.objects.items)
        if (item.status == ItemStatus::outside_grid)
          names += (names.empty() ? "" : ", ") + item.name;
      scene.notes.push_back(std::to_string(t.objects.counts.outside_grid) +
                            " label(s) outside the grid, not evaluated: " + names);
      noted_outside = true;
    }
    scene.thresholds.push_back(std::move(t));
  }
  scene.counted = true;
  scene.problem.clear();
  return scene;
}

std::size_t GraphEval::fixed_index() const {
  for (std::size_t i = 0; i < dirt_thresholds.size(); ++i)
    if (std::abs(dirt_thresholds[i] - params.fixed_dirt_threshold) < 1e-9) return i;
  throw std::invalid_argument("the fixed T_d " + format_double(params.fixed_dirt_threshold) +
                              " is not in the threshold list");
}

void accumulate(GraphEval& graph) {
  const std::size_t n = graph.dirt_thresholds.size();
  const std::size_t fixed = graph.fixed_index();
  std::vector<GroupEval> groups;
  std::map<std::pair<std::string, std::string>, std::size_t> index;
  auto group = [&](const std::string& kind, const std::string& key) -> std::size_t {
    auto [it, inserted] = index.emplace(std::make_pair(kind, key), groups.size());
    if (inserted) {
      GroupEval g;
      g.kind = kind;
      g.key = key;
      g.ipa.resize(n);
      g.strict.resize(n);
      g.objects.resize(n);
      groups.push_back(std::move(g));
    }
    return it->second;
  };
  group("all", "all");
  for (const auto& s : graph.scenes) {
    if (!s.counted) continue;
    if (s.thresholds.size() != n)
      throw std::invalid_argument("scene " + s.name + ": " + std::to_string(s.thresholds.size()) +
                                  " thresholds evaluated, expected " + std::to_string(n));
    // Indices, not pointers: adding a group may move the others.
    std::vector<std::size_t> targets{group("all", "all")};
    targets.push_back(group("floor", s.floor.empty() ? "unknown" : s.floor));
    // Clean scenes have no items: they are left out of the dirt groups and summed on their own,
    // where only the false alarms say something.
    if (s.dirt != "clean")
      targets.push_back(group("dirt", s.dirt.empty() ? "unknown" : s.dirt));
    else
      targets.push_back(group("clean", "scenes"));
    for (std::size_t gi : targets) {
      GroupEval* g = &groups[gi];
      ++g->scenes;
      g->frames += s.frames_used;
      for (std::size_t i = 0; i < n; ++i) {
        g->ipa[i] += s.thresholds[i].ipa;
        g->strict[i] += s.thresholds[i].strict;
        g->objects[i] += s.thresholds[i].objects.counts;
      }
      for (const auto& item : s.thresholds[fixed].objects.items)
        if (item.status == ItemStatus::missed) g->missed.push_back(s.name + ": " + item.name);
    }
  }
  graph.groups = std::move(groups);
}

std::string curves_csv(const std::vector<GraphEval>& graphs) {
  std::ostringstream o;
  o << "graph,kind,key,metric,dirt_threshold,cell_threshold,tp,fp,tn,fn,recall,precision,f1\n";
  for (const auto& g : graphs)
    for (const auto& grp : g.groups)
      for (std::size_t i = 0; i < g.dirt_thresholds.size(); ++i)
        for (int m = 0; m < 2; ++m) {
          const CellCurve& c = m == 0 ? grp.ipa[i] : grp.strict[i];
          for (int t = 1; t <= kMaxCellThreshold; ++t) {
            const CellCounts& k = c.at(t);
            o << csv_field(g.graph) << ',' << grp.kind << ',' << csv_field(grp.key) << ','
              << (m == 0 ? "ipa" : "strict") << ',' << format_double(g.dirt_thresholds[i]) << ','
              << t << ',' << k.tp << ',' << k.fp << ',' << k.tn << ',' << k.fn << ','
              << fmt(k.recall(), 6) << ',' << fmt(k.precision(), 6) << ',' << fmt(k.f1(), 6)
              << '\n';
          }
        }
  return o.str();
}

std::string objects_csv(const std::vector<GraphEval>& graphs) {
  std::ostringstream o;
  o << "graph,kind,key,dirt_threshold,cell_threshold,items,found,found_fraction,false_alarms,"
       "false_alarms_per_m2,dirty_regions,observed_m2,not_observed,outside_grid\n";
  for (const auto& g : graphs)
    for (const auto& grp : g.groups)
      for (std::size_t i = 0; i < g.dirt_thresholds.size(); ++i) {
        const ObjectCounts& k = grp.objects[i];
        o << csv_field(g.graph) << ',' << grp.kind << ',' << csv_field(grp.key) << ','
          << format_double(g.dirt_thresholds[i]) << ',' << g.params.cell_threshold << ',' << k.items
          << ',' << k.found << ',' << fmt(k.found_fraction(), 4) << ',' << k.false_alarms << ','
          << fmt(k.false_alarms_per_m2(), 4) << ',' << k.dirty_regions << ','
          << fmt(k.observed_m2, 3) << ',' << k.not_observed << ',' << k.outside_grid << '\n';
      }
  return o.str();
}

std::string scenes_csv(const std::vector<GraphEval>& graphs) {
  std::ostringstream o;
  o << "graph,scene,floor,dirt,counted,frames_in,frames_used,ipa_recall,ipa_precision,"
       "items,found,false_alarms,problem,notes\n";
  for (const auto& g : graphs) {
    const std::size_t fixed = g.fixed_index();
    for (const auto& s : g.scenes) {
      o << csv_field(g.graph) << ',' << csv_field(s.name) << ',' << csv_field(s.floor) << ','
        << csv_field(s.dirt) << ',' << (s.counted ? 1 : 0) << ',' << s.frames_in << ','
        << s.frames_used << ',';
      if (s.counted) {
        const ThresholdEval& t = s.thresholds[fixed];
        const CellCounts& k = t.ipa.at(g.params.cell_threshold);
        o << fmt(k.recall(), 4) << ',' << fmt(k.precision(), 4) << ',' << t.objects.counts.items
          << ',' << t.objects.counts.found << ',' << t.objects.counts.false_alarms << ',';
      } else {
        o << ",,,,,";
      }
      std::string notes;
      for (const auto& n : s.notes) notes += (notes.empty() ? "" : "; ") + n;
      o << csv_field(s.problem) << ',' << csv_field(notes) << '\n';
    }
  }
  return o.str();
}

std::string items_csv(const std::vector<GraphEval>& graphs) {
  std::ostringstream o;
  o << "graph,scene,floor,dirt,dirt_threshold,item,x,y,status\n";
  for (const auto& g : graphs) {
    const std::size_t fixed = g.fixed_index();
    for (const auto& s : g.scenes) {
      if (!s.counted) continue;
      for (const auto& item : s.thresholds[fixed].objects.items)
        o << csv_field(g.graph) << ',' << csv_field(s.name) << ',' << csv_field(s.floor) << ','
          << csv_field(s.dirt) << ',' << format_double(g.dirt_thresholds[fixed]) << ','
          << csv_field(item.name) << ',' << fmt(item.centre.x(), 4) << ','
          << fmt(item.centre.y(), 4) << ',' << to_string(item.status) << '\n';
    }
  }
  return o.str();
}

namespace {

nlohmann::json counts_json(const CellCounts& k) {
  return {{"tp", k.tp}, {"fp", k.fp},           {"tn", k.tn},
          {"fn", k.fn}, {"recall", k.recall()}, {"precision", k.precision()}};
}
nlohmann::json curve_json(const CellCurve& c) {
  nlohmann::json a = nlohmann::json::array();
  for (int t = 1; t <= kMaxCellThreshold; ++t) a.push_back(counts_json(c.at(t)));
  return a;
}
nlohmann::json objects_json(const ObjectCounts& k) {
  return {{"items", k.items},
          {"found", k.found},
          {"found_fraction", k.found_fraction()},
          {"false_alarms", k.false_alarms},
          {"false_alarms_per_m2", k.false_alarms_per_m2()},
          {"dirty_regions", k.dirty_regions},
          {"observed_m2", k.observed_m2},
          {"not_observed", k.not_observed},
          {"outside_grid", k.outside_grid}};
}
nlohmann::json point_json(const std::optional<CurvePoint>& p) {
  if (!p) return nullptr;
  return {{"cell_threshold", p->cell_threshold},
          {"recall", p->recall},
          {"precision", p->precision},
          {"f1", p->f1}};
}

}  // namespace

std::string eval_json(const std::vector<GraphEval>& graphs) {
  nlohmann::json root = nlohmann::json::array();
  for (const auto& g : graphs) {
    nlohmann::json jg;
    jg["graph"] = g.graph;
    jg["dirt_thresholds"] = g.dirt_thresholds;
    jg["fixed_dirt_threshold"] = g.params.fixed_dirt_threshold;
    jg["cell_threshold"] = g.params.cell_threshold;
    jg["tolerance_cells"] = g.params.tolerance_cells;
    jg["curve_index"] = "curves are arrays of 100 points, T_c = 1 ... 100 %";
    const std::size_t fixed = g.fixed_index();
    for (const auto& grp : g.groups) {
      nlohmann::json j;
      j["kind"] = grp.kind;
      j["key"] = grp.key;
      j["scenes"] = grp.scenes;
      j["frames"] = grp.frames;
      j["missed_at_fixed_threshold"] = grp.missed;
      const std::size_t best = closest_to_corner(grp.ipa);
      j["best_dirt_threshold"] = g.dirt_thresholds[best];
      j["fixed"] = {
          {"ipa_at_operating", point_json(curve_point(grp.ipa[fixed], g.params.cell_threshold))},
          {"ipa_precision_at_recall",
           point_json(precision_at_recall(grp.ipa[fixed], g.params.target_recall))},
          {"ipa_best_f1", point_json(best_f1(grp.ipa[fixed]))},
          {"strict_precision_at_recall",
           point_json(precision_at_recall(grp.strict[fixed], g.params.target_recall))},
          {"strict_best_f1", point_json(best_f1(grp.strict[fixed]))},
          {"objects", objects_json(grp.objects[fixed])}};
      for (std::size_t i = 0; i < g.dirt_thresholds.size(); ++i)
        j["per_threshold"].push_back({{"dirt_threshold", g.dirt_thresholds[i]},
                                      {"ipa", curve_json(grp.ipa[i])},
                                      {"strict", curve_json(grp.strict[i])},
                                      {"objects", objects_json(grp.objects[i])}});
      jg["groups"].push_back(std::move(j));
    }
    for (const auto& s : g.scenes) {
      nlohmann::json j{{"name", s.name},           {"floor", s.floor},
                       {"dirt", s.dirt},           {"counted", s.counted},
                       {"problem", s.problem},     {"notes", s.notes},
                       {"frames_in", s.frames_in}, {"frames_used", s.frames_used}};
      for (const auto& t : s.thresholds) {
        nlohmann::json items = nlohmann::json::array();
        for (const auto& it : t.objects.items)
          items.push_back({{"name", it.name},
                           {"x", it.centre.x()},
                           {"y", it.centre.y()},
                           {"status", to_string(it.status)}});
        j["per_threshold"].push_back({{"dirt_threshold", t.dirt_threshold},
                                      {"ipa", curve_json(t.ipa)},
                                      {"strict", curve_json(t.strict)},
                                      {"objects", objects_json(t.objects.counts)},
                                      {"items", std::move(items)}});
      }
      jg["scenes"].push_back(std::move(j));
    }
    root.push_back(std::move(jg));
  }
  // replace: a scene path that is not UTF-8 must not lose the whole report.
  return root.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

namespace {

std::string pr(const std::optional<CurvePoint>& p, bool recall_first = false) {
  if (!p) return "not reached";
  return recall_first ? fmt(p->recall, 2) + " (P " + fmt(p->precision, 2) + ", T_c " +
                            std::to_string(p->cell_threshold) + ")"
                      : fmt(p->precision, 2) + " (T_c " + std::to_string(p->cell_threshold) + ")";
}

}  // namespace

std::string summary_markdown(const std::vector<GraphEval>& graphs) {
  std::ostringstream o;
  o << "# dirtflow eval summary\n\n";
  if (graphs.empty()) return o.str();
  const EvalParams& p0 = graphs.front().params;
  o << "Cell metric: the 2012 IPA tool's (T_c = 1 ... 100 %, +-" << p0.tolerance_cells
    << " cells for TP/FP, none for FN, unobserved cells skipped) and strict (tolerance 0). "
    << "Operating point: the fixed T_d and T_c of each graph (first graph: T_d = "
    << format_double(p0.fixed_dirt_threshold) << ", T_c = " << p0.cell_threshold
    << " %). Objects: an item is found when a dirty cell at "
    << "the operating point lies within " << p0.tolerance_cells
    << " cells of its footprint; a false alarm is a dirty region near no item.\n\n";

  if (graphs.size() > 1) {
    o << "## Comparison (all counted scenes, fixed T_d)\n\n"
      << "| graph | T_d, T_c | scenes | frames | IPA R | IPA P | IPA P @ R "
      << fmt(p0.target_recall * 100, 0) << " % | IPA R @ best F1 | strict P @ R "
      << fmt(p0.target_recall * 100, 0)
      << " % | strict R @ best F1 | items found | false alarms / m^2 |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& g : graphs) {
      const std::size_t f = g.fixed_index();
      const GroupEval& a = g.groups.front();
      const CurvePoint op = curve_point(a.ipa[f], g.params.cell_threshold);
      o << "| " << g.graph << " | " << format_double(g.dirt_thresholds[f]) << ", "
        << g.params.cell_threshold << " % | " << a.scenes << " | " << a.frames << " | "
        << fmt(op.recall, 3) << " | " << fmt(op.precision, 3) << " | "
        << pr(precision_at_recall(a.ipa[f], g.params.target_recall)) << " | "
        << pr(best_f1(a.ipa[f]), true) << " | "
        << pr(precision_at_recall(a.strict[f], g.params.target_recall)) << " | "
        << pr(best_f1(a.strict[f]), true) << " | " << a.objects[f].found << "/"
        << a.objects[f].items << " (" << fmt(100 * a.objects[f].found_fraction(), 1) << " %) | "
        << fmt(a.objects[f].false_alarms_per_m2(), 3) << " |\n";
    }
    o << "\n";
  }

  for (const auto& g : graphs) {
    const std::size_t f = g.fixed_index();
    int counted = 0, failed = 0;
    std::uint64_t frames = 0;
    for (const auto& s : g.scenes) {
      if (s.counted)
        ++counted, frames += s.frames_used;
      else
        ++failed;
    }
    o << "## " << g.graph << "\n\n"
      << "Fixed T_d = " << format_double(g.dirt_thresholds[f])
      << ", T_c = " << g.params.cell_threshold << " %. " << counted << " of " << g.scenes.size()
      << " scenes counted, " << frames << " frames mapped.\n\n";
    if (failed > 0) {
      o << "Scenes not counted:\n\n";
      for (const auto& s : g.scenes)
        if (!s.counted) o << "- " << s.name << ": " << s.problem << "\n";
      o << "\n";
    }
    bool any_notes = false;
    for (const auto& s : g.scenes)
      for (const auto& n : s.notes) {
        if (!any_notes) o << "Notes:\n\n";
        any_notes = true;
        o << "- " << s.name << ": " << n << "\n";
      }
    if (any_notes) o << "\n";

    o << "| group | scenes | IPA R | IPA P | IPA P @ R " << fmt(g.params.target_recall * 100, 0)
      << " % | IPA R @ best F1 | strict P @ R " << fmt(g.params.target_recall * 100, 0)
      << " % | strict R @ best F1 | items found | false alarms / m^2 | best T_d (dist. to (1,1)) |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& grp : g.groups) {
      const CurvePoint op = curve_point(grp.ipa[f], g.params.cell_threshold);
      const std::size_t best = closest_to_corner(grp.ipa);
      const std::string label = grp.kind == "all" ? "**all**" : grp.kind + " " + grp.key;
      o << "| " << label << " | " << grp.scenes << " | " << fmt(op.recall, 3) << " | "
        << fmt(op.precision, 3) << " | "
        << pr(precision_at_recall(grp.ipa[f], g.params.target_recall)) << " | "
        << pr(best_f1(grp.ipa[f]), true) << " | "
        << pr(precision_at_recall(grp.strict[f], g.params.target_recall)) << " | "
        << pr(best_f1(grp.strict[f]), true) << " | " << grp.objects[f].found << "/"
        << grp.objects[f].items << " | " << fmt(grp.objects[f].false_alarms_per_m2(), 3) << " | "
        << format_double(g.dirt_thresholds[best]) << " ("
        << fmt(distance_to_corner(grp.ipa[best]), 3) << ") |\n";
    }
    o << "\n";
    const GroupEval& all = g.groups.front();
    if (!all.missed.empty()) {
      o << "Items missed at the fixed T_d (" << all.missed.size() << "):\n\n";
      for (const auto& m : all.missed) o << "- " << m << "\n";
      o << "\n";
    }
  }
  return o.str();
}

}  // namespace dirtflow::stages
