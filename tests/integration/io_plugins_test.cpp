// The io plugins end to end: the real plugin libraries loaded from the build's plugin
// folder, graphs/ipa2013.yaml run on a sequence folder and a bag written from synthetic
// frames, and the `dirtflow` executable run on a database index that lists both plus a
// missing scene. Checks the outputs against the published dirt map: map_server files
// (yaml-cpp + OpenCV), the 2012 .map grids, map.png and detections.jsonl.
#include <dirtflow/graph.h>
#include <dirtflow/plugin_loader.h>
#include <dirtflow/runner.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>

#include "common/slots.h"
#include "dirt_map/dirt_map.h"
#include "io/bag.h"
#include "io/labels.h"
#include "io/map_writers.h"
#include "io/sequence_folder.h"
#include "synth/synthetic_scene.h"

namespace {

namespace fs = std::filesystem;
using namespace dirtflow;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kFrames = 8;
constexpr int kBlankFrame = 3;  // written without depth: segmentation skips it

stages::SynthParams small_scene(stages::FloorType floor, stages::DirtGroup dirt,
                                std::uint64_t seed) {
  stages::SynthParams p;
  p.seed = seed;
  p.floor = floor;
  p.dirt = dirt;
  p.width = 320;
  p.height = 240;
  p.fx = p.fy = 262.5;
  p.cx = 159.5;
  p.cy = 119.5;
  p.frame_count = kFrames;
  p.start_time_s = 1305031102.0;   // ROS time must be positive (bags), like the database's stamps
  p.texture_resolution_m = 0.004;  // about a pixel's footprint at 320x240; halves the set-up time
  return p;
}

struct Data {
  fs::path root;
  fs::path folder;  // office-paper2 (sequence folder, scene.yaml, labels.xml)
  fs::path bag;     // kitchen-food.bag (+ kitchen-food.xml)
  fs::path index;   // both plus a missing scene
  stages::DirtLabels folder_labels, bag_labels;
  stages::GridSpec folder_grid;
  bool written = false;
};

Data* g_data = nullptr;

// Renders the recordings (once per process; ctest runs each test in its own process, so
// tests that need no recording do not pay for it).
void write_data(Data& d) {
  if (d.written) return;
  d.written = true;
  stages::SynthWorkspace ws;
  stages::SyntheticFrame f;
  {
    const stages::SyntheticScene scene(
        small_scene(stages::FloorType::kOffice, stages::DirtGroup::kPaper2, 1));
    d.folder = d.root / scene.scene_name();
    stages::CameraConfig camera{scene.intrinsics(), scene.depth_scale()};
    stages::SequenceFolderWriter writer(d.folder, camera);
    for (int i = 0; i < kFrames; ++i) {
      scene.render(i, f, ws);
      const cv::Mat depth = i == kBlankFrame ? cv::Mat::zeros(f.depth.size(), CV_16UC1) : f.depth;
      writer.write_frame(f.timestamp, f.cloud.colour, depth, f.world_from_camera);
    }
    d.folder_labels = scene.labels();
    d.folder_grid = scene.grid();
    writer.write_labels(scene.labels());
    stages::SceneInfo info{scene.scene_name(), scene.floor_name(), scene.dirt_group(),
                           scene.grid()};
    writer.write_scene(info);
    writer.close();
    // Drop the last depth entry: the reader skips that rgb entry and reports why.
    std::ifstream in(d.folder / "depth.txt");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.erase(text.find_last_of('\n', text.size() - 2) + 1);
    std::ofstream(d.folder / "depth.txt") << text;
  }
  {
    const stages::SyntheticScene scene(
        small_scene(stages::FloorType::kKitchen, stages::DirtGroup::kFood, 2));
    d.bag = d.root / (scene.scene_name() + ".bag");
    stages::BagWriter writer(d.bag);
    double last = 0;
    for (int i = 0; i < kFrames; ++i) {
      scene.render(i, f, ws);
      writer.write_tf("/tf", f.timestamp, {{"map", "cam3d_link", f.timestamp, f.world_from_camera}},
                      true);
      writer.write_cloud("/cam3d/rgb/points", f.timestamp, f.cloud, "/cam3d_link");
      last = f.timestamp;
    }
    // tf past the last cloud, so every cloud's transform is known to be complete.
    writer.write_tf("/tf", last + 0.05,
                    {{"map", "cam3d_link", last + 0.05, scene.pose(kFrames - 1)}}, true);
    writer.close();
    d.bag_labels = scene.labels();
    stages::write_labels(d.root / (scene.scene_name() + ".xml"), scene.labels());
  }
  d.index = d.root / "dirt_database.txt";
  std::ofstream(d.index) << "# test database\n.\n3\n"
                         << "office-paper2 0.5 0\n"
                         << "kitchen-food 1.5 0\n"
                         << "missing-scene 0 0\n";
}

class IoPluginsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    g_data = new Data;
    g_data->root =
        fs::temp_directory_path() / ("dirtflow_io_plugins_test_" + std::to_string(getpid()));
    fs::remove_all(g_data->root);
    fs::create_directories(g_data->root);
    registry_ = new Registry;
    loader_ = new PluginLoader(*registry_);
    loader_->load_directory(DIRTFLOW_PLUGIN_DIR);
  }
  static void TearDownTestSuite() {
    fs::remove_all(g_data->root);
    delete loader_;
    delete registry_;
    delete g_data;
  }

  static const Data& data() {
    write_data(*g_data);
    return *g_data;
  }

  static GraphConfig ipa2013_for(const fs::path& input) {
    GraphConfig graph =
        load_graph_file(fs::path(DIRTFLOW_SOURCE_DIR) / "graphs/ipa2013.yaml", *loader_);
    replace_source_for_input(graph, *registry_, input);
    return graph;
  }

  struct Run {
    RunStats stats;
    std::shared_ptr<const stages::DirtMap> map;
    std::optional<slots::Scene> scene;
    std::set<std::uint64_t> ok_frames;
    std::optional<CameraIntrinsics> intrinsics;  // of frame 0
    double first_timestamp = 0;
  };
  static Run run(const GraphConfig& graph, const fs::path& out) {
    RunOptions options;
    options.output_dir = out;
    Run r;
    options.on_frame = [&](const Frame& f) {
      if (f.ok()) r.ok_frames.insert(f.index);
      if (f.index == 0) {
        r.intrinsics = f.intrinsics;
        r.first_timestamp = f.timestamp;
      }
    };
    GraphRunner runner(graph, options);
    r.stats = runner.run();
    if (auto* m = runner.context().scene.find(slots::kDirtMap)) r.map = *m;
    if (auto* s = runner.context().scene.find(slots::kScene)) {
      r.scene.emplace();
      r.scene->info = s->info;
      r.scene->labels = s->labels;
      r.scene->has_labels = s->has_labels;
    }
    return r;
  }

  static Registry* registry_;
  static PluginLoader* loader_;
};
Registry* IoPluginsTest::registry_ = nullptr;
PluginLoader* IoPluginsTest::loader_ = nullptr;

