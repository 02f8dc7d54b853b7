// Sources for recorded data and the database index input list.
//
//   sequence_folder      TUM RGB-D sequence folder (rgb.txt, depth.txt, groundtruth.txt,
//                        camera.yaml; optional labels.xml, scene.yaml)
//   ros_bag              ROS 1 bag with PointCloud2 clouds and tf (the IPA dirt database)
//   dirt_database_index  input list: the 2012 dirt_database.txt, one run per scene
//
// Both sources publish slots::Scene into the run's scene at construction: name, floor
// and dirt (scene.yaml or the name "<floor>-<dirt>"), the evaluation grid (scene.yaml,
// or with `grid_offset` the 2012 tool's 10 m x 10 m grid centred there) and the ground
// truth (labels.xml in a folder, <scene>.xml beside a bag) when present.
//
// YAML examples:
//   source:
//     plugin: sequence_folder
//     params: {path: data/office-paper1, max_time_difference: 0.02}
//   source:
//     plugin: ros_bag
//     params: {path: data/carpet-food.bag, cloud_topic: /cam3d/rgb/points, tf_topics: [/tf]}
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "io/bag.h"
#include "io/config_files.h"
#include "io/database_index.h"
#include "io/labels.h"
#include "io/rgbd_reader.h"
#include "io/sequence_folder.h"
#include "io_plugins.h"

namespace dirtflow::plugins::io {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Parameters shared by both sources: where the data is, and the scene grid.
// ---------------------------------------------------------------------------
struct SourceParams {
  std::string path;    // set by --input
  std::string labels;  // empty = beside the recording
  std::vector<double> grid_offset;
  double grid_size_m = 10.0;
  double cell = 0.05;
};

template <class S>
void add_source_params(ParamTable<S>& t) {
  t.string("path", &S::path).doc("the recording to read (set by --input); required");
  t.string("labels", &S::labels)
      .doc(
          "ground-truth label file; empty = labels.xml in the folder / <scene>.xml beside the "
          "bag");
  t.reals("grid_offset", &S::grid_offset)
      .unit_of("m")
      .doc(
          "[x, y]: centre of the 2012 tool's evaluation grid when scene.yaml names none; [] = "
          "none");
  t.real("grid_size_m", &S::grid_size_m)
      .range(0.1, 1000)
      .unit_of("m")
      .doc("edge of the grid around grid_offset (2012 tool: 10)");
  t.real("cell", &S::cell)
      .range(0.005, 10)
      .unit_of("m")
      .doc("cell edge of the grid around grid_offset (2012 tool: 0.05)");
}

// A source's parameters: where the data is and the scene grid, plus its reader's options.
struct ReaderSourceParams : SourceParams, stages::ReaderOptions {};

const ParamTable<ReaderSourceParams>& sequence_folder_table() {
  static const auto table = [] {
    using S = ReaderSourceParams;
    ParamTable<S> t;
    add_source_params(t);
    t.real("max_time_difference", &S::max_time_difference_s)
        .range(1e-6, 10)
        .unit_of("s")
        .doc("rgb-depth and rgb-pose association window (TUM associate.py)");
    return t;
  }();
  return table;
}

const ParamTable<ReaderSourceParams>& ros_bag_table() {
  static const auto table = [] {
    using S = ReaderSourceParams;
    ParamTable<S> t;
    add_source_params(t);
    t.string("cloud_topic", &S::cloud_topic).doc("sensor_msgs/PointCloud2 topic");
    t.strings("tf_topics", &S::tf_topics).doc("tf topics; one named tf_static is loaded as static");
    t.string("map_frame", &S::map_frame).doc("world frame ('/map' and 'map' alike)");
    t.boolean("strict_transforms", &S::strict_transforms)
        .doc("a cloud without a transform fails the run instead of being skipped");
    t.real("tf_wait_s", &S::tf_wait_s)
        .range(0, 3600)
        .unit_of("s")
        .doc("how far tf may run past a cloud's stamp before its transform counts as missing");
    return t;
  }();
  return table;
}

std::string check_common(const SourceParams& p) {
  const auto& offset = p.grid_offset;
  if (!offset.empty() && offset.size() != 2)
    return "grid_offset must be [] or [x, y], got " + std::to_string(offset.size()) + " values";
  if (p.cell > p.grid_size_m) return "cell must not exceed grid_size_m";
  return {};
}

const std::string& required_path(const SourceParams& p, const std::string& plugin) {
  if (p.path.empty())
    throw std::invalid_argument(
        "source '" + plugin + "': parameter 'path' is empty (set it in the graph or give --input)");
  return p.path;
}

// What the source knows about the scene: scene.yaml / name, grid, ground truth.
slots::Scene scene_for(const fs::path& path, const SourceParams& p) {
  slots::Scene scene;
  scene.info = stages::scene_info_for(path);
  const auto& offset = p.grid_offset;
  if (!scene.info.grid && offset.size() == 2) {
    stages::IndexEntry entry;
    entry.name = scene.info.name;
    entry.path = path;
    entry.offset = {offset[0], offset[1]};
    scene.info.grid = stages::grid_for_index_entry(entry, p.grid_size_m, p.cell);
  }
  const fs::path labels = p.labels.empty() ? stages::labels_path_for(path) : fs::path(p.labels);
  std::error_code ec;
  if (fs::exists(labels, ec)) {
    // Anything at the labels path is read, so a folder or an empty file is an error naming it,
    // never a scene silently taken as clean.
    scene.labels = stages::read_labels(labels);
    scene.has_labels = true;
  } else if (!p.labels.empty()) {
    throw std::invalid_argument("labels file '" + labels.string() + "' does not exist");
  }
  return scene;
}

/// A source over any RgbdReader.
class ReaderSource : public Source {
 public:
  ReaderSource(const NodeContext& ctx, const SourceParams& params, const fs::path& path,
               std::unique_ptr<stages::RgbdReader> reader)
      : reader_(std::move(reader)) {
    slots::Scene scene = scene_for(path, params);
    const auto size = reader_->size();
    std::string grid = "no grid";
    if (scene.info.grid)
      grid = "grid " + std::to_string(scene.info.grid->cols) + "x" +
             std::to_string(scene.info.grid->rows) + " cells of " +
             stages::format_double(scene.info.grid->cell) + " m";
    ctx.log->info("scene '{}' from {}: {} frames, {}, {}", scene.info.name, path.string(),
                  size ? std::to_string(*size) : std::string("?"), grid,
                  scene.has_labels ? std::to_string(scene.labels.size()) + " labels"
                                   : std::string("no labels"));
    ctx.run.scene.set(slots::kScene, std::move(scene));
  }

