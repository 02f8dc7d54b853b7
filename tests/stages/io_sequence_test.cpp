// Sequence folders, camera.yaml / scene.yaml and the database index.
#include "io/atomic_file.h"
#include "io/database_index.h"
#include "io/input_error.h"
#include "io/sequence_folder.h"
#include "io_test_util.h"

#include <opencv2/imgcodecs.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <future>

namespace dirtflow::stages {
namespace {
namespace fs = std::filesystem;
using testing::expect_error;
using testing::TempDir;
using testing::write_text;

constexpr int kW = 40, kH = 30;

CameraConfig small_camera() {
  CameraConfig c;
  c.intrinsics = {kW, kH, 50.0, 55.0, 19.5, 14.5};
  c.depth_scale = 5000.0;
  return c;
}

cv::Mat depth_image(int seed) {
  cv::Mat d(kH, kW, CV_16UC1);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u)
      d.at<uint16_t>(v, u) =
          static_cast<uint16_t>((u + v) % 11 == 0 ? 0 : 5000 + 13 * u + 29 * v + seed);
  return d;
}
cv::Mat colour_image(int seed) {
  cv::Mat c(kH, kW, CV_8UC3);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u)
      c.at<cv::Vec3b>(v, u) = cv::Vec3b(u * 5 + seed, v * 7, (u + v) * 3);
  return c;
}
Pose pose_xyz_yaw(double x, double y, double z, double yaw) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

// Writes a three-frame sequence with the writer; returns the folder.
fs::path write_sequence(const TempDir& dir) {
  const fs::path folder = dir / "seq";
  SequenceFolderWriter w(folder, small_camera());
  for (int i = 0; i < 3; ++i)
    w.write_frame(100.0 + 0.1 * i, colour_image(i), depth_image(i),
                  pose_xyz_yaw(i, 2.0 * i, 1.0, 0.1 * i));
  w.write_scene(
      SceneInfo{"seq", "carpet", "food", GridSpec{Eigen::Vector2d(-2, -3), 100, 120, 0.05}});
  w.close();
  return folder;
}

TEST(IoSequence, RoundTripPointsMatchDepthAndIntrinsics) {
  TempDir dir;
  const fs::path folder = write_sequence(dir);
  SequenceFolderReader reader(folder);
  ASSERT_EQ(reader.size(), std::optional<std::size_t>(3));
  const CameraIntrinsics k = small_camera().intrinsics;
  RgbdSample s;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(reader.next(s));
    EXPECT_EQ(s.index, static_cast<std::size_t>(i));
    EXPECT_NEAR(s.timestamp, 100.0 + 0.1 * i, 1e-9);
    ASSERT_EQ(s.cloud.points.type(), CV_32FC3);
    ASSERT_EQ(s.cloud.points.size(), cv::Size(kW, kH));
    EXPECT_EQ(cv::norm(s.cloud.colour, colour_image(i), cv::NORM_INF), 0.0);
    const cv::Mat d = depth_image(i);
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        const cv::Vec3f p = s.cloud.points.at<cv::Vec3f>(v, u);
        const uint16_t raw = d.at<uint16_t>(v, u);
        if (raw == 0) {
          EXPECT_TRUE(std::isnan(p[0]) && std::isnan(p[1]) && std::isnan(p[2]));
          continue;
        }
        const double z = raw / 5000.0;
        ASSERT_NEAR(p[2], z, 1e-6);
        ASSERT_NEAR(p[0], (u - k.cx) * z / k.fx, 1e-6);
        ASSERT_NEAR(p[1], (v - k.cy) * z / k.fy, 1e-6);
      }
    }
    EXPECT_TRUE(s.world_from_camera.isApprox(pose_xyz_yaw(i, 2.0 * i, 1.0, 0.1 * i), 1e-12));
    ASSERT_TRUE(s.intrinsics.has_value());
    EXPECT_EQ(s.intrinsics->fy, 55.0);
  }
  EXPECT_FALSE(reader.next(s));
  EXPECT_EQ(reader.report().delivered, 3u);
  EXPECT_EQ(reader.report().skipped, 0u);

  const SceneInfo scene = read_scene_yaml(folder / "scene.yaml");
  EXPECT_EQ(scene.floor, "carpet");
  EXPECT_EQ(scene.dirt, "food");
  ASSERT_TRUE(scene.grid.has_value());
  EXPECT_EQ(*scene.grid, (GridSpec{Eigen::Vector2d(-2, -3), 100, 120, 0.05}));

  auto via_open = open_reader(folder);
  EXPECT_EQ(via_open->size(), std::optional<std::size_t>(3));
  EXPECT_EQ(labels_path_for(folder), folder / "labels.xml");
  EXPECT_EQ(scene_name_for(folder), "seq");
}

