// The detection plugins in the real graphs, fed with good and bad frames: bad
// input is a skip with a clear reason (never a crash, never a silent wrong map),
// and bad parameters are validation errors with their position.
#include <dirtflow/graph.h>
#include <dirtflow/plugin_loader.h>
#include <dirtflow/runner.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <unistd.h>

#include <limits>

#include "common/slots.h"
#include "dirt_map/dirt_map.h"
#include "synth/synthetic_scene.h"
#include "warp/birdseye_warp.h"

namespace dirtflow {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Frame k of a small synthetic scene, made bad in the way `kind` says.
enum class Bad { kNone, kEmpty, kAllNaN, kColourSize, kNaNPose, kLookingUp };

struct Case {
  Bad bad;
  const char* expected_reason;  // substring of the skip reason ("" = processed)
};

const Case kCases[] = {
    {Bad::kNone, ""},           {Bad::kEmpty, "empty point cloud"},
    {Bad::kAllNaN, "no floor"}, {Bad::kColourSize, "differs from the cloud"},
    {Bad::kNaNPose, "pose"},    {Bad::kLookingUp, "no floor"},
    {Bad::kNone, ""},
};

const stages::SyntheticScene& scene() {
  static const stages::SyntheticScene s = [] {
    stages::SynthParams p;
    p.floor = stages::FloorType::kKitchen;
    p.dirt = stages::DirtGroup::kPaper1;
    p.frame_count = 20;
    p.texture_resolution_m = 0.004;
    return stages::SyntheticScene(p);
  }();
  return s;
}

class BadFrameSource : public Source {
 public:
  bool next(Frame& frame) override {
    if (next_ >= std::size(kCases)) return false;
    const Case& c = kCases[next_];
    stages::SyntheticFrame f;
    scene().render(int(next_) + 5, f);
    ++next_;
    frame.timestamp = f.timestamp;
    frame.world_from_camera = f.world_from_camera;
    frame.cloud = f.cloud;
    frame.intrinsics = scene().intrinsics();
    switch (c.bad) {
      case Bad::kNone:
        break;
      case Bad::kEmpty:
        frame.cloud = OrganizedCloud{};
        break;
      case Bad::kAllNaN:
        frame.cloud.points.setTo(cv::Scalar::all(kNaN));
        break;
      case Bad::kColourSize:
        cv::resize(f.cloud.colour, frame.cloud.colour, cv::Size(320, 240));
        break;
      case Bad::kNaNPose:
        frame.world_from_camera.matrix()(0, 3) = kNaN;
        break;
      case Bad::kLookingUp:
        // The same cloud seen by a camera whose pose says it looks at the ceiling:
        // no plane passes the world-frame tests.
        frame.world_from_camera.linear() =
            frame.world_from_camera.linear() *
            Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).matrix() *
            Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).matrix();
        break;
    }
    return true;
  }

 private:
  std::size_t next_ = 0;
};

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    loader_.load_directory(DIRTFLOW_PLUGIN_DIR);
    if (!registry_.find("bad_frames")) {
      PluginSpec spec;
      spec.name = "bad_frames";
      spec.kind = PluginKind::kSource;
      spec.create_source = [](const NodeContext&) { return std::make_unique<BadFrameSource>(); };
      registry_.add(std::move(spec));
    }
    out_ = fs::temp_directory_path() / ("dirtflow_pipeline_test_" + std::to_string(::getpid()));
  }
  void TearDown() override { fs::remove_all(out_); }

  GraphConfig graph(const std::string& name) {
    GraphConfig g =
        load_graph_file(fs::path(DIRTFLOW_SOURCE_DIR) / "graphs" / (name + ".yaml"), loader_);
    g.source.plugin = "bad_frames";
    g.source.spec = registry_.find("bad_frames");
    g.source.params = Params{};
    return g;
  }

  Registry registry_;
  PluginLoader loader_{registry_};
  fs::path out_;
};

TEST_F(PipelineTest, BadFramesAreSkippedWithReasonsAndGoodOnesMapped) {
  for (const char* name : {"default", "ipa2013"}) {
    SCOPED_TRACE(name);
    const GraphConfig g = graph(name);
    RunOptions options;
    options.threads = 2;
    options.output_dir = out_;
    std::vector<std::pair<std::uint64_t, std::string>> skips;
    options.on_frame = [&](const Frame& f) {
      if (f.status() == FrameStatus::kSkipped) skips.emplace_back(f.index, f.status_reason());
      EXPECT_NE(f.status(), FrameStatus::kFailed)
          << "frame " << f.index << ": " << f.status_reason();
    };
    GraphRunner runner(g, options);
    const RunStats stats = runner.run();
    EXPECT_EQ(stats.frames_in, std::size(kCases));
    EXPECT_EQ(stats.frames_failed, 0u);
    EXPECT_EQ(stats.frames_done, 2u);
    EXPECT_TRUE(stats.errors.empty());
    ASSERT_EQ(skips.size(), std::size(kCases) - 2);
    for (const auto& [index, reason] : skips) {
      EXPECT_THAT(reason, HasSubstr(kCases[index].expected_reason)) << "frame " << index;
    }
    // The map counted the two good frames only.
    const auto* map = runner.context().scene.find(slots::kDirtMap);
    ASSERT_NE(map, nullptr);
    EXPECT_EQ((*map)->frames(), 2);
  }
}

