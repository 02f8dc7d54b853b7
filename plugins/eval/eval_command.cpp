// `dirtflow eval`: the paper's test framework (docs/algorithm.md section 7).
//
//   dirtflow eval [--graph graphs/default.yaml] [--compare g1.yaml g2.yaml ...]
//                 (--input index|folder|bag ... | --synthetic [--floors a,b] [--groups x,y]
//                  [--frames N] [--seeds 1,2])
//                 --out DIR [--thresholds 0.10,0.15,...] [--fixed-threshold 0.15] [--jobs N]
//                 [--threads N] [--set node.param=v ...] [--sweep node.param=v1,v2,... ...]
//                 [--shard K/N] [--separate-reads]
//   dirtflow eval merge SHARD_DIR... --out DIR [--no-plots]
//
// Per graph, the dirt_threshold and dirt_map nodes are replaced by one multi_threshold_map
// node configured from their parameters and the T_d list, sinks are dropped, and the graph
// runs once per scene (in parallel, --jobs scenes at a time). The variants of a scene whose
// sources are the same run side by side on one read of it (FrameTee: each frame read and
// decoded once, at most kReadOnceWindow frames held), unless --separate-reads. The fixed T_d is
// each graph's own dirt_threshold unless --fixed-threshold names one (it is added to the sweep).
// Per scene and T_d the metrics of stages/eval; outputs in --out: curves.csv, objects.csv,
// scenes.csv, items.csv, eval.json, summary.md, <graph>/<scene>/*.map (the 2012 files),
// <graph>/<scene>/map.png, and the plots (plots/*.png, drawn by plot_eval.py with
// python3-matplotlib).
//
// --sweep makes graph variants without editing a graph file: every combination of the values
// of every --sweep (crossed, the first one slowest), each loaded and validated like a --set,
// named `<graph>[node.param=v,...]`. The study is the (variant, scene) tasks; --shard K/N runs
// block K of N of them (stages/eval/eval_shard.h) and writes only eval_shard.json (every
// scene's counters, and the study's identity: the graph files' content hashes, --set,
// --sweep, the T_d list, the scenes, the tool's version and build ids) plus the scenes' map
// files; `eval merge` checks the shards make one whole study and writes what one run writes.
// A shard whose scenes were all counted exits 0 once its file is written; one with a scene not
// counted (a bag that cannot be read, a folder that cannot be written) writes the same content
// as eval_shard.incomplete.json instead, names the scenes and exits 1, so that a batch
// scheduler marks it failed, its "after ok" merge does not run, and a resubmission of the
// shards without eval_shard.json runs it again.
#include <dirtflow/frame_tee.h>
#include <dirtflow/graph.h>
#include <dirtflow/graph_edit.h>
#include <dirtflow/log.h>
#include <dirtflow/output_lock.h>
#include <dirtflow/plugin_loader.h>
#include <dirtflow/runner.h>

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <elf.h>
#include <link.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "common/dirt_blob_params.h"
#include "common/dirt_map_params.h"
#include "common/plugin_support.h"
#include "common/slots.h"
#include "eval/eval_report.h"
#include "eval/eval_shard.h"
#include "io/atomic_file.h"
#include "io/config_files.h"
#include "io/database_index.h"
#include "io/labels.h"
#include "io/map_writers.h"
#include "mosaic/map_picture.h"
#include "multi_threshold_map.h"
#include "synth/photo_floors.h"

namespace dirtflow::plugins {

extern const char* const kPlotScript;  // plot_eval.py, embedded at build time

namespace {

namespace fs = std::filesystem;

constexpr int kOk = 0, kFailure = 1, kUsage = 2;

struct SceneJob {
  std::string name;       ///< also its folder <out>/<graph>/<name>: unique among the scenes
  std::string base_name;  ///< the name it was given, when a repeat made `name` "<base>-2"
  bool synthetic = false;
  std::string floor, dirt;
  long long seed = 1;
  long long frames = 0;                     ///< 0 = the source's default
  std::optional<stages::PhotoFloor> photo;  ///< synthetic on a photographic floor texture
  fs::path path;                            ///< input
  std::optional<stages::IndexEntry> entry;  ///< from an index
  std::string problem;                      ///< known before running (missing scene)
};

struct EvalGraph {
  GraphConfig config;  ///< with multi_threshold_map, no sinks
  stages::GraphEval eval;
  stages::LabelRaster raster = stages::LabelRaster::filled;
  std::vector<ParamOverride> overrides;  ///< --set and the variant's --sweep values
};

// One --sweep: a parameter and its values.
struct Sweep {
  std::string arg;  ///< the whole argument, for messages
  std::string key;  ///< node.param
  std::vector<std::string> values;
};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<double> parse_thresholds(const std::string& text) {
  std::vector<double> out;
  // split_list drops empty items; a list with one ("0.1,,0.2") is a typo, not two thresholds.
  if (text.find(",,") != std::string::npos ||
      (!text.empty() && (text.front() == ',' || text.back() == ',')))
    throw std::invalid_argument("--thresholds: empty entry in '" + text + "'");
  for (const auto& s : split_list(text)) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || !(v >= 0 && v <= 1))
      throw std::invalid_argument("--thresholds: '" + s + "' is not a number in [0, 1]");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument("--thresholds: empty list");
  return out;
}

// "node.param=v1,v2,...": the values split at commas outside brackets, so that a list value
// ("grid_origin=[0, 1],[2, 3]") stays whole.
Sweep parse_sweep(const std::string& arg) {
  Sweep sw;
  sw.arg = arg;
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || arg.substr(0, eq).find('.') == std::string::npos)
    throw std::invalid_argument("--sweep '" + arg + "': expected node.param=v1,v2,...");
  sw.key = arg.substr(0, eq);
  const std::string list = arg.substr(eq + 1);
  std::string item;
  int depth = 0;
  auto flush = [&] {
    const auto a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
    const std::string v = a == std::string::npos ? std::string() : item.substr(a, b - a + 1);
    if (v.empty()) throw std::invalid_argument("--sweep '" + arg + "': empty value");
    if (std::find(sw.values.begin(), sw.values.end(), v) != sw.values.end())
      throw std::invalid_argument("--sweep '" + arg + "': value '" + v + "' given twice");
    sw.values.push_back(v);
    item.clear();
  };
  for (char c : list) {
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0)
      flush();
    else
      item += c;
  }
  flush();
  return sw;
}