TEST(IoSequence, AssociationInterpolationAndSkipCounting) {
  TempDir dir;
  const fs::path folder = write_sequence(dir);
  // rgb 100.0: depths 100.0 and 100.012 are within 0.02 s, the nearer wins;
  // rgb 100.1: depth 100.118 (0.018 s); rgb 100.2: no depth within 0.02 s (skipped);
  // rgb 100.5: depth 100.5, but no pose within 0.02 s (skipped).
  write_text(folder / "rgb.txt",
             "# rgb\n100.0 rgb/100.000000.png\n100.1 rgb/100.100000.png\n"
             "100.2 rgb/100.200000.png\n100.5 rgb/100.000000.png\n");
  write_text(
      folder / "depth.txt",
      "100.0 depth/100.000000.png\n100.012 depth/100.100000.png\n100.118 depth/100.100000.png\n"
      "100.5 depth/100.000000.png\n");
  // Poses 0.02 s apart around the frames; yaw 0 -> 0.2 rad, x 0 -> 1 across 100.09..100.11.
  write_text(folder / "groundtruth.txt",
             "# t tx ty tz qx qy qz qw\n"
             "99.99 0 0 1 0 0 0 1\n100.01 0 0 1 0 0 0 1\n"
             "100.09 0 0 1 0 0 0 1\n"
             "100.11 1 0 1 0 0 " +
                 std::to_string(std::sin(0.1)) + " " + std::to_string(std::cos(0.1)) +
                 "\n"
                 "100.19 0 0 1 0 0 0 1\n100.21 0 0 1 0 0 0 1\n");
  SequenceFolderReader reader(folder);
  EXPECT_EQ(reader.size(), std::optional<std::size_t>(2));
  const ReaderReport& r = reader.report();
  EXPECT_EQ(r.entries, 4u);
  EXPECT_EQ(r.skipped, 2u);
  EXPECT_EQ(r.skipped_by_reason.at("no depth within 0.02 s"), 1u);
  EXPECT_EQ(r.skipped_by_reason.at("no pose within 0.02 s"), 1u);
  EXPECT_NE(r.summary().find("2 skipped"), std::string::npos);
  RgbdSample s;
  ASSERT_TRUE(reader.next(s));
  EXPECT_DOUBLE_EQ(s.timestamp, 100.0);
  ASSERT_TRUE(reader.next(s));
  EXPECT_DOUBLE_EQ(s.timestamp, 100.1);
  // Half way between 100.09 and 100.11: x = 0.5, yaw = 0.1 rad (slerp of 0 and 0.2).
  EXPECT_NEAR(s.world_from_camera.translation().x(), 0.5, 1e-6);
  const Eigen::AngleAxisd aa(s.world_from_camera.linear());
  EXPECT_NEAR(aa.angle(), 0.1, 1e-5);
  EXPECT_NEAR(std::abs(aa.axis().z()), 1.0, 1e-9);
  EXPECT_FALSE(reader.next(s));
}

TEST(IoSequence, AssociateIsOneToOneLikeAssociatePy) {
  std::vector<TimedFile> a = {{1.00, "a"}, {1.01, "b"}}, b = {{1.005, "x"}};
  const auto pairs = associate(a, b, 0.02);
  ASSERT_EQ(pairs.size(), 1u);  // both are within 0.02 of 1.005; each depth is used once
  EXPECT_EQ(pairs[0].second, 0u);
}