// The map_server pair loads as map_server would and matches the map cell by cell.
void expect_map_server_matches(const fs::path& base, const stages::DirtMap& map) {
  const YAML::Node yaml = YAML::LoadFile(base.string() + ".yaml");
  EXPECT_EQ(yaml["image"].as<std::string>(), base.filename().string() + ".pgm");
  EXPECT_DOUBLE_EQ(yaml["resolution"].as<double>(), map.grid().cell);
  ASSERT_EQ(yaml["origin"].size(), 3u);
  EXPECT_DOUBLE_EQ(yaml["origin"][0].as<double>(), map.grid().origin.x());
  EXPECT_DOUBLE_EQ(yaml["origin"][1].as<double>(), map.grid().origin.y());
  EXPECT_EQ(yaml["mode"].as<std::string>(), "trinary");
  const cv::Mat pgm = cv::imread(base.string() + ".pgm", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(pgm.empty());
  ASSERT_EQ(pgm.type(), CV_8UC1);
  ASSERT_EQ(pgm.cols, map.grid().cols);
  ASSERT_EQ(pgm.rows, map.grid().rows);
  const cv::Mat expected =
      stages::map_server_image(map.grid(), map.dirty(), map.observations() > 0);
  EXPECT_EQ(cv::norm(pgm, expected, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(pgm != stages::kMapUnobserved), 0) << "no observed cell";
}

cv::Mat as_double(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  return d;
}

std::vector<nlohmann::json> read_jsonl(const fs::path& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

struct Cli {
  int exit_code = -1;
  std::string output;
};
// `environment`: more VAR=value settings for the command ("OPENCV_IO_MAX_IMAGE_PIXELS=1000").
Cli dirtflow_cli(const std::string& args, const std::string& environment = "") {
  const std::string cmd =
      environment + " DIRTFLOW_LOG_LEVEL=warn " + std::string(DIRTFLOW_EXE) + " " + args + " 2>&1";
  Cli r;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe)) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// ---------------------------------------------------------------------------

TEST_F(IoPluginsTest, RegistersSourcesSinksAndTheIndexList) {
  data();
  for (const char* name : {"sequence_folder", "ros_bag"}) {
    const PluginSpec* s = registry_->find(name);
    ASSERT_NE(s, nullptr) << name;
    EXPECT_EQ(s->kind, PluginKind::kSource);
  }
  for (const char* name : {"map_writer", "detections_writer"}) {
    const PluginSpec* s = registry_->find(name);
    ASSERT_NE(s, nullptr) << name;
    EXPECT_EQ(s->kind, PluginKind::kSink);
    EXPECT_TRUE(s->stateful);
  }
  const PluginSpec* folder = registry_->find("sequence_folder");
  const PluginSpec* bag = registry_->find("ros_bag");
  EXPECT_TRUE(folder->accepts_input(g_data->folder));
  EXPECT_FALSE(folder->accepts_input(g_data->bag));
  EXPECT_FALSE(folder->accepts_input(g_data->root));  // no rgb.txt
  EXPECT_TRUE(bag->accepts_input(g_data->bag));
  EXPECT_FALSE(bag->accepts_input(g_data->folder));
  EXPECT_FALSE(bag->accepts_input(g_data->index));
  // A bag without the extension is recognised by its #ROSBAG magic.
  const fs::path renamed = g_data->root / "renamed.dat";
  fs::copy_file(g_data->bag, renamed, fs::copy_options::overwrite_existing);
  EXPECT_TRUE(bag->accepts_input(renamed));
  fs::remove(renamed);

  const InputListSpec* list = registry_->input_list_for(g_data->index);
  ASSERT_NE(list, nullptr);
  EXPECT_EQ(list->name, "dirt_database_index");
  EXPECT_EQ(registry_->input_list_for(g_data->bag), nullptr);
  EXPECT_EQ(registry_->input_list_for(g_data->folder), nullptr);
  EXPECT_EQ(registry_->input_list_for(g_data->folder / "rgb.txt"),
            nullptr);  // line 2 is not a count
}

TEST_F(IoPluginsTest, IndexExpandsToOneEntryPerSceneWithItsGridOffset) {
  data();
  const auto entries = registry_->input_list_for(g_data->index)->expand(g_data->index);
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].name, "office-paper2");
  EXPECT_EQ(entries[0].path.lexically_normal(),
            (g_data->root / "office-paper2").lexically_normal());
  EXPECT_EQ(entries[1].name, "kitchen-food");
  EXPECT_EQ(entries[1].path.lexically_normal(),
            (g_data->root / "kitchen-food.bag").lexically_normal());
  EXPECT_EQ(entries[2].name, "missing-scene");  // kept: reported when its run starts
  ASSERT_EQ(entries[1].source_params.size(), 1u);
  EXPECT_EQ(entries[1].source_params[0].first, "grid_offset");
  EXPECT_EQ(entries[1].source_params[0].second, "[1.5, 0]");

  const fs::path bad = g_data->root / "bad_index.txt";
  std::ofstream(bad) << ".\n2\noffice-paper2 0 0\n";
  try {
    registry_->input_list_for(bad)->expand(bad);
    FAIL() << "count mismatch accepted";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad_index.txt"));
  }
}