std::string fnv1a64(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string file_hash(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read " + file.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return fnv1a64(ss.str());
}

// The GNU build id of the dirtflow program and of every libdirtflow* library loaded (core and
// plugins): two shards of one study must run the same code, and a build id changes with it.
nlohmann::json build_ids() {
  std::map<std::string, std::string> ids;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) -> int {
        const std::string path = info->dlpi_name ? info->dlpi_name : "";
        std::string name = path.empty() ? "dirtflow" : fs::path(path).filename().string();
        if (!path.empty() && name.rfind("libdirtflow", 0) != 0) return 0;
        if (path.empty()) {  // the program itself: name it after its file
          std::error_code ec;
          const auto exe = fs::read_symlink("/proc/self/exe", ec);
          if (!ec) name = exe.filename().string();
        }
        std::string id = "unknown";
        for (int i = 0; i < info->dlpi_phnum; ++i) {
          const ElfW(Phdr)& ph = info->dlpi_phdr[i];
          if (ph.p_type != PT_NOTE) continue;
          const char* p = reinterpret_cast<const char*>(info->dlpi_addr + ph.p_vaddr);
          const char* end = p + ph.p_memsz;
          while (p + sizeof(ElfW(Nhdr)) <= end) {
            const auto* note = reinterpret_cast<const ElfW(Nhdr)*>(p);
            const char* note_name = p + sizeof(ElfW(Nhdr));
            const char* desc = note_name + ((note->n_namesz + 3) & ~3u);
            if (desc + note->n_descsz > end) break;
            if (note->n_type == NT_GNU_BUILD_ID && note->n_namesz == 4 &&
                std::memcmp(note_name, "GNU", 4) == 0) {
              static const char* kHex = "0123456789abcdef";
              id.clear();
              for (std::size_t b = 0; b < note->n_descsz; ++b) {
                const auto byte = static_cast<unsigned char>(desc[b]);
                id += kHex[byte >> 4];
                id += kHex[byte & 15];
              }
            }
            p = desc + ((note->n_descsz + 3) & ~3u);
          }
        }
        (*static_cast<std::map<std::string, std::string>*>(data))[name] = id;
        return 0;
      },
      &ids);
  return ids;
}

// The graph with its threshold and map replaced by one multi_threshold_map node, its sinks
// dropped; validated like a graph file (the new node's parameters and slots, what the kept
// nodes still need).
EvalGraph make_eval_graph(GraphConfig graph, const Registry& registry,
                          std::vector<double> thresholds, std::optional<double> fixed_arg) {
  GraphEdit edit(std::move(graph), registry);
  const NodeConfig threshold = edit.only_node_of_plugin("dirt_threshold");
  const NodeConfig map = edit.only_node_of_plugin("dirt_map");
  // The fixed T_d: --fixed-threshold, else the graph's own (0.15 in the reference graphs).
  const double fixed = fixed_arg ? *fixed_arg : threshold.params.get_double("dirt_threshold");
  if (std::none_of(thresholds.begin(), thresholds.end(),
                   [&](double t) { return std::abs(t - fixed) < 1e-9; }))
    thresholds.push_back(fixed);
  std::sort(thresholds.begin(), thresholds.end());

  NodeConfig node = edit.new_node(map.name, "multi_threshold_map");  // the name people know
  node.where = map.where;
  node.after = threshold.after;
  node.params.set("dirt_thresholds", thresholds);
  for (const ParamSpec& p : dirt_blob_params())
    node.params.set(p.name, threshold.params.at(p.name));
  node.params.set("remove_lines", threshold.params.at("remove_lines"));
  for (const char* p : {"grid_origin", "grid_size", "dirty_ratio"})
    node.params.set(p, map.params.at(p));
  for (const ParamSpec& p : dirt_map_common_params())
    node.params.set(p.name, map.params.at(p.name));
  // It reads what the threshold read: it takes the threshold's place, and everything after the
  // threshold and the map (the map writers, the sinks) goes.
  edit.remove_sinks();
  edit.replace_nodes({threshold.name, map.name}, std::move(node));

  EvalGraph out;
  out.config = edit.finish();
  out.eval.graph = out.config.name;
  out.eval.dirt_thresholds = thresholds;
  out.eval.params.fixed_dirt_threshold = fixed;
  out.eval.params.cell_threshold =
      std::clamp(int(std::lround(map.params.get_double("dirty_ratio") * 100)), 1, 100);
  out.raster = map.params.get_string("footprint") == "cross" ? stages::LabelRaster::ipa_cross
                                                             : stages::LabelRaster::filled;
  return out;
}

// The graph for one scene: the source replaced, the index grid as fallback; validated as a
// graph file is.
GraphConfig graph_for(const EvalGraph& g, const SceneJob& job, const Registry& registry) {
  GraphEdit edit(g.config, registry);
  const SourceLocation where{"scene '" + job.name + "'", 0, 0};
  if (job.synthetic) {
    edit.use_source("synthetic_scene", where);
    auto set_source = [&](const std::string& name, const std::string& text) {
      edit.set_param(kSourceNodeName, name, text, where);
    };
    if (job.photo) {
      set_source("floor", stages::to_string(job.photo->material));
      set_source("floor_image_path", job.photo->image.string());
      set_source("floor_image_tile_m", std::to_string(job.photo->width_m));
    } else {
      set_source("floor", job.floor);
    }
    set_source("dirt", job.dirt);
    set_source("seed", std::to_string(job.seed));
    if (job.frames > 0) set_source("frame_count", std::to_string(job.frames));
  } else {
    edit.replace_source_for_input(job.path, g.overrides);
    if (job.entry) {
      const stages::GridSpec grid = stages::grid_for_index_entry(*job.entry);
      for (const std::string& name : edit.nodes_of_plugin("multi_threshold_map")) {
        edit.set_value(name, "fallback_grid_origin",
                       std::vector<double>{grid.origin.x(), grid.origin.y()});
        edit.set_value(name, "fallback_grid_size", std::vector<std::int64_t>{grid.cols, grid.rows});
      }
    }
  }
  return edit.finish();
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

class Progress {
 public:
  Progress(bool enabled, std::size_t total) : enabled_(enabled), total_(total) {}
  void frame() {
    ++frames_;
    print(false);
  }
  /// A line of its own that is not a scene's result.
  void note(const std::string& line) {
    std::lock_guard lock(mutex_);
    if (enabled_) std::fputs("\r\033[K", stderr);
    std::fprintf(stderr, "%s\n", line.c_str());
    print_locked(true);
  }
  void scene_done(const std::string& line) {
    std::lock_guard lock(mutex_);
    ++done_;
    if (enabled_) std::fputs("\r\033[K", stderr);
    std::fprintf(stderr, "%s\n", line.c_str());
    print_locked(true);
  }
  void finish() {
    if (enabled_) std::fputs("\r\033[K", stderr);
  }

 private:
  void print(bool force) {
    if (!enabled_) return;
    std::lock_guard lock(mutex_);
    print_locked(force);
  }
  void print_locked(bool force) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    std::fprintf(stderr, "\r\033[Keval: %zu/%zu scenes done, %llu frames", done_, total_,
                 static_cast<unsigned long long>(frames_.load()));
    std::fflush(stderr);
  }
  bool enabled_;
  std::size_t total_, done_ = 0;
  std::atomic<std::uint64_t> frames_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_{};
};