TEST(IoSequence, BadInputsNameTheFile) {
  TempDir dir;
  const fs::path folder = write_sequence(dir);
  const std::string f = folder.string();
  RgbdSample s;

  // Missing folder / file.
  expect_error<InputError>([&] { SequenceFolderReader r(dir / "nope"); },
                           (dir / "nope").string() + ": ", "no such folder");
  expect_error<InputError>([&] { open_reader(dir / "nope"); }, (dir / "nope").string() + ": ",
                           "no such");

  // camera.yaml with a missing key, then a malformed one.
  write_text(folder / "camera.yaml",
             "width: 40\nheight: 30\nfx: 50\ncx: 19.5\ncy: 14.5\ndepth_scale: 5000\n");
  expect_error<InputError>([&] { SequenceFolderReader r(folder); },
                           f + "/camera.yaml:1: ", "missing key 'fy'");
  write_text(folder / "camera.yaml",
             "width: 40\nheight: 30\nfx: 50\nfy: fifty\ncx: 19.5\ncy: 14.5\ndepth_scale: 5000\n");
  expect_error<InputError>([&] { SequenceFolderReader r(folder); }, f + "/camera.yaml:4: ", "'fy'");
  write_camera_yaml(folder / "camera.yaml", small_camera());

  // Unsorted and duplicate timestamps.
  const std::string good_rgb = testing::read_text(folder / "rgb.txt");
  write_text(folder / "rgb.txt", "# c\n100.1 rgb/100.100000.png\n100.0 rgb/100.000000.png\n");
  expect_error<InputError>([&] { SequenceFolderReader r(folder); },
                           f + "/rgb.txt:3: ", "not sorted");
  write_text(folder / "rgb.txt", "100.0 rgb/100.000000.png\n100.0 rgb/100.000000.png\n");
  expect_error<InputError>([&] { SequenceFolderReader r(folder); },
                           f + "/rgb.txt:2: ", "duplicate timestamp");
  write_text(folder / "rgb.txt", "100.0\n");
  expect_error<InputError>([&] { SequenceFolderReader r(folder); },
                           f + "/rgb.txt:1: ", "timestamp filename");
  write_text(folder / "rgb.txt", good_rgb);
  const std::string good_gt = testing::read_text(folder / "groundtruth.txt");
  write_text(folder / "groundtruth.txt", "100 0 0 1 0 0 0\n");
  expect_error<InputError>([&] { SequenceFolderReader r(folder); },
                           f + "/groundtruth.txt:1: ", "qw");
  write_text(folder / "groundtruth.txt", good_gt);

  // A missing image, a truncated PNG, a depth image of another size, an 8-bit depth image.
  const fs::path rgb0 = folder / "rgb" / "100.000000.png",
                 depth0 = folder / "depth" / "100.000000.png";
  fs::remove(rgb0);
  {
    SequenceFolderReader r(folder);
    expect_error<InputError>([&] { r.next(s); }, rgb0.string() + ": ", "does not exist");
  }
  const std::string png = [&] {
    std::vector<uchar> b;
    cv::imencode(".png", colour_image(0), b);
    return std::string(b.begin(), b.end());
  }();
  write_text(rgb0, png.substr(0, png.size() / 2));
  {
    SequenceFolderReader r(folder);
    expect_error<InputError>([&] { r.next(s); }, rgb0.string() + ": ", "cannot decode");
  }
  write_text(rgb0, png);
  cv::imwrite(depth0.string(), cv::Mat(kH + 2, kW, CV_16UC1, cv::Scalar(1000)));
  {
    SequenceFolderReader r(folder);
    expect_error<InputError>([&] { r.next(s); }, depth0.string() + ": ", "depth image is 40x32");
  }
  cv::imwrite(depth0.string(), cv::Mat(kH, kW, CV_8UC1, cv::Scalar(100)));
  {
    SequenceFolderReader r(folder);
    expect_error<InputError>([&] { r.next(s); }, depth0.string() + ": ", "16-bit");
  }
  cv::imwrite(depth0.string(), depth_image(0));
  SequenceFolderReader r(folder);
  EXPECT_TRUE(r.next(s));
}