TEST_F(IoPluginsTest, Ipa2013OnASequenceFolderWritesEveryOutput) {
  data();
  const GraphConfig graph = ipa2013_for(g_data->folder);
  EXPECT_EQ(graph.source.plugin, "sequence_folder");
  const fs::path out = g_data->root / "out_folder";
  const Run r = run(graph, out);
  ASSERT_TRUE(r.stats.errors.empty()) << r.stats.errors.front();
  EXPECT_EQ(r.stats.frames_in, std::uint64_t(kFrames - 1));  // one rgb entry without depth
  EXPECT_EQ(r.stats.frames_failed, 0u);
  EXPECT_GE(r.stats.frames_skipped, 1u);  // the blank frame
  EXPECT_EQ(r.ok_frames.count(kBlankFrame), 0u);
  ASSERT_FALSE(r.stats.source_report.empty());
  EXPECT_THAT(r.stats.source_report[0],
              HasSubstr(std::to_string(kFrames) + " entries, " + std::to_string(kFrames - 1) +
                        " frames, 1 skipped"));
  ASSERT_GE(r.stats.source_report.size(), 2u);
  EXPECT_THAT(r.stats.source_report[1], HasSubstr("no depth"));
  ASSERT_TRUE(r.intrinsics);  // from camera.yaml
  EXPECT_DOUBLE_EQ(r.intrinsics->fx, 262.5);
  EXPECT_EQ(r.intrinsics->width, 320);
  EXPECT_NEAR(r.first_timestamp, 1305031102.0, 0.05);

  // The scene the source published: scene.yaml and labels.xml.
  ASSERT_TRUE(r.scene);
  EXPECT_EQ(r.scene->info.name, "office-paper2");
  EXPECT_EQ(r.scene->info.floor, "office");
  EXPECT_EQ(r.scene->info.dirt, "paper2");
  ASSERT_TRUE(r.scene->info.grid);
  EXPECT_EQ(*r.scene->info.grid, g_data->folder_grid);
  EXPECT_TRUE(r.scene->has_labels);
  EXPECT_EQ(r.scene->labels.size(), g_data->folder_labels.size());

  ASSERT_TRUE(r.map);
  const stages::DirtMap& map = *r.map;
  EXPECT_EQ(map.frames(), int(r.ok_frames.size()));
  expect_map_server_matches(out / "dirt_map", map);

  const auto names = stages::map_text_names("office-paper2", 0.15);
  EXPECT_EQ(names.detections, "office-paper2-dt0.15-pv.map");
  EXPECT_EQ(cv::norm(stages::read_map_text(out / names.detections), as_double(map.detections()),
                     cv::NORM_INF),
            0.0);
  EXPECT_EQ(cv::norm(stages::read_map_text(out / names.observations), as_double(map.observations()),
                     cv::NORM_INF),
            0.0);
  const cv::Mat gt =
      stages::rasterise_labels(g_data->folder_labels, map.grid(), stages::LabelRaster::filled);
  EXPECT_GT(cv::countNonZero(gt), 0);
  EXPECT_EQ(cv::norm(stages::read_map_text(out / names.ground_truth), as_double(gt), cv::NORM_INF),
            0.0);

  const cv::Mat picture = cv::imread((out / "map.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(picture.empty());
  EXPECT_GE(picture.cols, map.grid().cols);  // 100 px/m > 20 px/m of the cells

  // One line per frame that no node skipped, in frame order.
  const auto lines = read_jsonl(out / "detections.jsonl");
  ASSERT_EQ(lines.size(), r.ok_frames.size());
  std::size_t i = 0;
  for (std::uint64_t frame : r.ok_frames) {
    EXPECT_EQ(lines[i]["frame"].get<std::uint64_t>(), frame);
    EXPECT_TRUE(lines[i]["detections"].is_array());
    ++i;
  }
  // Nothing temporary left behind.
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST_F(IoPluginsTest, Ipa2013OnABagWithAGridOffset) {
  data();
  GraphConfig graph = ipa2013_for(g_data->bag);
  EXPECT_EQ(graph.source.plugin, "ros_bag");
  graph.source.params.set("grid_offset", std::vector<double>{1.5, 0.0});
  const fs::path out = g_data->root / "out_bag";
  const Run r = run(graph, out);
  ASSERT_TRUE(r.stats.errors.empty()) << r.stats.errors.front();
  EXPECT_EQ(r.stats.frames_in, std::uint64_t(kFrames));
  EXPECT_EQ(r.stats.frames_failed, 0u);
  EXPECT_FALSE(r.intrinsics);  // bags carry no camera_info
  EXPECT_NEAR(r.first_timestamp, 1305031102.0, 0.05);
  ASSERT_TRUE(r.scene);
  EXPECT_EQ(r.scene->info.name, "kitchen-food");
  EXPECT_TRUE(r.scene->has_labels);  // kitchen-food.xml beside the bag
  EXPECT_EQ(r.scene->labels.size(), g_data->bag_labels.size());
  // The 2012 tool's grid: 10 m x 10 m of 5 cm cells centred on the offset.
  ASSERT_TRUE(r.scene->info.grid);
  const stages::GridSpec& grid = *r.scene->info.grid;
  EXPECT_EQ(grid.cols, 200);
  EXPECT_EQ(grid.rows, 200);
  EXPECT_NEAR(grid.origin.x(), -3.5, 1e-9);
  EXPECT_NEAR(grid.origin.y(), -5.0, 1e-9);
  ASSERT_TRUE(r.map);
  EXPECT_EQ(r.map->grid(), grid);  // dirt_map took the scene's grid (and did not need to grow)
  expect_map_server_matches(out / "dirt_map", *r.map);
  EXPECT_TRUE(fs::exists(out / "kitchen-food-gt.map"));
  EXPECT_TRUE(fs::exists(out / "kitchen-food-dt0.15-pv.map"));
  EXPECT_TRUE(fs::exists(out / "map.png"));
  EXPECT_EQ(read_jsonl(out / "detections.jsonl").size(), r.ok_frames.size());
}

TEST_F(IoPluginsTest, CliRunsAnIndexSceneBySceneAndReportsTheMissingOne) {
  data();
  const fs::path out = g_data->root / "out_index";
  const Cli r =
      dirtflow_cli("run " + (fs::path(DIRTFLOW_SOURCE_DIR) / "graphs/ipa2013.yaml").string() +
                   " --input " + g_data->index.string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("missing-scene"));
  EXPECT_THAT(r.output, HasSubstr("2 of 3 scenes"));
  for (const char* scene : {"office-paper2", "kitchen-food"}) {
    for (const char* file : {"dirt_map.yaml", "dirt_map.pgm", "map.png", "detections.jsonl"})
      EXPECT_TRUE(fs::exists(out / scene / file)) << scene << "/" << file << "\n" << r.output;
    EXPECT_TRUE(fs::exists(out / scene / (std::string(scene) + "-gt.map"))) << scene;
  }
  // The bag got the index's grid offset: 10 m x 10 m centred on (1.5, 0).
  const YAML::Node yaml = YAML::LoadFile((out / "kitchen-food" / "dirt_map.yaml").string());
  EXPECT_NEAR(yaml["origin"][0].as<double>(), -3.5, 1e-9);
  EXPECT_NEAR(yaml["origin"][1].as<double>(), -5.0, 1e-9);
  // The folder's scene.yaml grid wins over the index offset.
  const YAML::Node folder_yaml = YAML::LoadFile((out / "office-paper2" / "dirt_map.yaml").string());
  EXPECT_NEAR(folder_yaml["origin"][0].as<double>(), g_data->folder_grid.origin.x(), 1e-9);
}

// An index entry whose folder name is ".." must not write outside --out, and two entries with
// one name must not share (and overwrite) one output folder.
TEST_F(IoPluginsTest, IndexScenesWriteOnlyIntoTheirOwnFolderInsideOut) {
  data();
  fs::create_directories(g_data->folder / "sub");
  const fs::path index = g_data->root / "tricky_index.txt";
  const std::string scene = g_data->folder.filename().string();
  std::ofstream(index) << ".\n3\n"
                       << scene << " 0 0\n"
                       << scene << "/sub/.. 0 0\n"    // the same sequence, named ".."
                       << "./" << scene << " 0 0\n";  // the same name again
  const fs::path out = g_data->root / "out_tricky";
  const Cli r =
      dirtflow_cli("run " + (fs::path(DIRTFLOW_SOURCE_DIR) / "graphs/ipa2013.yaml").string() +
                   " --input " + index.string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("scene '..'"));
  EXPECT_THAT(r.output, HasSubstr("not a folder name inside --out"));
  EXPECT_THAT(r.output, HasSubstr("2 of 3 scenes"));
  EXPECT_TRUE(fs::exists(out / scene / "dirt_map.yaml")) << r.output;
  EXPECT_TRUE(fs::exists(out / (scene + "-2") / "dirt_map.yaml")) << r.output;
  // Nothing landed next to --out (where "<out>/.." would have written).
  for (const char* file : {"dirt_map.yaml", "dirt_map.pgm", "map.png", "detections.jsonl"})
    EXPECT_FALSE(fs::exists(g_data->root / file)) << file;
}

// ---- errors ----------------------------------------------------------------

// An index that lists no scenes ran nothing and said "0 of 0 scenes ran without error", exit 0;
// a folder that is no sequence folder only said that no source reads it.
TEST_F(IoPluginsTest, AnEmptyIndexAndAFolderWithoutListsAreUsageErrors) {
  const fs::path index = g_data->root / "empty_index.txt";
  std::ofstream(index) << ".\n0\n";
  const fs::path out = g_data->root / "out_empty_index";
  const std::string graph = (fs::path(DIRTFLOW_SOURCE_DIR) / "graphs/ipa2013.yaml").string();
  Cli r = dirtflow_cli("run " + graph + " --input " + index.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--input '" + index.string() +
                                  "': the list names no scenes; nothing was run"));
  EXPECT_FALSE(fs::exists(out));
  const fs::path folder = g_data->root / "not_a_sequence";
  fs::create_directories(folder);
  r = dirtflow_cli("run " + graph + " --input " + folder.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no source plugin reads '" + folder.string() +
                                  "' (a folder without rgb.txt, so no sequence folder)"));
  r = dirtflow_cli("run " + graph + " --input " + (folder / "missing").string() + " --out " +
                   out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(it does not exist)"));
  EXPECT_FALSE(fs::exists(out));
}

// `--set source.*` with an --input that switches the source: applied to the reader of the input
// (the graph's synthetic_scene has no max_time_difference), or refused when it has no such
// parameter (never silently dropped).
TEST_F(IoPluginsTest, CliSourceOverridesFollowTheInput) {
  data();
  const std::string graph = (fs::path(DIRTFLOW_SOURCE_DIR) / "graphs/ipa2013.yaml").string();
  const Cli ok = dirtflow_cli("run " + graph + " --input " + g_data->folder.string() +
                              " --set source.max_time_difference=0.05 --out " +
                              (g_data->root / "out_set_ok").string() + " --quiet");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const Cli bad = dirtflow_cli("run " + graph + " --input " + g_data->folder.string() +
                               " --set source.floor=office --out " +
                               (g_data->root / "out_set_bad").string() + " --quiet");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("--set 'source.floor=office': error: source plugin "
                                    "'sequence_folder' (chosen for --input"));
  EXPECT_THAT(bad.output, HasSubstr("has no parameter 'floor'"));
}

// The map writers read the final map and T_d from the run, published by the dirt_map node
// at its finish() and the dirt_threshold node at its creation: a graph without them is refused
// before any frame, naming the sink and what it lacks.
TEST_F(IoPluginsTest, MapWriterWithoutADirtMapFailsValidation) {
  const fs::path graph = g_data->root / "no_map.yaml";
  std::ofstream(graph) << "name: no_map\n"
                          "source: {plugin: sequence_folder, params: {path: x}}\n"
                          "sinks:\n"
                          "  - {name: out, plugin: map_writer}\n";
  const Cli r = dirtflow_cli("validate " + graph.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(graph.string() +
                                  ":4:5: error: sink 'out' needs the run value "
                                  "'dirt_map' (" +
                                  SlotUse::of(slots::kDirtMap).type +
                                  ") at the end of the run, but no upstream node publishes it; "
                                  "add a node that does (plugin dirt_map)\n"));
  EXPECT_THAT(r.output,
              HasSubstr(graph.string() + ":4:5: error: sink 'out' needs the run value "
                                         "'dirt_threshold' (double) at the end of the run, but no "
                                         "upstream node publishes it; add a node that does (plugin "
                                         "dirt_threshold)\n"));
  EXPECT_THAT(r.output, HasSubstr("2 errors"));
  // Without the .map grids it needs no T_d.
  std::ofstream(graph) << "name: no_map\n"
                          "source: {plugin: sequence_folder, params: {path: x}}\n"
                          "sinks:\n"
                          "  - {name: out, plugin: map_writer, params: {text_maps: false}}\n";
  const Cli no_text = dirtflow_cli("validate " + graph.string());
  EXPECT_EQ(no_text.exit_code, 2) << no_text.output;
  EXPECT_THAT(no_text.output, HasSubstr("'dirt_map'"));
  EXPECT_THAT(no_text.output, Not(HasSubstr("'dirt_threshold'")));
}

// T_d is set once, on the threshold node; the .map names follow it (formats spec: the 2012
// tool's <scene>-dt<T_d>-pv.map, T_d written as the tool wrote it: 0.2).
TEST_F(IoPluginsTest, TheThresholdNodesTdNamesTheMapFiles) {
  data();
  const std::string graph = (fs::path(DIRTFLOW_SOURCE_DIR) / "graphs/ipa2013.yaml").string();
  const fs::path out = g_data->root / "out_td";
  const Cli r =
      dirtflow_cli("run " + graph + " --input " + g_data->folder.string() +
                   " --set threshold.dirt_threshold=0.2 --out " + out.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(out / "office-paper2-dt0.2-pv.map"));
  EXPECT_TRUE(fs::is_regular_file(out / "office-paper2-dt0.2-no.map"));
  EXPECT_TRUE(fs::is_regular_file(out / "office-paper2-gt.map"));
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr("dt0.15"))) << entry.path();

  // The writer's own copy of T_d is gone, and saying so names where T_d lives.
  const Cli old = dirtflow_cli("validate " + graph + " --set map_out.dirt_threshold_label=0.2");
  EXPECT_EQ(old.exit_code, 2) << old.output;
  EXPECT_THAT(old.output, HasSubstr("--set 'map_out.dirt_threshold_label=0.2': error: sink "
                                    "'map_out': parameter 'dirt_threshold_label' of plugin "
                                    "'map_writer' was removed: the .map names take T_d from the "
                                    "graph's dirt_threshold node (its parameter dirt_threshold), "
                                    "so set it there only"));
}

