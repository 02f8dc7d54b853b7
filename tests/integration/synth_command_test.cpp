// `dirtflow synth`: a scene written as a sequence folder reads back as the same
// frames, labels and metadata; bad parameters are usage errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "io/config_files.h"
#include "io/labels.h"
#include "io/sequence_folder.h"
#include "synth/synthetic_scene.h"

namespace {

namespace fs = std::filesystem;
namespace stages = dirtflow::stages;
using ::testing::HasSubstr;

struct Result {
  int exit_code = -1;
  std::string output;
};

Result run(const std::string& args) {
  const std::string cmd =
      "DIRTFLOW_LOG_LEVEL=warn " + std::string(DIRTFLOW_EXE) + " " + args + " 2>&1";
  Result r;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe)) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class SynthCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dirtflow_synth_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(SynthCommandTest, WritesASequenceFolderThatReadsBackAsTheScene) {
  const fs::path out = dir_ / "kitchen-food";
  const Result r =
      run("synth --out " + out.string() +
          " --floor kitchen --dirt food --seed 4 --frames 6 --set texture_resolution_m=0.004");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"rgb.txt", "depth.txt", "groundtruth.txt", "camera.yaml", "labels.xml", "scene.yaml"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  stages::SynthParams p;
  p.floor = stages::FloorType::kKitchen;
  p.dirt = stages::DirtGroup::kFood;
  p.seed = 4;
  p.frame_count = 6;
  p.texture_resolution_m = 0.004;
  const stages::SyntheticScene scene(p);

  const stages::SceneInfo info = stages::read_scene_yaml(out / "scene.yaml");
  EXPECT_EQ(info.floor, "kitchen");
  EXPECT_EQ(info.dirt, "food");
  ASSERT_TRUE(info.grid.has_value());
  EXPECT_EQ(*info.grid, scene.grid());

  const stages::DirtLabels labels = stages::read_labels(out / "labels.xml");
  ASSERT_EQ(labels.size(), scene.labels().size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    EXPECT_EQ(labels[i].text, scene.labels()[i].text);
    EXPECT_LT((labels[i].centre - scene.labels()[i].centre).norm(), 1e-6);
  }

  stages::SequenceFolderReader reader(out);
  stages::RgbdSample sample;
  int frames = 0;
  while (reader.next(sample)) {
    stages::SyntheticFrame truth;
    scene.render(frames, truth);
    // Colour exactly, pose to the precision of the text file, points to the depth quantum.
    EXPECT_EQ(cv::norm(sample.cloud.colour, truth.cloud.colour, cv::NORM_INF), 0.0);
    EXPECT_LT((sample.world_from_camera.matrix() - truth.world_from_camera.matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-5);
    cv::Mat a, b;
    cv::patchNaNs(sample.cloud.points, 0);
    cv::patchNaNs(truth.cloud.points, 0);
    EXPECT_LT(cv::norm(sample.cloud.points, truth.cloud.points, cv::NORM_INF), 2e-4 + 1e-6);
    ++frames;
  }
  EXPECT_EQ(frames, 6);
}

TEST_F(SynthCommandTest, BadParametersAreUsageErrors) {
  Result r = run("synth --out " + (dir_ / "x").string() + " --floor marble");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output,
              HasSubstr("'marble' is not one of {carpet, corridor, kitchen, linoleum, office}"));
  r = run("synth --out " + (dir_ / "x").string() + " --set camera_tilt=30");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output,
              HasSubstr("unknown scene parameter 'camera_tilt' (did you mean 'camera_tilt_deg'?)"));
  r = run("synth --out " + (dir_ / "x").string() + " --set min_items=9 --set max_items=3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("items"));
  // A negative frame count wrote the default 150 frames before.
  r = run("synth --out " + (dir_ / "x").string() + " --frames -5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--frames"));
  EXPECT_FALSE(fs::exists(dir_ / "x" / "rgb.txt"));
}

TEST_F(SynthCommandTest, PreviewWritesAContactSheet) {
  const fs::path sheet = dir_ / "sheet.png";
  const Result r =
      run("synth --preview " + sheet.string() + " --set texture_resolution_m=0.004 --frames 8");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GT(fs::file_size(sheet), 10000u);
}

TEST_F(SynthCommandTest, PreviewNeverReplacesAFifo) {
  const fs::path fifo = dir_ / "sheet.png";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const Result r =
      run("synth --preview " + fifo.string() + " --set texture_resolution_m=0.004 --frames 8");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(fifo.string()));
  EXPECT_THAT(r.output, HasSubstr("not a regular file"));
  EXPECT_TRUE(fs::is_fifo(fifo));
  // No temporary was left beside it.
  std::vector<fs::path> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
  EXPECT_EQ(names, std::vector<fs::path>{"sheet.png"});
}

// /dev/full used to be replaced by the contact sheet (a rename over the device, as root).
TEST_F(SynthCommandTest, PreviewNeverReplacesADevice) {
  const fs::path device = "/dev/full";
  if (!fs::is_character_file(device)) GTEST_SKIP() << "no /dev/full here";
  const Result r =
      run("synth --preview " + device.string() + " --set texture_resolution_m=0.004 --frames 8");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(device.string() + ": exists and is not a regular file"));
  EXPECT_TRUE(fs::is_character_file(device));
  for (const auto& e : fs::directory_iterator("/dev"))
    EXPECT_EQ(e.path().filename().string().rfind(".full.tmp-", 0), std::string::npos) << e.path();
}

}  // namespace
