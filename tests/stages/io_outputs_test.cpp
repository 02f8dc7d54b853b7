// Output writers: map_server map (loaded back with yaml-cpp and OpenCV, as map_server
// does), .map text grids, JSON Lines detections, atomic writes.
#include "io/atomic_file.h"
#include "io/detections_writer.h"
#include "io/input_error.h"
#include "io/map_writers.h"
#include "io_test_util.h"

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>

namespace dirtflow::stages {
namespace {
namespace fs = std::filesystem;
using testing::read_text;
using testing::TempDir;

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(IoOutputs, MapServerLoadsWithRealConsumers) {
  TempDir dir;
  const GridSpec g{Eigen::Vector2d(-2.5, 1.25), 7, 5, 0.05};
  cv::Mat dirty(g.rows, g.cols, CV_8UC1, cv::Scalar(0)),
      observed(g.rows, g.cols, CV_8UC1, cv::Scalar(0));
  observed(cv::Rect(0, 0, 5, 4)).setTo(1);  // rows 0..3, cols 0..4 seen
  dirty.at<uint8_t>(0, 0) = 1;              // lowest-y, lowest-x cell: the PGM's bottom-left
  dirty.at<uint8_t>(3, 4) = 1;
  dirty.at<uint8_t>(4, 6) = 1;  // dirty but never observed -> unknown
  write_map_server(dir / "carpet-food", g, dirty, observed);
  EXPECT_EQ(files_in(dir.path()), (std::vector<fs::path>{"carpet-food.pgm", "carpet-food.yaml"}));

  const YAML::Node y = YAML::LoadFile((dir / "carpet-food.yaml").string());
  EXPECT_EQ(y["image"].as<std::string>(), "carpet-food.pgm");
  EXPECT_DOUBLE_EQ(y["resolution"].as<double>(), 0.05);
  ASSERT_EQ(y["origin"].size(), 3u);
  EXPECT_DOUBLE_EQ(y["origin"][0].as<double>(), -2.5);
  EXPECT_DOUBLE_EQ(y["origin"][1].as<double>(), 1.25);
  EXPECT_DOUBLE_EQ(y["origin"][2].as<double>(), 0.0);
  EXPECT_EQ(y["negate"].as<int>(), 0);
  EXPECT_DOUBLE_EQ(y["occupied_thresh"].as<double>(), 0.65);
  EXPECT_DOUBLE_EQ(y["free_thresh"].as<double>(), 0.196);
  EXPECT_EQ(y["mode"].as<std::string>(), "trinary");

  const cv::Mat pgm =
      cv::imread((dir / y["image"].as<std::string>()).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(pgm.type(), CV_8UC1);
  ASSERT_EQ(pgm.size(), cv::Size(g.cols, g.rows));
  // map_server: pixel (x, y) with y from the top lies at world origin + res * (x, rows-1-y).
  const double occ = y["occupied_thresh"].as<double>(), fre = y["free_thresh"].as<double>();
  for (int py = 0; py < pgm.rows; ++py) {
    for (int px = 0; px < pgm.cols; ++px) {
      const int row = g.rows - 1 - py;  // grid row of this pixel
      const int v = pgm.at<uint8_t>(py, px);
      const int expected = !observed.at<uint8_t>(row, px) ? 205
                           : dirty.at<uint8_t>(row, px)   ? 0
                                                          : 254;
      EXPECT_EQ(v, expected) << "pixel " << px << "," << py;
      // map_server's trinary interpretation (negate 0): p = (255 - v) / 255.
      const double p = (255.0 - v) / 255.0;
      const int state = p > occ ? 100 : p < fre ? 0 : -1;
      EXPECT_EQ(state, expected == 0 ? 100 : expected == 254 ? 0 : -1);
    }
  }
  // The world centre of the bottom-left pixel is the centre of grid cell (0, 0).
  const Eigen::Vector2d bl(y["origin"][0].as<double>() + 0.5 * 0.05,
                           y["origin"][1].as<double>() + 0.5 * 0.05);
  EXPECT_LT((bl - g.centre_of(0, 0)).norm(), 1e-12);
  EXPECT_EQ(pgm.at<uint8_t>(g.rows - 1, 0), 0);

  EXPECT_THROW(write_map_server(dir / "x", g, dirty(cv::Rect(0, 0, 3, 3)), observed),
               std::invalid_argument);
  MapServerParams bad;
  bad.free_thresh = 0.9;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(write_map_server(dir / "x", g, dirty, observed, bad), std::invalid_argument);
}

TEST(IoOutputs, MapTextFormatAndNames) {
  TempDir dir;
  cv::Mat counts = (cv::Mat_<int>(2, 3) << 0, 1, 2, 30, 4, 5);
  write_map_text(dir / "a.map", counts);
  EXPECT_EQ(read_text(dir / "a.map"), "0\t1\t2\t\n30\t4\t5\t\n");
  const cv::Mat back = read_map_text(dir / "a.map");
  cv::Mat back_i;
  back.convertTo(back_i, CV_32S);
  EXPECT_EQ(cv::norm(back_i, counts, cv::NORM_INF), 0.0);
  cv::Mat ratio = (cv::Mat_<float>(1, 2) << 0.25f, 1.0f / 3.0f);
  write_map_text(dir / "r.map", ratio);
  const cv::Mat rb = read_map_text(dir / "r.map");
  EXPECT_EQ(rb.at<double>(0, 1), static_cast<double>(1.0f / 3.0f));
  testing::write_text(dir / "ragged.map", "1\t2\t\n3\t\n");
  testing::expect_error<InputError>([&] { read_map_text(dir / "ragged.map"); },
                                    (dir / "ragged.map").string() + ":2: ", "row has 1 values");
  const MapTextNames n = map_text_names("carpet-food", 0.15);
  EXPECT_EQ(n.ground_truth, "carpet-food-gt.map");
  EXPECT_EQ(n.detections, "carpet-food-dt0.15-pv.map");
  EXPECT_EQ(n.observations, "carpet-food-dt0.15-no.map");
}

TEST(IoOutputs, DetectionsJsonLinesAppearOnClose) {
  TempDir dir;
  const fs::path path = dir / "detections.jsonl";
  WorldDetection d;
  d.centre = {1.0, 2.0, 0.0};
  d.corners = {Eigen::Vector3d(0.9, 1.9, 0), Eigen::Vector3d(1.1, 1.9, 0),
               Eigen::Vector3d(1.1, 2.1, 0), Eigen::Vector3d(0.9, 2.1, 0)};
  d.area_m2 = 0.04;
  d.score = 0.9;
  d.mean_score = 0.5;
  {
    DetectionsWriter w(path);
    w.write_frame(0, 100.5, {d});
    w.write_frame(1, 100.6, {});
    EXPECT_FALSE(fs::exists(path));  // not there until close()
    EXPECT_EQ(files_in(dir.path()).size(), 1u);
    w.close();
    EXPECT_EQ(w.frames_written(), 2u);
  }
  EXPECT_EQ(files_in(dir.path()), std::vector<fs::path>{"detections.jsonl"});
  std::ifstream in(path);
  std::string line;
  std::vector<nlohmann::json> lines;
  while (std::getline(in, line)) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["frame"], 0);
  EXPECT_DOUBLE_EQ(lines[0]["timestamp"].get<double>(), 100.5);
  ASSERT_EQ(lines[0]["detections"].size(), 1u);
  const auto& j = lines[0]["detections"][0];
  EXPECT_EQ(j["centre"], nlohmann::json::array({1.0, 2.0, 0.0}));
  EXPECT_EQ(j["corners"].size(), 4u);
  EXPECT_DOUBLE_EQ(j["corners"][2][1].get<double>(), 2.1);
  EXPECT_DOUBLE_EQ(j["area_m2"].get<double>(), 0.04);
  EXPECT_DOUBLE_EQ(j["score"].get<double>(), 0.9);
  EXPECT_TRUE(lines[1]["detections"].empty());

  {  // discard: nothing appears, the old file stays
    DetectionsWriter w(path);
    w.write_frame(5, 1.0, {d});
    w.discard();
  }
  EXPECT_EQ(files_in(dir.path()), std::vector<fs::path>{"detections.jsonl"});
  EXPECT_NE(read_text(path).find("\"frame\":1"), std::string::npos);
  d.score = std::nan("");
  EXPECT_NE(DetectionsWriter::format_frame(0, 0, {d}).find("\"score\":null"), std::string::npos);
}

TEST(IoOutputs, AtomicWriteReplacesAndLeavesNoTemporaries) {
  TempDir dir;
  write_file_atomically(dir / "f.txt", "one");
  write_file_atomically(dir / "f.txt", "two");
  EXPECT_EQ(read_text(dir / "f.txt"), "two");
  EXPECT_EQ(files_in(dir.path()), std::vector<fs::path>{"f.txt"});
  EXPECT_THROW(write_file_atomically(dir / "no" / "such" / "f.txt", "x"), OutputError);
  testing::expect_error<InputError>([&] { read_file_bytes(dir / "g.txt"); },
                                    (dir / "g.txt").string() + ": ", "does not exist");
}

}  // namespace
}  // namespace dirtflow::stages