// What a scene result starts as: its name, floor and dirt group (from the scene's name for
// recordings), and the problem known before running (a missing input).
stages::SceneEval scene_start(const SceneJob& job) {
  stages::SceneEval scene;
  scene.name = job.name;
  const stages::SceneInfo named =
      stages::scene_info_from_name(job.base_name.empty() ? job.name : job.base_name);
  scene.floor = job.synthetic ? job.floor : named.floor;
  scene.dirt = job.synthetic ? job.dirt : named.dirt;
  scene.problem = job.problem;
  return scene;
}

// Evaluates one finished run of one graph on one scene and writes its files; never throws
// (problems go into the result).
stages::SceneEval evaluate_run(stages::SceneEval scene, const EvalGraph& g, const SceneJob& job,
                               GraphRunner& runner, const RunStats& stats, const fs::path& dir,
                               bool write_maps, bool write_picture) {
  try {
    scene.frames_in = stats.frames_in;
    for (const auto& e : stats.errors) scene.notes.push_back(e);
    const RunContext& ctx = runner.context();
    const auto* info = ctx.scene.find(slots::kScene);
    if (info) {
      // A photographic floor is summarised under its kind (wood, tile, ...), not under the
      // built-in floor whose material it borrows.
      if (!info->info.floor.empty() && !job.photo) scene.floor = info->info.floor;
      if (!info->info.dirt.empty()) scene.dirt = info->info.dirt;
    }
    const auto* maps = ctx.scene.find(kMultiThresholdMaps);
    if (!maps || !*maps) {
      scene.problem = "the graph produced no dirt maps" +
                      (stats.errors.empty() ? std::string() : ": " + join(stats.errors, "; "));
      return scene;
    }
    scene.frames_used = (*maps)->frames_mapped;
    if (scene.frames_used == 0) {
      scene.problem = "every frame was skipped (" + std::to_string(stats.frames_in) + " frames";
      if (!stats.skip_reasons.empty()) scene.problem += ": " + join(stats.skip_reasons, "; ");
      scene.problem += ")";
      return scene;
    }
    if (stats.frames_failed > 0)
      scene.notes.push_back(std::to_string(stats.frames_failed) + " frame(s) failed");
    stages::DirtLabels labels;
    bool has_labels = false;
    if (info && info->has_labels) {
      labels = info->labels;
      has_labels = true;
    } else if (job.entry && fs::exists(job.entry->labels)) {
      labels = stages::read_labels(job.entry->labels);
      has_labels = true;
    }
    if (!has_labels) {
      scene.problem = "no ground truth (no labels file)";
      return scene;
    }
    std::vector<stages::ThresholdGrids> grids;
    for (std::size_t i = 0; i < (*maps)->maps.size(); ++i) {
      const auto& m = *(*maps)->maps[i];
      grids.push_back(
          {(*maps)->dirt_thresholds[i], m.grid(), m.dirt_detections(), m.decided_observations()});
    }
    scene = stages::evaluate_scene(scene, grids, labels, g.raster, g.eval.params);
    if (write_maps) {
      for (const auto& gr : grids) {
        const auto names = stages::map_text_names(job.name, gr.dirt_threshold);
        stages::write_map_text(dir / names.detections, gr.detections);
        stages::write_map_text(dir / names.observations, gr.observations);
      }
      const auto names = stages::map_text_names(job.name, grids.front().dirt_threshold);
      stages::write_map_text(dir / names.ground_truth,
                             stages::rasterise_labels(labels, grids.front().grid, g.raster));
    }
    if (write_picture) {
      const std::size_t f = g.eval.fixed_index();
      const auto* mosaic = ctx.scene.find(slots::kFloorMosaic);
      stages::MapLayers layers;
      layers.grid = grids[f].grid;
      layers.observations = grids[f].observations;
      layers.dirty = stages::dirty_cells(grids[f].detections, grids[f].observations,
                                         g.eval.params.cell_threshold);
      const cv::Mat picture =
          stages::render_map_picture(mosaic && *mosaic ? mosaic->get() : nullptr, layers, labels);
      std::vector<uchar> png;
      cv::imencode(".png", picture, png);
      stages::write_file_atomically(dir / "map.png", std::string(png.begin(), png.end()));
    }
  } catch (const std::exception& e) {
    scene.counted = false;
    scene.thresholds.clear();
    scene.problem = e.what();
  }
  return scene;
}

// How many frames the variants reading one scene side by side may be apart (FrameTee's
// window): enough that a run never waits on another's momentary hiccup, few enough that a
// Kinect stream (about 4.6 MB a frame) costs tens of MB, whatever the bag's length.
constexpr std::size_t kReadOnceWindow = 8;

// What the scene reads of a study cost, summed over its scenes.
struct ReadTotals {
  std::mutex mutex;
  std::uint64_t frames_read = 0, frames_handed_out = 0;
  double read_seconds = 0;
  void add(const FrameTeeStats& s) {
    std::lock_guard lock(mutex);
    frames_read += s.frames_read;
    frames_handed_out += s.frames_handed_out;
    read_seconds += s.read_seconds;
  }
};

