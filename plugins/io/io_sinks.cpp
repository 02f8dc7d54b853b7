// Sinks: the dirt map files and the per-frame detections.
//
//   map_writer         at finish(): <basename>.pgm/.yaml (ROS map_server), the 2012 .map
//                      grids (<scene>-gt.map when labels are known, <scene>-dt<T_d>-pv.map,
//                      <scene>-dt<T_d>-no.map) and map.png (the map picture over the floor
//                      mosaic), all into the run's output folder, each file atomically.
//                      Needs a dirt_map node upstream (it publishes slots::kDirtMap at its
//                      finish(), which the runner calls before this sink's) and, for the .map
//                      names, the dirt_threshold node's T_d (slots::kDirtThreshold); both are
//                      declared in its contract, so validation refuses a graph without them.
//   detections_writer  JSON Lines, one line per frame that reached it; frames skipped or
//                      failed upstream are not written (a sink's default `after` is every
//                      node without successor, so with the default a frame is written
//                      exactly when no node skipped it). The file appears at finish().
//
// YAML example:
//   sinks:
//     - name: map_out
//       plugin: map_writer
//       params: {basename: dirt_map, picture: true}
//     - name: detections_out
//       plugin: detections_writer
//       params: {file: detections.jsonl}
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "common/plugin_support.h"
#include "common/slots.h"
#include "dirt_map/dirt_map.h"
#include "io/atomic_file.h"
#include "io/detections_writer.h"
#include "io/labels.h"
#include "io/map_writers.h"
#include "io_plugins.h"
#include "mosaic/floor_mosaic.h"
#include "mosaic/map_picture.h"

namespace dirtflow::plugins::io {
namespace {

namespace fs = std::filesystem;

/// Empty when `name` is a plain file name (no folder part), else why not.
std::string check_file_name(const std::string& param, const std::string& name) {
  if (name.empty()) return param + " must not be empty";
  if (name.find('/') != std::string::npos || name == "." || name == "..")
    return param +
           " must be a file name without folders (the files go into the run's output folder), got "
           "'" +
           name + "'";
  return {};
}

// ---------------------------------------------------------------------------
// map_writer
// ---------------------------------------------------------------------------
struct MapWriterParams {
  bool map_server = true;
  std::string basename = "dirt_map";
  stages::MapServerParams map_server_options;
  bool text_maps = true;
  std::string scene;  // empty = the source's scene name
  stages::LabelRaster label_raster = stages::LabelRaster::filled;
  bool picture = true;
  std::string picture_file = "map.png";
  stages::MapPictureOptions picture_options;
};

const ParamTable<MapWriterParams>& map_writer_table() {
  static const auto table = [] {
    using S = MapWriterParams;
    ParamTable<stages::MapServerParams> map_server;
    map_server.real("occupied_thresh", &stages::MapServerParams::occupied_thresh)
        .range(0, 1)
        .doc("map_server occupied_thresh written to the .yaml");
    map_server.real("free_thresh", &stages::MapServerParams::free_thresh)
        .range(0, 1)
        .doc("map_server free_thresh written to the .yaml");
    ParamTable<stages::MapPictureOptions> picture;
    picture.real("pixels_per_metre", &stages::MapPictureOptions::pixels_per_metre)
        .range(1, 1000)
        .unit_of("px/m")
        .doc("picture resolution (reduced so that no side exceeds 8000 px)");
    picture.boolean("north_up", &stages::MapPictureOptions::north_up)
        .doc("world +y up in the picture, like RViz");

    ParamTable<S> t;
    t.boolean("map_server", &S::map_server)
        .doc("write <basename>.pgm and <basename>.yaml (ROS map_server)");
    t.string("basename", &S::basename).doc("file name (without extension) of the map_server files");
    t.include(&S::map_server_options, map_server);
    t.boolean("text_maps", &S::text_maps)
        .doc(
            "write the 2012 .map grids: <scene>-dt<T_d>-pv.map, -no.map, and -gt.map when "
            "labels are known");
    t.string("scene", &S::scene)
        .doc("scene name in the .map names; empty = the source's scene name");
    t.enumeration("label_raster", &S::label_raster, {"filled", "ipa_cross"},
                  stages::parse_label_raster)
        .doc(
            "ground-truth cells of a label: its filled rectangle, or the 2012 tool's '+' of its "
            "axes");
    t.boolean("picture", &S::picture)
        .doc("write the map picture (floor mosaic, dirty cells, labels)");
    t.string("picture_file", &S::picture_file).doc("file name of the picture (.png or .jpg)");
    t.include(&S::picture_options, picture);
    return t;
  }();
  return table;
}

class MapWriterNode : public Node {
 public:
  explicit MapWriterNode(const NodeContext& ctx)
      : name_(ctx.node_name),
        run_(ctx.run),
        log_(ctx.log),
        p_(map_writer_table().read(ctx.params)) {}