TEST_F(PipelineTest, DirtThresholdOutsideTheUnitIntervalIsAValidationError) {
  const std::string yaml =
      "source: {plugin: synthetic_scene}\n"
      "nodes:\n"
      "  - {name: segmentation, plugin: ground_segmentation}\n"
      "  - {name: warp, plugin: birdseye_warp}\n"
      "  - {name: saliency, plugin: spectral_residual_saliency}\n"
      "  - {name: normalise, plugin: artificial_dirt_normalise}\n"
      "  - name: threshold\n"
      "    plugin: dirt_threshold\n"
      "    params: {dirt_threshold: 1.5, remove_lines: false}\n";
  try {
    load_graph_string(yaml, "t.yaml", loader_);
    FAIL() << "accepted T_d = 1.5";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("t.yaml:9:30: error: node 'threshold': parameter 'dirt_threshold': "
                          "1.5 is above the maximum 1"));
  }
}

TEST_F(PipelineTest, CrossParameterRulesAreCheckedAtValidation) {
  const std::string yaml =
      "source: {plugin: synthetic_scene, params: {min_items: 9, max_items: 3}}\n"
      "nodes:\n"
      "  - {name: segmentation, plugin: ground_segmentation}\n"
      "  - {name: warp, plugin: birdseye_warp}\n"
      "  - name: lines\n"
      "    plugin: hough_line_mask\n"
      "    params: {canny_low: 200, canny_high: 100}\n";
  try {
    load_graph_string(yaml, "t.yaml", loader_);
    FAIL() << "accepted canny_low > canny_high";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("t.yaml:5:5: error: node 'lines': canny_high must be >= canny_low"));
    EXPECT_THAT(e.what(), HasSubstr("t.yaml:1:"));
    EXPECT_THAT(e.what(), HasSubstr("max_items"));
  }
}

TEST_F(PipelineTest, EveryShippedGraphValidates) {
  // The shipped graphs and the candidate detectors of the photographic-floor study.
  for (const char* folder : {"graphs", "benchmarks/results/photo_floors/graphs"}) {
    int graphs = 0;
    for (const auto& entry : fs::directory_iterator(fs::path(DIRTFLOW_SOURCE_DIR) / folder)) {
      if (entry.path().extension() != ".yaml") continue;
      SCOPED_TRACE(entry.path().string());
      EXPECT_NO_THROW(load_graph_file(entry.path(), loader_));
      ++graphs;
    }
    EXPECT_GE(graphs, 4) << folder;
  }
}

}  // namespace
}  // namespace dirtflow