// Runs some graph variants on one scene and evaluates each; never throws (problems go into the
// results, in the order of `variants`). With `read_once`, variants whose sources are the same
// (plugin and parameters) run side by side on one read of the scene (FrameTee); a variant whose
// source differs reads the scene on its own, and a line says why.
std::vector<stages::SceneEval> run_scene(const std::vector<EvalGraph>& graphs,
                                         const std::vector<std::size_t>& variants,
                                         const SceneJob& job, const Registry& registry,
                                         const fs::path& out, int threads, bool read_once,
                                         bool write_maps, bool write_picture, Progress& progress,
                                         ReadTotals& reads) {
  std::vector<stages::SceneEval> results;
  std::vector<std::optional<GraphConfig>> configs(variants.size());
  for (std::size_t v = 0; v < variants.size(); ++v) {
    results.push_back(scene_start(job));
    if (!job.problem.empty()) continue;
    try {
      configs[v] = graph_for(graphs[variants[v]], job, registry);
    } catch (const std::exception& e) {
      results[v].problem = e.what();
    }
  }
  // The variants in groups that read the scene together, each group's first as its model.
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    if (!configs[v]) continue;
    bool joined = false;
    for (auto& group : groups) {
      if (!read_once) break;
      const std::string difference =
          FrameTee::source_difference(configs[group.front()]->source, configs[v]->source);
      if (difference.empty()) {
        group.push_back(v);
        joined = true;
        break;
      }
      progress.note("eval: " + job.name + ": " + graphs[variants[v]].eval.graph +
                    " reads the scene apart from " + graphs[variants[group.front()]].eval.graph +
                    ": their sources differ (" + difference + ")");
    }
    if (!joined) groups.push_back({v});
  }
  for (const auto& group : groups) {
    // The runners live until every run of the group is over: the tee reads through the first
    // run's source instance, whose context is that runner's.
    FrameTee tee(group.size(), kReadOnceWindow);
    std::vector<GraphConfig> run_graphs;
    for (std::size_t i = 0; i < group.size(); ++i) {
      run_graphs.push_back(*configs[group[i]]);
      run_graphs.back().source = tee.source_for(configs[group[i]]->source, i);
    }
    std::vector<std::unique_ptr<GraphRunner>> runners(group.size());
    auto run_one = [&](std::size_t i) {
      const std::size_t v = group[i];
      const EvalGraph& g = graphs[variants[v]];
      const fs::path dir = out / g.eval.graph / job.name;
      try {
        RunOptions options;
        options.threads = threads;
        options.max_in_flight = std::max(2, threads * 2);
        options.output_dir = dir;
        options.on_frame = [&](const Frame&) { progress.frame(); };
        runners[i] = std::make_unique<GraphRunner>(run_graphs[i], options);
        RunStats stats;
        try {
          stats = runners[i]->run();
        } catch (...) {
          tee.release(i);
          throw;
        }
        tee.release(i);
        results[v] = evaluate_run(std::move(results[v]), g, job, *runners[i], stats, dir,
                                  write_maps, write_picture);
      } catch (const std::exception& e) {
        tee.release(i);
        results[v].counted = false;
        results[v].thresholds.clear();
        results[v].problem = e.what();
      }
    };
    if (group.size() == 1) {
      run_one(0);
    } else {
      std::vector<std::thread> side_by_side;
      for (std::size_t i = 0; i < group.size(); ++i) side_by_side.emplace_back(run_one, i);
      for (auto& t : side_by_side) t.join();
    }
    reads.add(tee.stats());
  }
  return results;
}

std::string scene_line(const stages::GraphEval& g, const stages::SceneEval& s) {
  std::ostringstream o;
  o << "eval: " << g.graph << " " << s.name << ": ";
  if (!s.counted) {
    o << "NOT COUNTED: " << s.problem;
    return o.str();
  }
  const auto& t = s.thresholds[g.fixed_index()];
  const auto& k = t.ipa.at(g.params.cell_threshold);
  char buf[200];
  std::snprintf(buf, sizeof buf, "%llu frames, IPA R %.3f P %.3f, items %d/%d, %d false alarms",
                static_cast<unsigned long long>(s.frames_used), k.recall(), k.precision(),
                t.objects.counts.found, t.objects.counts.items, t.objects.counts.false_alarms);
  o << buf;
  for (const auto& n : s.notes) o << "; " << n;
  return o.str();
}

// Scenes from --input arguments: an index file, sequence folders, bags.
std::vector<SceneJob> input_jobs(const std::vector<std::string>& inputs) {
  std::vector<SceneJob> jobs;
  for (const auto& in : inputs) {
    const fs::path p(in);
    if (fs::is_regular_file(p) && p.extension() == ".txt") {
      for (const auto& e : stages::read_database_index(p, {false})) {  // throws on a bad index
        SceneJob job;
        job.name = e.name;
        job.path = e.path;
        job.entry = e;
        if (!fs::exists(e.path))
          job.problem = p.string() + ":" + std::to_string(e.line) + ": scene " + e.name + ": " +
                        e.path.string() + " does not exist";
        jobs.push_back(std::move(job));
      }
      continue;
    }
    SceneJob job;
    job.path = p;
    job.name =
        (fs::is_directory(p) ? p.filename().empty() ? p.parent_path().filename() : p.filename()
                             : p.stem())
            .string();
    if (!fs::exists(p)) job.problem = p.string() + " does not exist";
    jobs.push_back(std::move(job));
  }
  return jobs;
}

// Each scene writes into <out>/<graph>/<name>, side by side with the others (--jobs): a name
// that is not a plain folder name ("..", "a/b") would write elsewhere, and two scenes of one
// name (two folders called "scene", an index listing one twice) would write the same files at
// the same time. As `dirtflow run` does with an index, such a scene is reported and not run,
// and the second of a name is called "<name>-2", the third "<name>-3".
void give_scenes_their_own_folders(std::vector<SceneJob>& jobs) {
  std::set<std::string> taken;
  for (const auto& job : jobs) taken.insert(job.name);
  std::map<std::string, int> uses;
  for (auto& job : jobs) {
    const std::string name = job.name;
    if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) {
      if (job.problem.empty())
        job.problem = "scene '" + name + "' (" + job.path.string() +
                      "): not a folder name inside --out; skipped";
      continue;
    }
    if (++uses[name] == 1) continue;
    std::string unique;
    do {
      unique = name + "-" + std::to_string(uses[name]++);
    } while (taken.count(unique));
    --uses[name];
    taken.insert(unique);
    std::cerr << "dirtflow eval: scene " << name << " appears more than once; this one ("
              << job.path.string() << ") is called " << unique << "\n";
    job.base_name = name;
    job.name = unique;
  }
}

// What a scene's results depend on, for the study's identity. Input files are known by their
// absolute path and size (a bag is gigabytes: no hash); a photographic floor by its image's
// content.
nlohmann::json scene_identity(const SceneJob& job) {
  nlohmann::json s{{"name", job.name}};
  if (job.synthetic) {
    s["floor"] = job.floor;
    s["dirt"] = job.dirt;
    s["seed"] = job.seed;
    s["frames"] = job.frames;
    if (job.photo)
      s["photo"] = {{"name", job.photo->name},
                    {"image_hash", file_hash(job.photo->image)},
                    {"width_m", job.photo->width_m},
                    {"material", stages::to_string(job.photo->material)}};
  } else {
    s["input"] = fs::absolute(job.path).lexically_normal().string();
    std::error_code ec;
    if (fs::is_regular_file(job.path, ec)) s["bytes"] = fs::file_size(job.path, ec);
    if (job.entry) s["offset"] = {job.entry->offset.x(), job.entry->offset.y()};
    if (!job.problem.empty()) s["problem"] = job.problem;
  }
  return s;
}