  void process(Frame&) override {}

  void finish() override {
    // Validation has checked that an upstream dirt_map publishes the map; a dirt_map that
    // finished without one is a bug, reported as a failure rather than a crash.
    const auto* map_ptr = run_.scene.find(slots::kDirtMap);
    if (!map_ptr || !*map_ptr)
      throw std::runtime_error("node '" + name_ + "': no dirt map was published");
    const stages::DirtMap& map = **map_ptr;
    if (map.grid().empty())
      throw std::runtime_error("node '" + name_ + "': the dirt map is empty (" +
                               std::to_string(map.frames()) + " frames mapped); nothing to write");
    const slots::Scene* scene = run_.scene.find(slots::kScene);
    std::string scene_name = p_.scene;
    if (scene_name.empty() && scene) scene_name = scene->info.name;
    if (scene_name.empty()) scene_name = "scene";

    const fs::path out = run_.output_dir;
    std::error_code ec;
    fs::create_directories(out, ec);
    const cv::Mat dirty = map.dirty();
    const cv::Mat decided = map.decided_observations();
    const cv::Mat observed = decided > 0;
    std::vector<std::string> written;

    if (p_.map_server) {
      const fs::path base = out / p_.basename;
      stages::write_map_server(base, map.grid(), dirty, observed, p_.map_server_options);
      written.push_back(base.filename().string() + ".pgm/.yaml");
    }
    if (p_.text_maps) {
      const double t_d = run_.scene.get(slots::kDirtThreshold);
      const stages::MapTextNames names = stages::map_text_names(scene_name, t_d);
      stages::write_map_text(out / names.detections, map.dirt_detections());
      stages::write_map_text(out / names.observations, decided);
      written.push_back(names.detections);
      written.push_back(names.observations);
      if (scene && scene->has_labels) {
        stages::write_map_text(
            out / names.ground_truth,
            stages::rasterise_labels(scene->labels, map.grid(), p_.label_raster));
        written.push_back(names.ground_truth);
      }
    }
    if (p_.picture) {
      written.push_back(write_picture(out, map, scene));
    }
    log_->info("{} frames, {}x{} cells of {} m -> {}: {}", map.frames(), map.grid().cols,
               map.grid().rows, map.grid().cell, out.string(), fmt_list(written));
  }

 private:
  static std::string fmt_list(const std::vector<std::string>& items) {
    std::string s;
    for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
    return s;
  }