// A source chosen for --input is checked like the graph's own: its plugin's rules included, so
// a bag without a cloud topic is a configuration error (exit 2) before anything runs.
TEST_F(IoPluginsTest, TheInputsSourceIsCheckedByItsPluginBeforeTheRun) {
  const std::string graph = (fs::path(DIRTFLOW_SOURCE_DIR) / "graphs/ipa2013.yaml").string();
  const fs::path bag = g_data->root / "x.bag";
  const std::string expected =
      "--input '" + bag.string() + "': error: source: cloud_topic must not be empty\n";
  const std::string out = " --out " + (g_data->root / "out_no_topic").string();
  for (const std::string command : {"validate", "run"}) {
    const Cli r = dirtflow_cli(command + " " + graph + " --input " + bag.string() +
                               " --set 'source.cloud_topic=\"\"'" + (command == "run" ? out : ""));
    EXPECT_EQ(r.exit_code, 2) << command << r.output;
    EXPECT_THAT(r.output, HasSubstr(expected)) << command;
  }
  EXPECT_FALSE(fs::exists(g_data->root / "out_no_topic"));
}

TEST_F(IoPluginsTest, SourceWithoutPathCannotStart) {
  const GraphConfig graph = load_graph_string("name: no_path\nsource: {plugin: sequence_folder}\n",
                                              "no_path.yaml", *loader_);
  RunOptions options;
  options.output_dir = g_data->root / "out_no_path";
  GraphRunner runner(graph, options);
  try {
    runner.run();
    FAIL() << "ran without a path";
  } catch (const RunError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'path' is empty"));
  }
}