fs::path write_out(const fs::path& out, const std::string& name, const std::string& text) {
  stages::write_file_atomically(out / name, text);
  return out / name;
}

// What a study writes, from its graphs' scene results: the CSVs, eval.json, summary.md (also
// printed) and the plots. Returns the exit code: 1 when some scene was not counted.
int write_report(const fs::path& out_dir, std::vector<stages::GraphEval> results, bool no_plots,
                 const std::string& timing) {
  for (auto& g : results) stages::accumulate(g);
  write_out(out_dir, "curves.csv", stages::curves_csv(results));
  write_out(out_dir, "objects.csv", stages::objects_csv(results));
  write_out(out_dir, "scenes.csv", stages::scenes_csv(results));
  write_out(out_dir, "items.csv", stages::items_csv(results));
  write_out(out_dir, "eval.json", stages::eval_json(results));
  const std::string summary = stages::summary_markdown(results);
  write_out(out_dir, "summary.md", summary);

  int not_counted = 0;
  for (const auto& g : results)
    for (const auto& s : g.scenes) not_counted += s.counted ? 0 : 1;
  std::cout << summary << timing;

  if (!no_plots) {
    const fs::path script = write_out(out_dir, "plot_eval.py", kPlotScript);
    const std::string cmd = "/usr/bin/python3 '" + script.string() + "' '" + out_dir.string() +
                            "' > '" + (out_dir / "plot.log").string() + "' 2>&1";
    if (std::system(cmd.c_str()) != 0)
      std::cerr << "dirtflow eval: plotting failed (is python3-matplotlib installed?), see "
                << (out_dir / "plot.log").string() << "\n";
    else
      std::cout << "plots in " << (out_dir / "plots").string() << "\n";
  }
  std::cout << "results in " << out_dir.string() << "\n";
  if (not_counted > 0) {
    std::cerr << "dirtflow eval: " << not_counted << " scene run(s) not counted (see summary.md)\n";
    return kFailure;
  }
  return kOk;
}

std::string read_text(const fs::path& file) {
  std::ifstream f(file, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  if (!f) throw std::invalid_argument(file.string() + ": cannot read");
  return ss.str();
}

// The merge's refusal of a shard that ran but did not count some scenes: which, and why.
std::string incomplete_shard_message(const fs::path& file) {
  const stages::ShardFile shard = stages::read_shard_json(read_text(file), file.string());
  std::string message = file.string() + ": shard " + shard.shard.str() +
                        " ran but did not count every scene; run it again once the cause is "
                        "fixed:";
  for (const auto& t : shard.tasks)
    if (!t.result.counted)
      message += "\n    " + shard.graphs.at(t.graph).name + " " + shard.scenes.at(t.scene) + ": " +
                 t.result.problem;
  return message;
}

// `dirtflow eval merge`: the shards' results, checked to be one whole study, written as one run.
int run_merge(CommandContext& ctx) {
  CLI::App app{
      "Merges the eval_shard.json files of `dirtflow eval --shard K/N` runs into the "
      "report one run of the whole study writes."};
  app.name(ctx.program + " eval merge");
  std::vector<std::string> inputs;
  std::string out;
  bool no_plots = false;
  app.add_option("shards", inputs, "the shards' output folders (or their eval_shard.json files)")
      ->required();
  app.add_option("--out,-o", out, "output folder")->required();
  app.add_flag("--no-plots", no_plots, "skip the PNG plots");
  std::vector<std::string> args(ctx.args.rbegin(), ctx.args.rend() - 1);  // without "merge"
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kUsage;
  }
  std::vector<stages::ShardFile> shards;
  std::vector<fs::path> folders;
  std::vector<std::string> problems;
  for (const auto& in : inputs) {
    const fs::path file =
        fs::is_directory(in) ? fs::path(in) / stages::kShardFileName : fs::path(in);
    try {
      if (!fs::is_regular_file(file)) {
        const fs::path incomplete = file.parent_path() / stages::kIncompleteShardFileName;
        if (fs::is_directory(in) && fs::is_regular_file(incomplete))
          throw std::invalid_argument(incomplete_shard_message(incomplete));
        throw std::invalid_argument(file.string() + ": no shard file (did that shard finish?)");
      }
      shards.push_back(stages::read_shard_json(read_text(file), file.string()));
      folders.push_back(file.parent_path());
    } catch (const std::exception& e) {
      problems.push_back(e.what());
    }
  }
  // With a file missing or unreadable, the merge of the others still says which tasks are
  // missing, and from which shard.
  std::vector<stages::GraphEval> results;
  if (!shards.empty()) {
    try {
      results = stages::merge_shards(shards);
    } catch (const stages::MergeError& e) {
      problems.insert(problems.end(), e.problems().begin(), e.problems().end());
    }
  }
  if (!problems.empty()) {
    std::cerr << "dirtflow eval merge: the shards do not make one whole study; nothing written:\n";
    for (const auto& p : problems) std::cerr << "  " << p << "\n";
    return kUsage;
  }
  const fs::path out_dir(out);
  std::optional<OutputFolderLock> lock;
  try {
    lock.emplace(out_dir);
  } catch (const OutputFolderBusy& e) {
    std::cerr << "dirtflow eval merge: " << e.what() << "\n";
    return kUsage;
  }
  // The scenes' own files (.map, map.png) from each shard's folder, as one run has them.
  std::size_t runs = 0;
  try {
    for (std::size_t i = 0; i < shards.size(); ++i)
      for (const auto& t : shards[i].tasks) {
        ++runs;
        const fs::path rel = fs::path(shards[i].graphs[t.graph].name) / shards[i].scenes[t.scene];
        const fs::path from = folders[i] / rel, to = out_dir / rel;
        std::error_code ec;
        if (!fs::is_directory(from) || fs::equivalent(from, to, ec)) continue;
        fs::create_directories(to);
        fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
      }
  } catch (const std::exception& e) {
    std::cerr << "dirtflow eval merge: cannot copy a scene's files: " << e.what() << "\n";
    return kFailure;
  }
  const std::string timing = "\n" + std::to_string(runs) + " scene runs from " +
                             std::to_string(shards.size()) + " shard(s) merged\n";
  return write_report(out_dir, std::move(results), no_plots, timing);
}