// Runs `f` on another thread; should it block on opening `fifo` (the failure this guards
// against), opens the FIFO's other end after 5 s to release it and fails the test.
template <class F>
void expect_no_block_on_fifo(const fs::path& fifo, F f) {
  auto done = std::async(std::launch::async, f);
  if (done.wait_for(std::chrono::seconds(5)) == std::future_status::timeout) {
    ADD_FAILURE() << "blocked on the FIFO " << fifo;
    const int writer = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (writer >= 0) ::close(writer);
  }
  done.get();
}

TEST(IoSequence, ListsAndImagesThatAreNotRegularFilesOrTooLargeAreRefused) {
  TempDir dir;
  const fs::path folder = write_sequence(dir);
  const std::string f = folder.string();
  RgbdSample s;

  // A list larger than any recording's (sparse: nothing is written), then a FIFO as a list.
  const std::string good_rgb = testing::read_text(folder / "rgb.txt");
  fs::resize_file(folder / "rgb.txt", kMaxReadFileBytes + 1);
  expect_error<InputError>([&] { SequenceFolderReader r(folder); }, f + "/rgb.txt: ",
                           "is " + std::to_string(kMaxReadFileBytes + 1) + " bytes; more than " +
                               std::to_string(kMaxReadFileBytes));
  fs::remove(folder / "groundtruth.txt");
  ASSERT_EQ(::mkfifo((folder / "groundtruth.txt").c_str(), 0600), 0);
  write_text(folder / "rgb.txt", good_rgb);
  expect_no_block_on_fifo(folder / "groundtruth.txt", [&] {
    expect_error<InputError>([&] { SequenceFolderReader r(folder); },
                             f + "/groundtruth.txt: ", "is not a regular file");
  });
  fs::remove(folder / "groundtruth.txt");
  write_sequence(dir);

  // An image entry that is a folder, then a FIFO.
  const fs::path rgb0 = folder / "rgb" / "100.000000.png";
  fs::remove(rgb0);
  fs::create_directory(rgb0);
  {
    SequenceFolderReader r(folder);
    expect_error<InputError>([&] { r.next(s); }, rgb0.string() + ": ", "image is a folder");
  }
  fs::remove(rgb0);
  ASSERT_EQ(::mkfifo(rgb0.c_str(), 0600), 0);
  {
    SequenceFolderReader r(folder);
    expect_no_block_on_fifo(rgb0, [&] {
      expect_error<InputError>([&] { r.next(s); }, rgb0.string() + ": ",
                               "image is not a regular file");
    });
  }

  // A database index larger than the limit.
  const fs::path index = dir / "index.txt";
  write_text(index, ".\n1\nseq 0 0\n");
  fs::resize_file(index, kMaxReadFileBytes + 1);
  expect_error<InputError>([&] { read_database_index(index); }, index.string() + ": ",
                           "more than " + std::to_string(kMaxReadFileBytes));
}

TEST(IoSequence, AByteOrderMarkBeforeTheFirstLineIsSkipped) {
  TempDir dir;
  const fs::path folder = write_sequence(dir);
  for (const char* list : {"rgb.txt", "depth.txt", "groundtruth.txt"})
    write_text(folder / list, "\xEF\xBB\xBF" + testing::read_text(folder / list));
  SequenceFolderReader r(folder);
  RgbdSample s;
  int frames = 0;
  while (r.next(s)) ++frames;
  EXPECT_EQ(frames, 3);
  EXPECT_EQ(r.report().skipped, 0u);
}

TEST(IoSequence, OptionsValidate) {
  ReaderOptions o;
  EXPECT_EQ(o.validate(), "");
  o.max_time_difference_s = 0;
  EXPECT_NE(o.validate().find("max_time_difference_s"), std::string::npos);
  TempDir dir;
  const fs::path folder = write_sequence(dir);
  EXPECT_THROW(open_reader(folder, o), std::invalid_argument);
  o = ReaderOptions{};
  o.map_frame = "/";
  EXPECT_NE(o.validate().find("map_frame"), std::string::npos);
}