TEST_F(IoPluginsTest, MissingBagNamesTheFile) {
  GraphConfig graph = ipa2013_for(g_data->root / "nowhere.bag");
  RunOptions options;
  options.output_dir = g_data->root / "out_nowhere";
  GraphRunner runner(graph, options);
  try {
    runner.run();
    FAIL() << "ran on a missing bag";
  } catch (const RunError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nowhere.bag"));
  }
}

TEST_F(IoPluginsTest, TwoWritersOfOneOutputFileFailValidation) {
  // Each pair would overwrite the other's file at the end of the run.
  const fs::path graph = g_data->root / "clash.yaml";
  std::ofstream(graph) << R"(name: clash
source: {plugin: sequence_folder, params: {path: x}}
sinks:
  - {name: map_a, plugin: map_writer, params: {picture: false}}
  - {name: map_b, plugin: map_writer, params: {picture_file: other.png}}
  - {name: detections, plugin: detections_writer, params: {file: other.png}}
  - {name: pictures, plugin: frame_debug_writer, params: {folder: dirt_map.yaml}}
)";
  const Cli r = dirtflow_cli("validate " + graph.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const std::string at = graph.string() + ":5:5: error: ";
  EXPECT_THAT(r.output, HasSubstr(at + "sink 'map_b' and sink 'map_a' (line 4) both write "
                                       "'dirt_map.pgm' into the output folder"));
  EXPECT_THAT(r.output, HasSubstr(at + "sink 'map_b' and sink 'map_a' (line 4) both write "
                                       "'<scene>-dt<T_d>-pv.map' into the output folder"));
  EXPECT_THAT(r.output, HasSubstr(graph.string() +
                                  ":6:5: error: sink 'detections' and sink "
                                  "'map_b' (line 5) both write 'other.png' into the output folder; "
                                  "give one of them another file name"));
  EXPECT_THAT(r.output, HasSubstr(graph.string() +
                                  ":7:5: error: sink 'pictures' and sink "
                                  "'map_a' (line 4) both write 'dirt_map.yaml/' into the output "
                                  "folder; give one of them another folder name"));
  // One with the run's scene in its .map names, one with a fixed scene: the same files when the
  // source's scene is called 'b'.
  std::ofstream(graph) << R"(name: clash_by_scene
source: {plugin: sequence_folder, params: {path: x}}
sinks:
  - {name: map_a, plugin: map_writer, params: {picture: false}}
  - {name: map_b, plugin: map_writer, params: {basename: b, scene: b, picture_file: b.png}}
)";
  const Cli by_scene = dirtflow_cli("validate " + graph.string());
  EXPECT_EQ(by_scene.exit_code, 2) << by_scene.output;
  EXPECT_THAT(by_scene.output,
              HasSubstr(graph.string() +
                        ":5:5: error: sink 'map_b' and sink 'map_a' (line 4) both "
                        "write 'b-dt<T_d>-pv.map' into the output folder when the scene is named "
                        "'b'; give both writers a fixed scene name, or another name"));
  // Told apart by their names, the same writers validate.
  std::ofstream(graph) << R"(name: apart