#include <sys/resource.h>
#include <sys/stat.h>

#include <csignal>

namespace dirtflow::stages {
namespace {

// The file size limit stands in for a full disk: writes past it fail with EFBIG (SIGXFSZ
// ignored, as dirtflow does). A truncated file must never land under its final name.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    previous_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    getrlimit(RLIMIT_FSIZE, &saved_);
    rlimit limited = saved_;
    limited.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limited);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, previous_handler_);
  }

 private:
  rlimit saved_{};
  void (*previous_handler_)(int) = nullptr;
};

TEST(IoOutputs, AFailedWriteNeverLandsUnderTheFinalName) {
  TempDir dir;
  write_file_atomically(dir / "detections.jsonl", "the previous run\n");
  const std::string line(1000, 'x');
  {
    const FileSizeLimit limit(16 * 1024);
    AtomicFileStream out(dir / "detections.jsonl");
    bool failed = false;
    try {
      // Flushed line by line, as the detections writer does: the failure shows at a flush.
      for (int i = 0; i < 100; ++i) {
        out.write(line + "\n");
        out.flush();
      }
      out.commit();
    } catch (const OutputError& e) {
      failed = true;
      EXPECT_NE(std::string(e.what()).find("detections.jsonl"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("write failed"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(failed);
  }
  // What was there before is untouched, and no temporary is left behind.
  EXPECT_EQ(read_text(dir / "detections.jsonl"), "the previous run\n");
  EXPECT_EQ(files_in(dir.path()), std::vector<fs::path>{"detections.jsonl"});
}

TEST(IoOutputs, SpecialFilesAndFoldersAreNeverReplaced) {
  TempDir dir;
  const fs::path fifo = dir / "pipe.png";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  testing::expect_error<OutputError>([&] { write_file_atomically(fifo, "png"); }, fifo.string(),
                                     "not a regular file");
  EXPECT_TRUE(fs::is_fifo(fifo));
  fs::create_directories(dir / "folder.png");
  testing::expect_error<OutputError>([&] { write_file_atomically(dir / "folder.png", "png"); },
                                     (dir / "folder.png").string(), "is a folder");
  EXPECT_TRUE(fs::is_directory(dir / "folder.png"));
  EXPECT_EQ(files_in(dir.path()).size(), 2u);  // no temporary left
}

TEST(IoOutputs, AFailedWriteWithoutFlushesFailsAtCommit) {
  TempDir dir;
  const std::string bytes(64 * 1024, 'y');
  {
    const FileSizeLimit limit(8 * 1024);
    EXPECT_THROW(write_file_atomically(dir / "stats.json", bytes), OutputError);
  }
  EXPECT_TRUE(files_in(dir.path()).empty());
}

}  // namespace
}  // namespace dirtflow::stages