TEST(IoSequence, SceneYamlAndNames) {
  TempDir dir;
  const SceneInfo s = scene_info_from_name("linoleum-paper2");
  EXPECT_EQ(s.floor, "linoleum");
  EXPECT_EQ(s.dirt, "paper2");
  EXPECT_TRUE(scene_info_from_name("office").floor.empty());
  EXPECT_EQ(scene_info_for(dir / "kitchen-leaves.bag").dirt, "leaves");
  fs::create_directories(dir / "office-fuzz");
  write_text(dir / "office-fuzz" / "scene.yaml", "dirt: fuzz2\n");
  const SceneInfo folder = scene_info_for(dir / "office-fuzz");
  EXPECT_EQ(folder.name, "office-fuzz");
  EXPECT_EQ(folder.floor, "office");  // from the name
  EXPECT_EQ(folder.dirt, "fuzz2");    // scene.yaml wins
  write_text(dir / "scene.yaml",
             "floor: carpet\ngrid:\n  origin: [1.0]\n  size: [10, 10]\n  cell: 0.05\n");
  expect_error<InputError>([&] { read_scene_yaml(dir / "scene.yaml"); },
                           (dir / "scene.yaml").string() + ":3: ", "grid.origin");
  write_text(dir / "scene.yaml", "floor: carpet\nfloor: tiles\n");
  expect_error<InputError>([&] { read_scene_yaml(dir / "scene.yaml"); },
                           (dir / "scene.yaml").string() + ":2: ", "duplicate key");
}

TEST(IoSequence, DatabaseIndex) {
  TempDir dir;
  write_sequence(dir);
  write_text(dir / "carpet-food.bag", "");
  write_text(dir / "dirt_database.txt",
             std::string(dir.path().string()) + "/\n2\ncarpet-food 1.0 -4.5\n\nseq 0 -2\n");
  const auto entries = read_database_index(dir / "dirt_database.txt");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].name, "carpet-food");
  EXPECT_EQ(entries[0].path, dir / "carpet-food.bag");
  EXPECT_EQ(entries[0].labels, dir / "carpet-food.xml");
  EXPECT_EQ(entries[0].offset, Eigen::Vector2d(1.0, -4.5));
  EXPECT_EQ(entries[1].name, "seq");
  EXPECT_EQ(entries[1].path, dir / "seq");
  EXPECT_EQ(entries[1].labels, dir / "seq" / "labels.xml");
  const GridSpec g = grid_for_index_entry(entries[0]);
  EXPECT_EQ(g.cols, 200);
  EXPECT_EQ(g.rows, 200);
  EXPECT_NEAR(g.origin.x(), -4.0, 1e-12);
  EXPECT_NEAR(g.origin.y(), -9.5, 1e-12);

  // A byte order mark before the first line (Windows editors) is not part of the folder name.
  write_text(dir / "bom.txt", "\xEF\xBB\xBF" + dir.path().string() + "\n1\nseq 0 0\n");
  ASSERT_EQ(read_database_index(dir / "bom.txt").size(), 1u);
  EXPECT_EQ(read_database_index(dir / "bom.txt")[0].path, dir / "seq");

  const std::string idx = (dir / "bad.txt").string();
  write_text(dir / "bad.txt", dir.path().string() + "\n3\ncarpet-food 1.0 -4.5\n");
  expect_error<InputError>([&] { read_database_index(dir / "bad.txt"); },
                           idx + ":2: ", "says 3 scenes, lists 1");
  write_text(dir / "bad.txt", dir.path().string() + "\n1\ncarpet-food 1.0\n");
  expect_error<InputError>([&] { read_database_index(dir / "bad.txt"); }, idx + ":3: ", "offset_x");
  write_text(dir / "bad.txt", dir.path().string() + "\n1\nkitchen-food 1.0 2.0\n");
  expect_error<InputError>([&] { read_database_index(dir / "bad.txt"); },
                           idx + ":3: ", "kitchen-food.bag");
}

}  // namespace
}  // namespace dirtflow::stages