source: {plugin: sequence_folder, params: {path: x}}
sinks:
  - {name: map_a, plugin: map_writer, params: {picture: false, scene: a}}
  - {name: map_b, plugin: map_writer, params: {basename: b, scene: b, picture_file: b.png}}
  - {name: detections, plugin: detections_writer}
  - {name: pictures, plugin: frame_debug_writer}
)";
  const Cli ok = dirtflow_cli("validate " + graph.string());
  EXPECT_THAT(ok.output, Not(HasSubstr("into the output folder")));
}

TEST_F(IoPluginsTest, EvalIntoALockedOutputFolderIsRefusedAtOnce) {
  if (!registry_->find_command("eval")) GTEST_SKIP() << "the eval plugin is not built";
  const fs::path out = g_data->root / "eval_locked";
  fs::create_directories(out);
  // This process stands for a run already writing there.
  const int held = ::open((out / ".dirtflow.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX | LOCK_NB), 0);
  const Cli r = dirtflow_cli(
      "eval --graph " + (fs::path(DIRTFLOW_SOURCE_DIR) / "graphs/default.yaml").string() +
      " --synthetic --floors kitchen --groups food --frames 2 --no-plots --out " + out.string());
  ::close(held);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("dirtflow eval: output folder '" + out.string() +
                                  "' is in use: another dirtflow run holds its lock"));
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{".dirtflow.lock"});
}