int run_eval(CommandContext& ctx) {
  CLI::App app{
      "Evaluates dirt detection graphs against ground truth (the paper's test framework)."};
  app.name(ctx.program + " eval");
  std::string graph_file = "graphs/default.yaml", out,
              thresholds_text = "0.10,0.15,0.20,0.25,0.30,0.35,0.40,0.45,0.50";
  std::string floors_text, groups_text, seeds_text = "1", log_level = "warn";
  std::string photo_set,
      catalogue = std::string(DIRTFLOW_SOURCE_DIR) + "/stages/synth/photo_floors.yaml";
  std::string textures =
      std::getenv("DIRTFLOW_TEXTURES") ? std::getenv("DIRTFLOW_TEXTURES") : "data/textures";
  std::vector<std::string> compare, inputs, sets, sweep_args;
  std::string shard_text;
  bool synthetic = false, no_plots = false, no_maps = false, no_pictures = false;
  bool separate_reads = false;
  double fixed = -1;
  long long frames = 0;
  int jobs = 0, threads = 0;
  app.add_option("--graph,-g", graph_file, "graph to evaluate")->capture_default_str();
  app.add_option("--compare", compare,
                 "several graphs, evaluated on the same scenes and drawn together");
  app.add_option("--input,-i", inputs, "database index (.txt), sequence folders or bags");
  app.add_flag("--synthetic", synthetic, "built-in synthetic scenes (rendered in memory)");
  app.add_option("--floors", floors_text, "synthetic: comma-separated floors (default all)");
  app.add_option("--groups", groups_text, "synthetic: comma-separated dirt groups (default all)");
  app.add_option("--frames", frames, "synthetic: frames per scene (default: the source's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--seeds", seeds_text, "synthetic: comma-separated seeds")->capture_default_str();
  app.add_option(
      "--photo-floors", photo_set,
      "synthetic: photographic floor textures of this set (tune, test or all) instead of "
      "the procedural floors; --floors then filters their kinds (wood, tile, ...)");
  app.add_option("--catalogue", catalogue, "synthetic: the photo floor catalogue")
      ->capture_default_str();
  app.add_option(
         "--textures", textures,
         "synthetic: folder of the texture images (scripts/setup.sh textures; env DIRTFLOW_TEXTURES)")
      ->capture_default_str();
  app.add_option("--out,-o", out, "output folder")->required();
  app.add_option("--thresholds", thresholds_text, "dirt thresholds T_d to sweep")
      ->capture_default_str();
  app.add_option("--fixed-threshold", fixed,
                 "the fixed T_d of the summary (default: each graph's own dirt_threshold)");
  app.add_option("--jobs,-j", jobs, "scenes at a time (default: cores, 1 thread each)")
      ->check(CLI::Range(1, kMaxThreads));
  app.add_option("--threads", threads, "threads per scene run (default: cores / --jobs)")
      ->check(CLI::Range(1, kMaxThreads));
  app.add_option("--set", sets, "node.param=value for every graph (as in `dirtflow run`)");
  app.add_option("--sweep", sweep_args,
                 "node.param=v1,v2,...: one graph variant per value, named <graph>[node.param=v]; "
                 "several --sweep are crossed");
  app.add_option(
      "--shard", shard_text,
      "K/N: run block K of N of the (variant, scene) tasks and write only eval_shard.json "
      "(then `dirtflow eval merge`)");
  app.add_flag("--separate-reads", separate_reads,
               "every graph variant reads (decodes) each scene itself, instead of the variants "
               "of a scene running side by side on one read of it");
  app.add_option("--log-level", log_level, "engine log level")->capture_default_str();
  app.add_flag("--no-plots", no_plots, "skip the PNG plots");
  app.add_flag("--no-maps", no_maps, "skip the .map files");
  app.add_flag("--no-pictures", no_pictures, "skip the map pictures");
  app.footer(
      "\n" + ctx.program +
      " eval merge SHARD_DIR... --out DIR [--no-plots]: checks that the shards' eval_shard.json "
      "files make one whole study and writes what one run would (see `" +
      ctx.program + " eval merge --help`)\n");
  if (!ctx.args.empty() && ctx.args.front() == "merge") return run_merge(ctx);
  std::vector<std::string> args(ctx.args.rbegin(), ctx.args.rend());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kUsage;
  }
  if (!photo_set.empty()) synthetic = true;  // photographic floors are rendered synthetic scenes
  if (synthetic == !inputs.empty()) {
    std::cerr << "dirtflow eval: give either --synthetic or --input\n" << app.help();
    return kUsage;
  }
  if (!std::getenv("DIRTFLOW_LOG_LEVEL")) set_log_level(log_level);
  Registry& registry = ctx.loader.registry();

  std::vector<double> thresholds;
  std::optional<stages::ShardSpec> shard;
  std::vector<Sweep> sweeps;
  try {
    thresholds = parse_thresholds(thresholds_text);
    if (fixed != -1 && !(fixed >= 0 && fixed <= 1))
      throw std::invalid_argument("--fixed-threshold must be in [0, 1]");
    if (!shard_text.empty()) shard = stages::parse_shard(shard_text);
    for (const auto& a : sweep_args) {
      sweeps.push_back(parse_sweep(a));
      for (std::size_t i = 0; i + 1 < sweeps.size(); ++i)
        if (sweeps[i].key == sweeps.back().key)
          throw std::invalid_argument("--sweep '" + a + "': " + sweeps[i].key + " is swept twice");
      for (const auto& set : sets)
        if (set.rfind(sweeps.back().key + "=", 0) == 0)
          throw std::invalid_argument("--sweep '" + a + "': " + sweeps.back().key +
                                      " is also given by --set '" + set + "'");
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "dirtflow eval: " << e.what() << "\n";
    return kUsage;
  }

  // Scenes.
  std::vector<SceneJob> scene_jobs;
  try {
    if (synthetic) {
      const PluginSpec* synth = registry.find("synthetic_scene");
      if (!synth) throw std::invalid_argument("plugin synthetic_scene not loaded");
      std::vector<std::string> floors = split_list(floors_text), groups = split_list(groups_text);
      auto choices = [&](const std::string& name) {
        return find_param(synth->params, name)->choices;
      };
      if (groups.empty()) groups = choices("dirt");
      for (const auto& d : groups) parse_param_value(*find_param(synth->params, "dirt"), d);
      // One scene per (floor, group, seed): a procedural floor or a photographic texture.
      std::vector<std::optional<stages::PhotoFloor>> photos;
      std::vector<std::string> floor_names;
      if (!photo_set.empty()) {
        for (auto& f :
             stages::photo_floor_set(stages::load_photo_floors(catalogue, textures), photo_set)) {
          if (!floors.empty() && std::find(floors.begin(), floors.end(), f.kind) == floors.end())
            continue;
          if (!fs::is_regular_file(f.image))
            throw std::invalid_argument("photo floor '" + f.name + "': no image " +
                                        f.image.string() +
                                        " (run scripts/setup.sh textures, or give --textures)");
          floor_names.push_back(f.kind);
          photos.push_back(std::move(f));
        }
        if (photos.empty())
          throw std::invalid_argument("--photo-floors " + photo_set + ": no texture matches");
      } else {
        if (floors.empty()) floors = choices("floor");
        for (const auto& f : floors) parse_param_value(*find_param(synth->params, "floor"), f);
        floor_names = floors;
        photos.resize(floors.size());
      }
      const auto seeds = split_list(seeds_text);
      for (const auto& seed : seeds)
        for (std::size_t f = 0; f < floor_names.size(); ++f)
          for (const auto& d : groups) {
            SceneJob job;
            job.synthetic = true;
            job.floor = floor_names[f];
            job.photo = photos[f];
            job.dirt = d;
            job.seed = std::stoll(seed);
            job.frames = frames;
            const std::string floor_label = job.photo ? job.photo->name : job.floor;
            job.name = floor_label + "-" + d + (seeds.size() > 1 ? "-s" + seed : "");
            scene_jobs.push_back(std::move(job));
          }
    } else {
      scene_jobs = input_jobs(inputs);
    }
  } catch (const std::exception& e) {
    std::cerr << "dirtflow eval: " << e.what() << "\n";
    return kUsage;
  }
  give_scenes_their_own_folders(scene_jobs);
  if (scene_jobs.empty()) {
    std::cerr << "dirtflow eval: no scenes\n";
    return kUsage;
  }

  // Graphs: every file, and per file every combination of the --sweep values.
  std::vector<std::string> graph_files =
      compare.empty() ? std::vector<std::string>{graph_file} : compare;
  std::vector<ParamOverride> overrides;
  std::vector<EvalGraph> graphs;
  nlohmann::json variants = nlohmann::json::array(), graph_hashes = nlohmann::json::array();
  std::vector<std::string> diagnostics;  // every problem of every variant, each once
  try {
    for (const auto& s : sets) overrides.push_back(parse_override(s));
    std::size_t combos = 1;
    for (const auto& sw : sweeps) combos *= sw.values.size();
    // Every problem once. An error about a swept value names the --sweep it came from; one
    // that the variant's values caused elsewhere (a slot no node writes any more) names them.
    auto report = [&](const ConfigError& e,
                      const std::vector<std::pair<std::string, std::string>>& swept,
                      const std::string& values) {
      for (Diagnostic d : e.diagnostics()) {
        bool at_sweep = false;
        for (const auto& [text, arg] : swept)
          if (d.where.file == "--set '" + text + "'") {
            d.where.file = "--sweep '" + arg + "' (value " + text.substr(text.find('=') + 1) + ")";
            at_sweep = true;
          }
        if (!at_sweep && !values.empty()) d.message += " (in the variant " + values + ")";
        if (std::find(diagnostics.begin(), diagnostics.end(), d.str()) == diagnostics.end())
          diagnostics.push_back(d.str());
      }
    };
    for (const auto& file : graph_files) {
      graph_hashes.push_back({{"file", file}, {"hash", file_hash(file)}});
      // With --input the source is replaced per scene and takes the `source.*` overrides then.
      std::optional<GraphConfig> loaded;
      try {
        loaded = load_graph_file(file, ctx.loader,
                                 synthetic ? overrides : without_source_overrides(overrides));
      } catch (const ConfigError& e) {
        report(e, {}, "");
        continue;
      }
      for (std::size_t c = 0; c < combos; ++c) {
        std::vector<ParamOverride> variant = overrides;
        std::vector<std::pair<std::string, std::string>> swept;  // (override text, its --sweep)
        std::string suffix;
        GraphEdit edit(*loaded, registry);
        for (std::size_t i = 0, rest = c, span = combos; i < sweeps.size(); ++i) {
          span /= sweeps[i].values.size();  // the first sweep varies slowest
          const std::string text = sweeps[i].key + "=" + sweeps[i].values[rest / span];
          rest %= span;
          variant.push_back(parse_override(text));
          if (synthetic || variant.back().node != kSourceNodeName) edit.apply(variant.back());
          swept.emplace_back(text, sweeps[i].arg);
          suffix += (suffix.empty() ? "" : ",") + text;
        }
        try {
          EvalGraph g = make_eval_graph(edit.finish(), registry, thresholds,
                                        fixed == -1 ? std::nullopt : std::optional<double>(fixed));
          if (!suffix.empty()) g.eval.graph += "[" + suffix + "]";
          g.overrides = variant;
          nlohmann::json v{
              {"name", g.eval.graph}, {"file", file}, {"sweep", nlohmann::json::array()}};
          for (const auto& [text, arg] : swept) v["sweep"].push_back(text);
          variants.push_back(std::move(v));
          graphs.push_back(std::move(g));
        } catch (const ConfigError& e) {
          report(e, swept, suffix);
        }
      }
    }
  } catch (const ConfigError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.str() << "\n";
    return kUsage;
  } catch (const std::exception& e) {
    std::cerr << "dirtflow eval: " << e.what() << "\n";
    return kUsage;
  }
  if (!diagnostics.empty()) {
    for (const auto& d : diagnostics) std::cerr << d << "\n";
    return kUsage;
  }
  for (std::size_t i = 0; i < graphs.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (graphs[i].eval.graph == graphs[j].eval.graph)
        graphs[i].eval.graph += "_" + std::to_string(i);

  // The study's identity: what the results depend on, compared by the merge.
  nlohmann::json study;
  try {
    nlohmann::json scenes = nlohmann::json::array(), input_hashes = nlohmann::json::array();
    for (const auto& job : scene_jobs) scenes.push_back(scene_identity(job));
    for (const auto& in : inputs)
      if (fs::is_regular_file(in)) input_hashes.push_back({{"input", in}, {"hash", file_hash(in)}});
    nlohmann::json thresholds_json = thresholds;
    study = {
        {"tool",
         {{"version", DIRTFLOW_VERSION},
          {"plugin_abi", std::to_string(kPluginAbiMajor) + "." + std::to_string(kPluginAbiMinor)},
          {"build_ids", build_ids()}}},
        {"graph_files", graph_hashes},
        {"variants", variants},
        {"set", sets},
        {"sweep", sweep_args},
        {"thresholds", thresholds_json},
        {"fixed_threshold", fixed == -1 ? nlohmann::json() : nlohmann::json(fixed)},
        {"index_files", input_hashes},
        {"scenes", scenes}};
  } catch (const std::exception& e) {
    std::cerr << "dirtflow eval: " << e.what() << "\n";
    return kUsage;
  }

  // Run: the (variant, scene) tasks of this shard (all without --shard), in scene-major order,
  // `jobs` at a time, each scene single-threaded by default.
  // The cores this process may use (a batch job's CPU set), not every core of the machine.
  int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  if (cpu_set_t set; sched_getaffinity(0, sizeof set, &set) == 0)
    cores = std::max(1, CPU_COUNT(&set));
  if (jobs <= 0) jobs = cores;
  if (threads <= 0) threads = std::max(1, cores / jobs);
  const fs::path out_dir(out);
  std::optional<OutputFolderLock> lock;  // held until every file of this evaluation is written
  try {
    lock.emplace(out_dir);
  } catch (const OutputFolderBusy& e) {
    std::cerr << "dirtflow eval: " << e.what() << "\n";
    return kUsage;
  }
  if (shard) {
    // An earlier attempt's outcome must not outlive this one, whatever becomes of it.
    for (const char* name : {stages::kShardFileName, stages::kIncompleteShardFileName}) {
      std::error_code ec;
      fs::remove(out_dir / name, ec);
    }
  }
  const std::size_t all_tasks = graphs.size() * scene_jobs.size();
  const auto [first_task, last_task] =
      stages::shard_range(shard.value_or(stages::ShardSpec{}), all_tasks);
  std::vector<std::pair<std::size_t, std::size_t>> tasks;  // (graph, scene)
  for (std::size_t t = first_task; t < last_task; ++t)
    tasks.emplace_back(t % graphs.size(), t / graphs.size());
  for (auto& g : graphs) g.eval.scenes.resize(scene_jobs.size());
  Progress progress(isatty(STDERR_FILENO) != 0, tasks.size());
  // The tasks of one scene (consecutive: the order is scene-major) run as one unit, so that the
  // variants can share the scene's read.
  std::vector<std::pair<std::size_t, std::size_t>> scene_units;  // [first, last) into tasks
  for (std::size_t t = 0; t < tasks.size(); ++t)
    if (t == 0 || tasks[t].second != tasks[t - 1].second)
      scene_units.emplace_back(t, t + 1);
    else
      scene_units.back().second = t + 1;
  ReadTotals reads;
  std::atomic<std::size_t> next{0};
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (std::size_t u; (u = next++) < scene_units.size();) {
      const auto [first, last] = scene_units[u];
      const std::size_t si = tasks[first].second;
      std::vector<std::size_t> variants;
      for (std::size_t t = first; t < last; ++t) variants.push_back(tasks[t].first);
      auto results = run_scene(graphs, variants, scene_jobs[si], registry, out_dir, threads,
                               !separate_reads, !no_maps, !no_pictures, progress, reads);
      for (std::size_t i = 0; i < variants.size(); ++i) {
        auto& g = graphs[variants[i]].eval;
        g.scenes[si] = std::move(results[i]);
        progress.scene_done(scene_line(g, g.scenes[si]));
      }
    }
  };
  const int workers = std::min<int>(jobs, int(scene_units.size()));
  // OpenCV's thread pool is process-wide and cv::setNumThreads re-creates it (its TBB back end
  // terminates the global arena). Each runner switches it off while it runs and the last one to
  // end switches it back on, so with scenes side by side a worker between two scenes (making
  // the next synthetic scene, scoring the last) could use the pool while the other worker's next
  // runner tears it down (ThreadSanitizer: oneTBB's arena freed under cv::setNumThreads while
  // another thread read it). With more than one worker the pool stays at one thread (OpenCV's
  // loops then run on the calling thread) until all have ended; the runners then leave it alone.
  // One, not 0: after cv::setNumThreads(0) cv::getNumThreads() still answers the core count, so
  // a runner could not tell the pool is off.
  const int opencv_threads = cv::getNumThreads();
  if (workers > 1) cv::setNumThreads(1);
  std::vector<std::thread> pool;
  for (int i = 0; i < workers; ++i) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  if (workers > 1) cv::setNumThreads(opencv_threads);
  progress.finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  char timing[400];
  std::snprintf(timing, sizeof timing,
                "\n%zu scene runs in %.1f s (%d scene(s) at a time, %d thread(s) per run; "
                "%s)\nframes read from the sources: %llu for %llu frame runs, %.1f s reading\n",
                tasks.size(), wall, jobs, threads,
                separate_reads ? "every run reads its scene" : "a scene's variants share its read",
                static_cast<unsigned long long>(reads.frames_read),
                static_cast<unsigned long long>(reads.frames_handed_out), reads.read_seconds);

  if (shard) {
    stages::ShardFile file;
    file.shard = *shard;
    file.study = study;
    for (const auto& g : graphs)
      file.graphs.push_back({g.eval.graph, g.eval.dirt_thresholds, g.eval.params});
    for (const auto& job : scene_jobs) file.scenes.push_back(job.name);
    std::vector<std::string> not_counted;  // "<variant> <scene>: <problem>"
    for (const auto& [gi, si] : tasks) {
      const stages::SceneEval& scene = graphs[gi].eval.scenes[si];
      file.tasks.push_back({gi, si, scene});
      if (!scene.counted)
        not_counted.push_back(graphs[gi].eval.graph + " " + scene.name + ": " + scene.problem);
    }
    const char* written =
        not_counted.empty() ? stages::kShardFileName : stages::kIncompleteShardFileName;
    try {
      write_out(out_dir, written, stages::shard_json(file));
    } catch (const std::exception& e) {
      std::cerr << "dirtflow eval: " << e.what() << "\n";
      return kFailure;
    }
    std::cout << "shard " << shard->str() << ": " << tasks.size() << " of " << all_tasks
              << " tasks (" << graphs.size() << " graph variant(s) x " << scene_jobs.size()
              << " scene(s))" << timing << "results in " << (out_dir / written).string() << "\n";
    if (!not_counted.empty()) {
      std::cout << std::flush;  // the reason last, where a log's tail shows it
      std::cerr << "dirtflow eval: shard " << shard->str() << " failed: " << not_counted.size()
                << " scene run(s) not counted, so it has no " << stages::kShardFileName
                << " (run it again once the cause is fixed):\n";
      for (const auto& line : not_counted) std::cerr << "  " << line << "\n";
      return kFailure;
    }
    return kOk;
  }

  std::vector<stages::GraphEval> results;
  for (auto& g : graphs) results.push_back(std::move(g.eval));
  return write_report(out_dir, std::move(results), no_plots, timing);
}

}  // namespace

void register_eval_command(Registry& registry) {
  CommandSpec cmd;
  cmd.name = "eval";
  cmd.summary =
      "evaluate graphs against ground truth: IPA cell metric, strict, objects; curves, plots";
  cmd.run = run_eval;
  registry.add_command(std::move(cmd));
}

}  // namespace dirtflow::plugins