namespace dirtflow {
namespace {

// frame_debug_writer: one picture per n-th frame, bird's-eye view (with the labels in green)
// beside the heat map, named by frame index.
TEST_F(PipelineTest, FrameDebugWriterDrawsEveryNthFrame) {
  const std::string yaml =
      "source: {plugin: synthetic_scene, params: {floor: kitchen, dirt: paper1, frame_count: 6}}\n"
      "nodes:\n"
      "  - {name: segmentation, plugin: ground_segmentation}\n"
      "  - {name: warp, plugin: birdseye_warp}\n"
      "  - {name: saliency, plugin: spectral_residual_saliency}\n"
      "  - {name: normalise, plugin: artificial_dirt_normalise}\n"
      "  - {name: threshold, plugin: dirt_threshold, params: {remove_lines: false}}\n"
      "  - {name: debug, plugin: frame_debug_writer, after: [threshold], params: {every: 2}}\n";
  const GraphConfig g = load_graph_string(yaml, "debug.yaml", loader_);
  RunOptions options;
  options.threads = 2;
  options.output_dir = out_;
  GraphRunner runner(g, options);
  const RunStats stats = runner.run();
  ASSERT_EQ(stats.frames_done, 6u);
  int green = 0;
  for (const char* name : {"frame_000000.png", "frame_000002.png", "frame_000004.png"}) {
    const cv::Mat picture = cv::imread((out_ / "debug" / name).string());
    ASSERT_FALSE(picture.empty()) << name;
    EXPECT_EQ(picture.size(), cv::Size(2 * 640, 480)) << name;
    cv::Mat is_green;
    cv::inRange(picture(cv::Rect(0, 0, 640, 480)), cv::Scalar(0, 250, 0), cv::Scalar(5, 255, 5),
                is_green);
    green += cv::countNonZero(is_green) > 20 ? 1 : 0;
  }
  EXPECT_GE(green, 1) << "no label outline drawn in any picture";
  EXPECT_FALSE(fs::exists(out_ / "debug" / "frame_000001.png"));
}

// The heat map's scale is the threshold node's T_d (0 ... 2 T_d), not a copy of it: with
// `--set threshold.dirt_threshold=0.2` the D_s panel is exactly D_s * 255 / 0.4 through the jet
// colour map (the T_d contour aside, drawn white).
TEST_F(PipelineTest, FrameDebugWriterScalesWithTheThresholdNodesTd) {
  const std::string yaml =
      "source: {plugin: synthetic_scene, params: {floor: office, dirt: paper2, frame_count: 1}}\n"
      "nodes:\n"
      "  - {name: segmentation, plugin: ground_segmentation}\n"
      "  - {name: warp, plugin: birdseye_warp}\n"
      "  - {name: saliency, plugin: spectral_residual_saliency}\n"
      "  - {name: normalise, plugin: artificial_dirt_normalise}\n"
      "  - {name: threshold, plugin: dirt_threshold, params: {remove_lines: false}}\n"
      "  - {name: debug, plugin: frame_debug_writer, params: {every: 1}}\n";
  const GraphConfig g =
      load_graph_string(yaml, "td.yaml", loader_, {parse_override("threshold.dirt_threshold=0.2")});
  cv::Mat saliency, valid;
  RunOptions options;
  options.threads = 1;
  options.output_dir = out_;
  options.on_frame = [&](const Frame& frame) {
    if (frame.status() != FrameStatus::kOk) return;
    saliency = frame.get(slots::kDirtSaliency).clone();
    valid = frame.get(slots::kBirdseye).valid_mask.clone();
  };
  GraphRunner runner(g, options);
  ASSERT_EQ(runner.run().frames_done, 1u);
  ASSERT_FALSE(saliency.empty());
  const cv::Mat picture = cv::imread((out_ / "debug" / "frame_000000.png").string());
  ASSERT_EQ(picture.size(), cv::Size(2 * saliency.cols, saliency.rows));
  const cv::Mat panel = picture(cv::Rect(saliency.cols, 0, saliency.cols, saliency.rows));
  cv::Mat white;  // the T_d contour; the jet colour map itself is never pure white
  cv::inRange(panel, cv::Scalar::all(255), cv::Scalar::all(255), white);
  const cv::Mat not_contour = white == 0;
  auto heat_for = [&](double t_d) {
    cv::Mat heat8, heat;
    saliency.convertTo(heat8, CV_8U, 255.0 / (2.0 * t_d));
    cv::applyColorMap(heat8, heat, cv::COLORMAP_JET);
    heat.setTo(cv::Scalar::all(0), valid == 0);
    return heat;
  };
  EXPECT_EQ(cv::norm(panel, heat_for(0.2), cv::NORM_INF, not_contour), 0.0);
  EXPECT_GT(cv::norm(panel, heat_for(0.15), cv::NORM_INF, not_contour), 0.0);  // the old default
}

// With a fused graph, each evidence map is drawn beside D_s: the saliency evidence panel equals
// D_s's panel when the fusion is the saliency alone (max of one input).
TEST_F(PipelineTest, FrameDebugWriterDrawsEachEvidenceMap) {
  const std::string yaml =
      "source: {plugin: synthetic_scene, params: {floor: office, dirt: paper2, frame_count: 4}}\n"
      "nodes:\n"
      "  - {name: segmentation, plugin: ground_segmentation}\n"
      "  - {name: warp, plugin: birdseye_warp}\n"
      "  - {name: saliency, plugin: spectral_residual_saliency, params: {variant: phase_only}}\n"
      "  - {name: normalise, plugin: artificial_dirt_normalise, params: {mode: local, output: saliency_evidence}}\n"
      "  - {name: colour, plugin: floor_appearance_model, after: [warp], params: {output: colour_evidence}}\n"
      "  - {name: fusion, plugin: evidence_fusion, after: [normalise, colour], params: {inputs: [saliency_evidence], mode: max}}\n"
      "  - {name: threshold, plugin: dirt_threshold, after: [fusion], params: {remove_lines: false}}\n"
      "  - {name: debug, plugin: frame_debug_writer, after: [threshold, colour],\n"
      "     params: {every: 2, evidence: [saliency_evidence, colour_evidence]}}\n";
  const GraphConfig g = load_graph_string(yaml, "evidence.yaml", loader_);
  RunOptions options;
  options.threads = 2;
  options.output_dir = out_;
  GraphRunner runner(g, options);
  ASSERT_EQ(runner.run().frames_done, 4u);
  const cv::Mat picture = cv::imread((out_ / "debug" / "frame_000002.png").string());
  ASSERT_FALSE(picture.empty());
  ASSERT_EQ(picture.size(), cv::Size(4 * 640, 480));
  // Below the caption the D_s panel and the saliency evidence panel are the same picture.
  const cv::Rect below_caption(0, 30, 640, 450);
  const cv::Mat ds = picture(below_caption + cv::Point(640, 0));
  const cv::Mat evidence = picture(below_caption + cv::Point(2 * 640, 0));
  EXPECT_EQ(cv::norm(ds, evidence, cv::NORM_INF), 0.0);
  // An evidence slot nobody writes is a validation error naming it.
  const std::string broken = yaml.substr(0, yaml.find("colour_evidence]}}")) + "no_such_map]}}\n";
  EXPECT_THROW(load_graph_string(broken, "evidence.yaml", loader_), ConfigError);
}

}  // namespace
}  // namespace dirtflow