// A PNG whose header says width x height, followed by one byte of image data: enough for a
// decoder to read the header, nothing to decode.
std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string png_claiming(std::uint32_t width, std::uint32_t height) {
  auto crc32 = [](const std::string& bytes) {
    std::uint32_t c = 0xffffffffu;
    for (unsigned char b : bytes) {
      c ^= b;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
  };
  auto be32 = [](std::uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be32(std::uint32_t(data.size())) + type + data + be32(crc32(type + data));
  };
  const std::string header = be32(width) + be32(height) + std::string{8, 2, 0, 0, 0};  // 8-bit RGB
  const std::string one_zero_byte("\x78\x01\x01\x01\x00\xfe\xff\x00\x00\x01\x00\x01", 12);  // zlib
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", header) +
         chunk("IDAT", one_zero_byte) + chunk("IEND", "");
}

TEST_F(IoPluginsTest, AnImageDeclaringTooManyPixelsIsNotDecoded) {
  data();
  const fs::path folder = g_data->root / "huge_image";
  fs::remove_all(folder);
  fs::copy(g_data->folder, folder, fs::copy_options::recursive);
  std::ifstream rgb_list(folder / "rgb.txt");
  std::string line;
  while (std::getline(rgb_list, line) && (line.empty() || line[0] == '#')) {
  }
  const fs::path first_rgb = folder / line.substr(line.find(' ') + 1);
  // 30000 x 30000 = 900 megapixels: under OpenCV's default limit (2^30), over dirtflow's.
  std::ofstream(first_rgb, std::ios::binary) << png_claiming(30000, 30000);
  const fs::path out = g_data->root / "out_huge_image";
  const std::string graph = (fs::path(DIRTFLOW_SOURCE_DIR) / "graphs/ipa2013.yaml").string();
  // An earlier, good run into the same folder: its map must survive the failed run.
  fs::remove_all(out);
  Cli r = dirtflow_cli("run " + graph + " --input " + g_data->folder.string() + " --out " +
                       out.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string good_map = read_file(out / "dirt_map.pgm");
  ASSERT_FALSE(good_map.empty());
  r = dirtflow_cli("run " + graph + " --input " + folder.string() + " --out " + out.string() +
                   " --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(first_rgb.string() +
                                  ": the image header declares more pixels "
                                  "than the limit (OPENCV_IO_MAX_IMAGE_PIXELS=100000000)"));
  EXPECT_THAT(r.output, HasSubstr("no frame was processed: outputs not written"));
  EXPECT_EQ(read_file(out / "dirt_map.pgm"), good_map);
  // A limit the user sets stays: here one below a 320x240 frame.
  r = dirtflow_cli("run " + graph + " --input " + g_data->folder.string() + " --out " +
                       out.string() + " --quiet",
                   "OPENCV_IO_MAX_IMAGE_PIXELS=1000");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr("declares more pixels than the limit (OPENCV_IO_MAX_IMAGE_PIXELS=1000)"));
}