  bool next(Frame& frame) override {
    stages::RgbdSample sample;
    if (!reader_->next(sample)) return false;
    frame.timestamp = sample.timestamp;
    frame.cloud = std::move(sample.cloud);
    frame.world_from_camera = sample.world_from_camera;
    frame.intrinsics = sample.intrinsics;
    return true;
  }

  std::optional<std::size_t> size_hint() const override { return reader_->size(); }

  std::vector<std::string> report() const override {
    const stages::ReaderReport& r = reader_->report();
    std::vector<std::string> lines{r.summary()};
    for (const auto& example : r.examples) lines.push_back("  skipped: " + example);
    if (r.skipped > r.examples.size())
      lines.push_back("  (" + std::to_string(r.skipped - r.examples.size()) +
                      " more skips not listed)");
    return lines;
  }

 private:
  std::unique_ptr<stages::RgbdReader> reader_;
};

bool has_rosbag_magic(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[7] = {};
  in.read(magic, sizeof magic);
  return in.gcount() == 7 && std::string(magic, 7) == "#ROSBAG";
}

// ---------------------------------------------------------------------------
// sequence_folder
// ---------------------------------------------------------------------------
void register_sequence_folder(Registry& registry) {
  PluginSpec spec;
  spec.name = "sequence_folder";
  spec.kind = PluginKind::kSource;
  spec.description =
      "Reads a TUM RGB-D sequence folder (rgb.txt, depth.txt, groundtruth.txt, camera.yaml).";
  spec.params = sequence_folder_table().schema();
  spec.check = [](const Params& p) { return check_common(sequence_folder_table().read(p)); };
  spec.accepts_input = [](const fs::path& path) {
    std::error_code ec;
    return fs::is_directory(path, ec) && fs::is_regular_file(path / "rgb.txt", ec);
  };
  spec.example =
      "source:\n"
      "  plugin: sequence_folder\n"
      "  params: {path: data/office-paper1, max_time_difference: 0.02}\n";
  spec.slots.scene_provides = {SlotUse::of(slots::kScene)};
  spec.create_source = [](const NodeContext& ctx) -> std::unique_ptr<Source> {
    const ReaderSourceParams p = sequence_folder_table().read(ctx.params);
    const fs::path path = required_path(p, "sequence_folder");
    const stages::ReaderOptions& options = p;
    require_valid(options.validate(), ctx.node_name);
    return std::make_unique<ReaderSource>(
        ctx, p, path, std::make_unique<stages::SequenceFolderReader>(path, options));
  };
  registry.add(std::move(spec));
}

// ---------------------------------------------------------------------------
// ros_bag
// ---------------------------------------------------------------------------
void register_ros_bag(Registry& registry) {
  PluginSpec spec;
  spec.name = "ros_bag";
  spec.kind = PluginKind::kSource;
  spec.description =
      "Reads a ROS 1 bag of PointCloud2 clouds with poses from tf (the IPA dirt database).";
  spec.params = ros_bag_table().schema();
  spec.check = [](const Params& params) {
    const ReaderSourceParams p = ros_bag_table().read(params);
    if (auto why = check_common(p); !why.empty()) return why;
    if (p.cloud_topic.empty()) return std::string("cloud_topic must not be empty");
    if (p.tf_topics.empty()) return std::string("tf_topics must name at least one topic");
    if (p.map_frame.empty()) return std::string("map_frame must not be empty");
    return std::string();
  };
  // A name ending in .bag is taken even when missing, so the reader says what is wrong.
  spec.accepts_input = [](const fs::path& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return false;
    if (path.extension() == ".bag") return true;
    return fs::is_regular_file(path, ec) && has_rosbag_magic(path);
  };
  spec.example =
      "source:\n"
      "  plugin: ros_bag\n"
      "  params: {path: data/carpet-food.bag, cloud_topic: /cam3d/rgb/points, tf_topics: [/tf], "
      "map_frame: map}\n";
  spec.slots.scene_provides = {SlotUse::of(slots::kScene)};
  spec.create_source = [](const NodeContext& ctx) -> std::unique_ptr<Source> {
    const ReaderSourceParams p = ros_bag_table().read(ctx.params);
    const fs::path path = required_path(p, "ros_bag");
    const stages::ReaderOptions& options = p;
    require_valid(options.validate(), ctx.node_name);
    return std::make_unique<ReaderSource>(ctx, p, path,
                                          std::make_unique<stages::BagReader>(path, options));
  };
  registry.add(std::move(spec));
}

// ---------------------------------------------------------------------------
// dirt_database_index
// ---------------------------------------------------------------------------
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

/// A text file whose first two meaningful lines are a folder and a count.
bool looks_like_database_index(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || path.extension() == ".bag") return false;
  std::ifstream in(path, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  if (head.find('\0') != std::string::npos) return false;  // binary
  std::istringstream lines(head);
  std::vector<std::string> meaningful;
  for (std::string line; meaningful.size() < 2 && std::getline(lines, line);) {
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    meaningful.push_back(line);
  }
  if (meaningful.size() < 2) return false;
  const std::string& count = meaningful[1];
  return !count.empty() &&
         std::all_of(count.begin(), count.end(), [](unsigned char c) { return std::isdigit(c); });
}

void register_database_index(Registry& registry) {
  InputListSpec spec;
  spec.name = "dirt_database_index";
  spec.description =
      "The 2012 dirt_database.txt: a folder, a scene count, then 'scene x y' per line (grid "
      "offset, m)";
  spec.accepts = looks_like_database_index;
  spec.expand = [](const fs::path& path) {
    stages::DatabaseIndexOptions options;
    options.require_existing =
        false;  // a missing scene is reported when its run starts; the rest run
    std::vector<InputEntry> entries;
    for (const stages::IndexEntry& e : stages::read_database_index(path, options)) {
      InputEntry entry;
      entry.name = e.name;
      entry.path = e.path.lexically_normal();  // "db/./x.bag" -> "db/x.bag" in messages
      entry.source_params.emplace_back("grid_offset",
                                       "[" + stages::format_double(e.offset.x()) + ", " +
                                           stages::format_double(e.offset.y()) + "]");
      entries.push_back(std::move(entry));
    }
    return entries;
  };
  registry.add_input_list(std::move(spec));
}

}  // namespace

void register_sources(Registry& registry) {
  register_sequence_folder(registry);
  register_ros_bag(registry);
  register_database_index(registry);
}

}  // namespace dirtflow::plugins::io