  std::string write_picture(const fs::path& out, const stages::DirtMap& map,
                            const slots::Scene* scene) {
    stages::MapPictureOptions options = p_.picture_options;
    // Keep the picture a size image viewers open: at most kMaxPictureSide px per side.
    const double extent = std::max(map.grid().cols, map.grid().rows) * map.grid().cell;
    if (extent * options.pixels_per_metre > kMaxPictureSide) {
      const double reduced = std::floor(kMaxPictureSide / extent);
      log_->warn("map picture: {} px/m would give {:.0f} px; using {} px/m",
                 options.pixels_per_metre, extent * options.pixels_per_metre,
                 std::max(1.0, reduced));
      options.pixels_per_metre = std::max(1.0, reduced);
    }
    const auto* mosaic_ptr = run_.scene.find(slots::kFloorMosaic);
    const stages::FloorMosaic* mosaic =
        mosaic_ptr && *mosaic_ptr && !(*mosaic_ptr)->empty() ? mosaic_ptr->get() : nullptr;
    stages::MapLayers layers{map.grid(), map.decided_observations(), map.dirty()};
    static const stages::DirtLabels kNoLabels;
    const cv::Mat picture =
        stages::render_map_picture(mosaic, layers, scene ? scene->labels : kNoLabels, options);
    const fs::path file = out / p_.picture_file;
    std::vector<uchar> bytes;
    if (!cv::imencode(file.extension().string(), picture, bytes))
      throw std::runtime_error("node '" + name_ + "': cannot encode " + file.string());
    stages::write_file_atomically(
        file, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    return file.filename().string();
  }

  static constexpr double kMaxPictureSide = 8000.0;
  std::string name_;
  RunContext& run_;
  std::shared_ptr<spdlog::logger> log_;
  MapWriterParams p_;
};

// The files map_writer writes for these parameters, as MapWriterNode::finish() names them. The
// scene part of the .map names is the source's scene name when `scene` is empty, and T_d is
// the threshold node's, both known only at run time: "<scene>" and "<T_d>" stand for them (two
// such writers in one graph collide all the same).
std::vector<std::string> map_writer_output_files(const Params& params) {
  const MapWriterParams p = map_writer_table().read(params);
  std::vector<std::string> files;
  if (p.map_server) {
    files.push_back(p.basename + ".pgm");
    files.push_back(p.basename + ".yaml");
  }
  if (p.text_maps) {
    const std::string scene = p.scene.empty() ? "<scene>" : p.scene;
    const stages::MapTextNames names = stages::map_text_names(scene, "<T_d>");
    files.insert(files.end(), {names.detections, names.observations, names.ground_truth});
  }
  if (p.picture) files.push_back(p.picture_file);
  return files;
}

void register_map_writer(Registry& registry) {
  PluginSpec spec;
  spec.name = "map_writer";
  spec.kind = PluginKind::kSink;
  spec.stateful = true;
  spec.description =
      "Writes the dirt map at the end: map_server .pgm/.yaml, the 2012 .map grids and a PNG "
      "picture.";
  spec.params = map_writer_table().schema();
  spec.check = [](const Params& params) {
    const MapWriterParams p = map_writer_table().read(params);
    if (auto why = check_file_name("basename", p.basename); !why.empty()) return why;
    if (auto why = check_file_name("picture_file", p.picture_file); !why.empty()) return why;
    const std::string ext = fs::path(p.picture_file).extension().string();
    if (ext != ".png" && ext != ".jpg" && ext != ".jpeg")
      return "picture_file must end in .png, .jpg or .jpeg, got '" + p.picture_file + "'";
    if (!p.scene.empty())
      if (auto why = check_file_name("scene", p.scene); !why.empty()) return why;
    return p.map_server_options.validate();
  };
  spec.example =
      "sinks:\n"
      "  - name: map_out\n"
      "    plugin: map_writer\n"
      "    params: {basename: dirt_map, picture: true}\n";
  spec.contract = [](const Params& p) {
    SlotContract c;
    c.finish_reads = {SlotUse::of(slots::kDirtMap)};
    if (map_writer_table().read(p).text_maps)
      c.finish_reads.push_back(SlotUse::of(slots::kDirtThreshold));
    return c;
  };
  spec.retired_params = {
      {"dirt_threshold_label",
       "the .map names take T_d from the graph's dirt_threshold node (its parameter "
       "dirt_threshold), so set it there only"}};
  spec.output_files = map_writer_output_files;
  spec.create_node = [](const NodeContext& ctx) { return std::make_unique<MapWriterNode>(ctx); };
  registry.add(std::move(spec));
}

// ---------------------------------------------------------------------------
// detections_writer
// ---------------------------------------------------------------------------
struct DetectionsWriterParams {
  std::string file = "detections.jsonl";
};

const ParamTable<DetectionsWriterParams>& detections_writer_table() {
  static const auto table = [] {
    ParamTable<DetectionsWriterParams> t;
    t.string("file", &DetectionsWriterParams::file).doc("file name in the run's output folder");
    return t;
  }();
  return table;
}

class DetectionsWriterNode : public Node {
 public:
  explicit DetectionsWriterNode(const NodeContext& ctx)
      : log_(ctx.log), file_(ctx.run.output_dir / detections_writer_table().read(ctx.params).file) {
    std::error_code ec;
    fs::create_directories(ctx.run.output_dir, ec);
    writer_ = std::make_unique<stages::DetectionsWriter>(file_);
  }
  void process(Frame& frame) override {
    writer_->write_frame(frame.index, frame.timestamp, frame.get(slots::kDetections));
  }
  void finish() override {
    writer_->close();
    log_->info("{} frames of detections -> {}", writer_->frames_written(), file_.string());
  }

 private:
  std::shared_ptr<spdlog::logger> log_;
  fs::path file_;
  std::unique_ptr<stages::DetectionsWriter> writer_;
};

void register_detections_writer(Registry& registry) {
  PluginSpec spec;
  spec.name = "detections_writer";
  spec.kind = PluginKind::kSink;
  spec.stateful = true;
  spec.description =
      "Writes each frame's world detections as JSON Lines (frames skipped upstream are not "
      "written).";
  spec.params = detections_writer_table().schema();
  spec.check = [](const Params& p) {
    return check_file_name("file", detections_writer_table().read(p).file);
  };
  spec.output_files = [](const Params& p) {
    return std::vector<std::string>{detections_writer_table().read(p).file};
  };
  spec.slots.reads = {SlotUse::of(slots::kDetections)};
  spec.example =
      "sinks:\n"
      "  - name: detections_out\n"
      "    plugin: detections_writer\n"
      "    params: {file: detections.jsonl}\n";
  spec.create_node = [](const NodeContext& ctx) {
    return std::make_unique<DetectionsWriterNode>(ctx);
  };
  registry.add(std::move(spec));
}

}  // namespace

void register_sinks(Registry& registry) {
  register_map_writer(registry);
  register_detections_writer(registry);
}

}  // namespace dirtflow::plugins::io