TEST_F(IoPluginsTest, BadParametersFailGraphValidationWithPositions) {
  const std::string base =
      "name: bad\nsource: {plugin: sequence_folder, params: {path: x, grid_offset: ";
  auto error_of = [&](const std::string& yaml) {
    try {
      load_graph_string(yaml, "bad.yaml", *loader_);
    } catch (const ConfigError& e) {
      return std::string(e.what()) +
             (e.diagnostics().empty() ? "" : " | " + e.diagnostics()[0].str());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of(base + "[1, 2, 3]}}\n"), HasSubstr("grid_offset must be [] or [x, y]"));
  const std::string src =
      "name: bad\nsource: {plugin: sequence_folder, params: {path: x}}\nsinks:\n";
  EXPECT_THAT(error_of(src + "  - {name: o, plugin: map_writer, params: {basename: a/b}}\n"),
              HasSubstr("basename must be a file name"));
  EXPECT_THAT(
      error_of(src + "  - {name: o, plugin: map_writer, params: {dirt_threshold_label: high}}\n"),
      HasSubstr("parameter 'dirt_threshold_label' of plugin 'map_writer' was removed"));
  EXPECT_THAT(
      error_of(src + "  - {name: o, plugin: map_writer, params: {picture_file: map.gif}}\n"),
      HasSubstr("picture_file must end in .png"));
  EXPECT_THAT(
      error_of(src + "  - {name: o, plugin: detections_writer, params: {file: ../x.jsonl}}\n"),
      HasSubstr("file must be a file name"));
  EXPECT_THAT(error_of(src + "  - {name: o, plugin: map_writer, params: {free_thresh: 0.9}}\n"),
              HasSubstr("bad.yaml:"));
}

}  // namespace
