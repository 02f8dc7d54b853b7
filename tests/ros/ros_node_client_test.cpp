// The ROS side of the node's integration test (ros_node_test.sh starts roscore and
// `dirtflow ros graphs/default.yaml`, then runs this). Everything is asserted over ROS: topics,
// services, /diagnostics. The tests run in file order and build on each other: mapping the
// whole bag, deactivate/activate, reset, validation, bad input.
//
// Environment: DIRTFLOW_TEST_BAG (the bag make_scene_bag wrote, with <bag>.items),
// DIRTFLOW_TEST_FRAMES (its clouds), DIRTFLOW_TEST_REFERENCE (the folder `dirtflow run` wrote
// for the same bag: dirt_map.yaml + dirt_map.pgm), DIRTFLOW_TEST_NODE (the node's name),
// DIRTFLOW_TEST_IMAGES_NODE (a second node with `_input:=images`).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dirtflow_msgs/ValidateCleaningResult.h>
#include <gtest/gtest.h>
#include <nav_msgs/GetMap.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <visualization_msgs/MarkerArray.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

// What the node said last on /diagnostics and ~detections, and its latched map.
struct Observed {
  std::mutex mutex;
  std::map<std::string, std::string> diagnostics;
  int marker_arrays = 0;
  int markers_with_detections = 0;
  nav_msgs::OccupancyGrid latched_map;
  int maps = 0;
};

Observed g_seen;
std::string g_node;
std::unique_ptr<ros::NodeHandle> g_nh;
std::vector<ros::Subscriber> g_subscribers;

std::uint64_t counter(const std::string& key) {
  std::lock_guard lock(g_seen.mutex);
  const auto it = g_seen.diagnostics.find(key);
  return it == g_seen.diagnostics.end() ? 0 : std::stoull(it->second);
}

// The second node (images input) as seen on /diagnostics.
std::map<std::string, std::string> g_images_node;
std::string g_images_node_name;

std::uint64_t images_counter(const std::string& key) {
  std::lock_guard lock(g_seen.mutex);
  const auto it = g_images_node.find(key);
  return it == g_images_node.end() ? 0 : std::stoull(it->second);
}

std::string diagnostic(const std::string& key) {
  std::lock_guard lock(g_seen.mutex);
  const auto it = g_seen.diagnostics.find(key);
  return it == g_seen.diagnostics.end() ? "" : it->second;
}

// Polls `done` every 50 ms for at most `seconds`: no wait in this test is unbounded.
bool wait_until(const std::function<bool()>& done, double seconds) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::WallTime::now() < deadline && ros::ok()) {
    if (done()) return true;
    ros::WallDuration(0.05).sleep();
  }
  return done();
}

// The diagnostics are published once a second: wait for a fresh message.
void wait_for_fresh_diagnostics() {
  {
    std::lock_guard lock(g_seen.mutex);
    g_seen.diagnostics["_fresh"] = "0";
  }
  wait_until([] { return diagnostic("_fresh").empty(); }, 5.0);
}

// rosbag play of the test bag, bounded by `timeout`; returns its exit status.
int play_bag(double rate) {
  // -d 0.5: half a second after advertising each topic, so that the node has connected before
  // the first message (rosbag play publishes at once, and a subscriber joins a topic late).
  const std::string command = "timeout 60 rosbag play -q -d 0.5 -r " + std::to_string(rate) + " '" +
                              env("DIRTFLOW_TEST_BAG") + "' > /dev/null 2>&1";
  return std::system(command.c_str());
}

template <class Srv>
bool call(const std::string& name, Srv& srv) {
  return ros::service::call(g_node + "/" + name, srv);
}

nav_msgs::OccupancyGrid get_map() {
  nav_msgs::GetMap srv;
  EXPECT_TRUE(call("get_dirt_map", srv));
  return srv.response.map;
}

int dirty_level() {
  int level = 0;
  g_nh->getParam(g_node + "/dirty_level", level);
  return level;
}

// The reference map `dirtflow run` wrote: map_server PGM (0 dirty, 254 clean, 205 unknown;
// row 0 at the top = highest y) and its YAML.
struct ReferenceMap {
  cv::Mat pgm;
  double resolution = 0, origin_x = 0, origin_y = 0;

  // The class of grid cell (col, row), row 0 at the lowest y: 'd', 'c' or 'u'.
  char at(int col, int row) const {
    const int v = pgm.at<std::uint8_t>(pgm.rows - 1 - row, col);
    return v == 0 ? 'd' : v == 254 ? 'c' : 'u';
  }
  std::pair<double, double> centre(int col, int row) const {
    return {origin_x + (col + 0.5) * resolution, origin_y + (row + 0.5) * resolution};
  }
};

ReferenceMap reference() {
  const std::string dir = env("DIRTFLOW_TEST_REFERENCE");
  const YAML::Node yaml = YAML::LoadFile(dir + "/dirt_map.yaml");
  ReferenceMap r;
  r.pgm = cv::imread(dir + "/dirt_map.pgm", cv::IMREAD_GRAYSCALE);
  r.resolution = yaml["resolution"].as<double>();
  r.origin_x = yaml["origin"][0].as<double>();
  r.origin_y = yaml["origin"][1].as<double>();
  return r;
}

char published_class(const nav_msgs::OccupancyGrid& map, int col, int row, int level) {
  const int v = map.data[static_cast<std::size_t>(row) * map.info.width + col];
  return v < 0 ? 'u' : v >= level ? 'd' : 'c';
}

int dirty_cells(const nav_msgs::OccupancyGrid& map, int level) {
  int n = 0;
  for (const auto v : map.data) n += v >= level;
  return n;
}

const std::uint64_t kFrames = std::strtoull(env("DIRTFLOW_TEST_FRAMES").c_str(), nullptr, 10);
std::uint64_t g_mapped_per_play = 0;  // frames of one play that reach the map (not skipped)

// ---------------------------------------------------------------------------------------------
TEST(RosNode, MapsTheWholeBagLikeDirtflowRun) {
  ASSERT_GT(kFrames, 0u);
  ASSERT_TRUE(
      wait_until([] { return counter("frames_done") == 0 && !diagnostic("active").empty(); }, 30))
      << "no /diagnostics from " << g_node;
  ASSERT_TRUE(ros::service::waitForService(g_node + "/get_dirt_map", ros::Duration(10)));
  // A quarter of the bag's 30 Hz: every frame is mapped even beside other builds on the machine
  // (the 30 Hz figures are the benchmark's, benchmarks/results/ros_node).
  EXPECT_EQ(play_bag(0.25), 0);
  ASSERT_TRUE(wait_until([] { return counter("frames_done") == kFrames; }, 20))
      << "frames done: " << counter("frames_done") << " of " << kFrames;
  EXPECT_EQ(counter("clouds_received"), kFrames);
  EXPECT_EQ(counter("dropped_busy"), 0u);
  EXPECT_EQ(counter("frames_failed"), 0u);
  g_mapped_per_play = counter("frames_mapped");
  EXPECT_GE(2 * g_mapped_per_play, kFrames) << "most frames should reach the map";
  {
    const auto mapped = static_cast<int>(g_mapped_per_play);
    std::lock_guard lock(g_seen.mutex);
    EXPECT_EQ(g_seen.marker_arrays, mapped);
    EXPECT_GT(g_seen.markers_with_detections, 0);
  }

  const int level = dirty_level();
  ASSERT_GE(level, 1);
  const nav_msgs::OccupancyGrid map = get_map();
  const ReferenceMap ref = reference();
  ASSERT_FALSE(ref.pgm.empty());
  ASSERT_EQ(int(map.info.width), ref.pgm.cols);
  ASSERT_EQ(int(map.info.height), ref.pgm.rows);
  EXPECT_NEAR(map.info.resolution, ref.resolution, 1e-6);
  EXPECT_NEAR(map.info.origin.position.x, ref.origin_x, 1e-6);
  EXPECT_NEAR(map.info.origin.position.y, ref.origin_y, 1e-6);
  EXPECT_EQ(map.header.frame_id, "map");
  int differ = 0, ref_dirty = 0;
  for (int row = 0; row < ref.pgm.rows; ++row)
    for (int col = 0; col < ref.pgm.cols; ++col) {
      differ += published_class(map, col, row, level) != ref.at(col, row);
      ref_dirty += ref.at(col, row) == 'd';
    }
  EXPECT_EQ(differ, 0) << "cells unlike dirtflow run's map";
  EXPECT_GT(ref_dirty, 0);

  // The scene's items: most have a dirty cell within 10 cm of their centre.
  std::ifstream items(env("DIRTFLOW_TEST_BAG") + ".items");
  int n_items = 0, marked = 0;
  for (double x, y; items >> x >> y; ++n_items) {
    bool found = false;
    for (int row = 0; row < int(map.info.height) && !found; ++row)
      for (int col = 0; col < int(map.info.width) && !found; ++col) {
        const auto [cx, cy] = ref.centre(col, row);
        found = std::hypot(cx - x, cy - y) < 0.10 && published_class(map, col, row, level) == 'd';
      }
    marked += found;
  }
  ASSERT_GT(n_items, 0);
  EXPECT_GE(2 * marked, n_items) << marked << " of " << n_items << " items marked";

  // The latched topic carries the same map.
  ASSERT_TRUE(wait_until(
      [&] {
        std::lock_guard lock(g_seen.mutex);
        return g_seen.latched_map.data == map.data;
      },
      5));
}

TEST(RosNode, DeactivateStopsMappingAndActivateResumesIt) {
  std_srvs::Trigger off;
  ASSERT_TRUE(call("deactivate_dirt_detection", off));
  EXPECT_TRUE(off.response.success);
  // Whatever fails below, the cases after this one get an active node again.
  struct ActivateAtExit {
    ~ActivateAtExit() {
      std_srvs::Trigger on;
      call("activate_dirt_detection", on);
    }
  } activate_at_exit;
  const std::uint64_t done = counter("frames_done");
  const std::uint64_t received = counter("clouds_received");
  const std::uint64_t ignored = counter("ignored_inactive");
  EXPECT_EQ(play_bag(1.0), 0);
  ASSERT_TRUE(wait_until([&] { return counter("clouds_received") == received + kFrames; }, 10));
  wait_for_fresh_diagnostics();
  EXPECT_EQ(counter("frames_done"), done) << "frames mapped while deactivated";
  EXPECT_EQ(counter("ignored_inactive"), ignored + kFrames);
  EXPECT_EQ(diagnostic("active"), "false");

  // While deactivated, a validation has no frames to observe: refused at once.
  dirtflow_msgs::ValidateCleaningResult validate;
  validate.request.positions.resize(1);
  validate.request.frames = 5;
  ASSERT_TRUE(call("validate_cleaning_result", validate));
  EXPECT_FALSE(validate.response.success);
  EXPECT_NE(validate.response.message.find("deactivated"), std::string::npos)
      << validate.response.message;

  std_srvs::Trigger on;
  ASSERT_TRUE(call("activate_dirt_detection", on));
  EXPECT_TRUE(on.response.success);
  EXPECT_EQ(play_bag(0.25), 0);
  EXPECT_TRUE(wait_until([&] { return counter("frames_done") == done + kFrames; }, 20))
      << "frames done after activation: " << counter("frames_done") - done << " of " << kFrames;
}

TEST(RosNode, ResetClearsTheMap) {
  ASSERT_GT(dirty_cells(get_map(), dirty_level()), 0);
  std_srvs::Trigger reset;
  ASSERT_TRUE(call("reset_dirt_map", reset));
  EXPECT_TRUE(reset.response.success) << reset.response.message;
  const nav_msgs::OccupancyGrid map = get_map();
  for (const auto v : map.data) ASSERT_EQ(v, -1) << "a cell still known after the reset";
  ASSERT_TRUE(wait_until(
      [&] {
        std::lock_guard lock(g_seen.mutex);
        return g_seen.latched_map.data == map.data;
      },
      5))
      << "the latched map was not cleared";
}

TEST(RosNode, ValidateCleaningResultReturnsTheDirtyPositionsAndNotTheCleanOnes) {
  // Dirty: the centres of dirtflow run's dirty cells. Clean: centres of every other one of its
  // clean cells at least 20 cm from any dirty one.
  const ReferenceMap ref = reference();
  std::vector<geometry_msgs::Point> dirty, clean;
  std::vector<std::pair<double, double>> dirty_xy;
  for (int row = 0; row < ref.pgm.rows; ++row)
    for (int col = 0; col < ref.pgm.cols; ++col)
      if (ref.at(col, row) == 'd') dirty_xy.push_back(ref.centre(col, row));
  for (int row = 0; row < ref.pgm.rows; ++row)
    for (int col = 0; col < ref.pgm.cols; ++col) {
      const auto [x, y] = ref.centre(col, row);
      geometry_msgs::Point p;
      p.x = x;
      p.y = y;
      if (ref.at(col, row) == 'd') {
        dirty.push_back(p);
        continue;
      }
      if (ref.at(col, row) != 'c' || (row + col) % 2 != 0) continue;  // a spread-out sample
      bool far = true;
      for (const auto& [dx, dy] : dirty_xy) far = far && std::hypot(dx - x, dy - y) >= 0.2;
      if (far) clean.push_back(p);
    }
  ASSERT_FALSE(dirty.empty());
  ASSERT_GE(clean.size(), 5u);

  dirtflow_msgs::ValidateCleaningResult srv;
  srv.request.positions = dirty;
  srv.request.positions.insert(srv.request.positions.end(), clean.begin(), clean.end());
  // The whole bag: the frames that made dirtflow run's map.
  srv.request.frames = static_cast<std::uint32_t>(g_mapped_per_play);
  srv.request.timeout = 40;
  std::atomic<bool> answered{false};
  bool called = false;
  std::thread caller([&] {
    called = call("validate_cleaning_result", srv);
    answered = true;
  });
  ros::WallDuration(1.0).sleep();  // the validation starts before the first frame
  EXPECT_FALSE(answered.load());
  EXPECT_EQ(play_bag(0.25), 0);
  caller.join();
  ASSERT_TRUE(called);
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.frames_observed, g_mapped_per_play);
  EXPECT_EQ(srv.response.dirty.size(), dirty.size()) << srv.response.message;
  EXPECT_EQ(srv.response.clean.size(), clean.size()) << srv.response.message;
  EXPECT_TRUE(srv.response.not_observed.empty()) << srv.response.message;
  for (std::size_t i = 0; i < std::min(dirty.size(), srv.response.dirty.size()); ++i) {
    EXPECT_DOUBLE_EQ(srv.response.dirty[i].x, dirty[i].x);
    EXPECT_DOUBLE_EQ(srv.response.dirty[i].y, dirty[i].y);
  }
}

// A small organised cloud in front of the camera, with these fields.
sensor_msgs::PointCloud2 small_cloud(bool with_rgb, std::uint32_t width, std::uint32_t height,
                                     const std::string& frame) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp = ros::Time(1305031102.5);  // inside the bag's time: tf keeps its history
  c.header.frame_id = frame;
  c.width = width;
  c.height = height;
  const char* names[] = {"x", "y", "z", "rgb"};
  for (int i = 0; i < (with_rgb ? 4 : 3); ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = static_cast<std::uint32_t>(4 * i);
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
  }
  c.point_step = 16;
  c.row_step = c.point_step * width;
  c.data.assign(static_cast<std::size_t>(c.row_step) * height, 0);
  for (std::size_t i = 0; i < std::size_t(width) * height; ++i) {
    const float xyz[3] = {0.0f, 0.0f, 1.0f};
    std::memcpy(&c.data[i * 16], xyz, sizeof xyz);
  }
  return c;
}

TEST(RosNode, BadInputIsCountedWithItsReasonAndTheNodeKeepsRunning) {
  ros::Publisher clouds = g_nh->advertise<sensor_msgs::PointCloud2>("/cam3d/rgb/points", 10);
  ASSERT_TRUE(wait_until([&] { return clouds.getNumSubscribers() > 0; }, 10));
  // Layout problems are found before the pose is looked up; "nowhere" has no pose in tf.
  auto send = [&](const sensor_msgs::PointCloud2& cloud) {
    clouds.publish(cloud);
    ros::WallDuration(0.3).sleep();  // one at a time: none is dropped as busy
  };
  // The publisher sees the node's subscription before the connection carries messages for
  // sure (on a loaded machine a first message was lost): send clouds without rgb until the node
  // counts one, then wait a diagnostics period so that the counts below start after all of them.
  const std::uint64_t before_contact = counter("rejected_cloud_layout");
  ASSERT_TRUE(wait_until(
      [&] {
        send(small_cloud(false, 4, 3, "cam3d_link"));
        return counter("rejected_cloud_layout") > before_contact;
      },
      10));
  ros::WallDuration(1.5).sleep();
  const std::uint64_t layout = counter("rejected_cloud_layout");
  const std::uint64_t unorganised = counter("rejected_unorganised_cloud");
  const std::uint64_t no_tf = counter("rejected_no_tf");
  send(small_cloud(false, 4, 3, "cam3d_link"));  // no rgb, twice: logged once, counted twice
  send(small_cloud(false, 4, 3, "cam3d_link"));
  send(small_cloud(true, 12, 1, "cam3d_link"));  // unorganised
  send(small_cloud(true, 4, 3, "nowhere"));      // no tf
  EXPECT_TRUE(wait_until([&] { return counter("rejected_no_tf") == no_tf + 1; }, 5));
  EXPECT_EQ(counter("rejected_cloud_layout"), layout + 2);
  EXPECT_EQ(counter("rejected_unorganised_cloud"), unorganised + 1);
  EXPECT_NE(diagnostic("last_reason_rejected_cloud_layout").find("lacks the 'rgb' field"),
            std::string::npos);
  EXPECT_NE(diagnostic("last_reason_rejected_unorganised_cloud").find("not organised"),
            std::string::npos);
  EXPECT_NE(diagnostic("last_reason_rejected_no_tf").find("'nowhere'"), std::string::npos);

  dirtflow_msgs::ValidateCleaningResult empty;
  empty.request.frames = 5;
  ASSERT_TRUE(call("validate_cleaning_result", empty));
  EXPECT_FALSE(empty.response.success);
  EXPECT_NE(empty.response.message.find("list of positions is empty"), std::string::npos)
      << empty.response.message;
  dirtflow_msgs::ValidateCleaningResult no_frames;
  no_frames.request.positions.resize(1);
  ASSERT_TRUE(call("validate_cleaning_result", no_frames));
  EXPECT_FALSE(no_frames.response.success);

  // Still running: the services answer and good frames are mapped.
  nav_msgs::GetMap still;
  EXPECT_TRUE(call("get_dirt_map", still));
  const std::uint64_t done = counter("frames_done");
  EXPECT_EQ(play_bag(0.25), 0);
  EXPECT_TRUE(wait_until([&] { return counter("frames_done") == done + kFrames; }, 20));
}

// Depth + colour + camera info, as a driver publishes them: 16UC1 depth (mm) of a flat floor
// 1.5 m away, grey colour of `colour_width` columns.
void send_images(ros::Publisher& depth_pub, ros::Publisher& colour_pub, ros::Publisher& info_pub,
                 std::uint32_t colour_width) {
  const std::uint32_t w = 64, h = 48;
  std_msgs::Header header;
  header.stamp = ros::Time(1305031102.5);  // inside the bag's time: tf has the camera's pose
  header.frame_id = "cam3d_link";
  sensor_msgs::Image depth;
  depth.header = header;
  depth.width = w;
  depth.height = h;
  depth.encoding = "16UC1";
  depth.step = 2 * w;
  depth.data.resize(std::size_t(depth.step) * h);
  for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
    const std::uint16_t mm = 1500;
    std::memcpy(&depth.data[2 * i], &mm, 2);
  }
  sensor_msgs::Image colour;
  colour.header = header;
  colour.width = colour_width;
  colour.height = h;
  colour.encoding = "bgr8";
  colour.step = 3 * colour_width;
  colour.data.assign(std::size_t(colour.step) * h, 128);
  sensor_msgs::CameraInfo info;
  info.header = header;
  info.width = w;
  info.height = h;
  info.K = {50.0, 0, 31.5, 0, 50.0, 23.5, 0, 0, 1};
  depth_pub.publish(depth);
  colour_pub.publish(colour);
  info_pub.publish(info);
}

TEST(RosNode, ImagePairsBecomeFramesAndMismatchedOnesAreRejected) {
  if (g_images_node_name.empty()) GTEST_SKIP() << "no images node";
  ros::Publisher depth =
      g_nh->advertise<sensor_msgs::Image>("/cam3d/depth_registered/image_raw", 2);
  ros::Publisher colour = g_nh->advertise<sensor_msgs::Image>("/cam3d/rgb/image_raw", 2);
  ros::Publisher info = g_nh->advertise<sensor_msgs::CameraInfo>("/cam3d/rgb/camera_info", 2);
  ASSERT_TRUE(wait_until(
      [&] {
        return depth.getNumSubscribers() > 0 && colour.getNumSubscribers() > 0 &&
               info.getNumSubscribers() > 0;
      },
      10));
  ASSERT_TRUE(wait_until([&] { return !g_images_node.empty(); }, 5))
      << "no diagnostics of the images node";
  const std::uint64_t done = images_counter("frames_done");
  const std::uint64_t rejected = images_counter("rejected_images");
  send_images(depth, colour, info, 64);
  EXPECT_TRUE(wait_until([&] { return images_counter("frames_done") == done + 1; }, 5))
      << "a depth/colour/info triple did not go through the graph";
  send_images(depth, colour, info, 32);  // colour not registered to the depth
  EXPECT_TRUE(wait_until([&] { return images_counter("rejected_images") == rejected + 1; }, 5));
  std::lock_guard lock(g_seen.mutex);
  EXPECT_NE(g_images_node["last_reason_rejected_images"].find("not registered"), std::string::npos);
}

TEST(RosNode, AlignedNodeKeepsTheGivenGridAndNeverReportsExcludedCells) {
  // ros_node_test.sh: /dirtflow_aligned has ~grid_origin [-1, -3], ~grid_size [100, 120],
  // ~grid_resolution 0.05 and an exclusion mask occupied where x < 1.8 m. It saw every bag play.
  const std::string aligned = env("DIRTFLOW_TEST_ALIGNED_NODE");
  if (aligned.empty()) GTEST_SKIP() << "no aligned node";
  nav_msgs::GetMap srv;
  ASSERT_TRUE(ros::service::call(aligned + "/get_dirt_map", srv));
  const nav_msgs::OccupancyGrid& map = srv.response.map;
  ASSERT_EQ(map.info.width, 100u);
  ASSERT_EQ(map.info.height, 120u);
  EXPECT_NEAR(map.info.resolution, 0.05, 1e-6);
  EXPECT_NEAR(map.info.origin.position.x, -1.0, 1e-9);
  EXPECT_NEAR(map.info.origin.position.y, -3.0, 1e-9);
  int known_excluded = 0, known_elsewhere = 0;
  for (std::uint32_t row = 0; row < map.info.height; ++row)
    for (std::uint32_t col = 0; col < map.info.width; ++col) {
      const bool excluded = -1.0 + (col + 0.5) * 0.05 < 1.8;
      const bool known = map.data[row * map.info.width + col] >= 0;
      known_excluded += excluded && known;
      known_elsewhere += !excluded && known;
    }
  EXPECT_EQ(known_excluded, 0) << "cells under the exclusion mask were reported";
  EXPECT_GT(known_elsewhere, 0);
  // ... and the unmasked map does know cells there: the mask removed something.
  const ReferenceMap ref = reference();
  int ref_known_excluded = 0;
  for (int row = 0; row < ref.pgm.rows; ++row)
    for (int col = 0; col < ref.pgm.cols; ++col)
      ref_known_excluded += ref.at(col, row) != 'u' && ref.centre(col, row).first < 1.8;
  EXPECT_GT(ref_known_excluded, 0);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "dirtflow_test_client", ros::init_options::AnonymousName);
  g_node = env("DIRTFLOW_TEST_NODE").empty() ? "/dirtflow" : env("DIRTFLOW_TEST_NODE");
  g_images_node_name = env("DIRTFLOW_TEST_IMAGES_NODE");
  if (!ros::master::check()) {
    std::fprintf(stderr, "no ROS master at %s\n", ros::master::getURI().c_str());
    return 1;
  }
  g_nh = std::make_unique<ros::NodeHandle>();
  g_subscribers.push_back(g_nh->subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10,
      boost::function<void(const diagnostic_msgs::DiagnosticArray::ConstPtr&)>(
          [](const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
            for (const auto& status : msg->status) {
              std::map<std::string, std::string>* seen = nullptr;
              std::lock_guard lock(g_seen.mutex);
              if (status.name.rfind(g_node + ":", 0) == 0) seen = &g_seen.diagnostics;
              if (!g_images_node_name.empty() &&
                  status.name.rfind(g_images_node_name + ":", 0) == 0)
                seen = &g_images_node;
              if (!seen) continue;
              seen->clear();
              for (const auto& kv : status.values) (*seen)[kv.key] = kv.value;
            }
          })));
  g_subscribers.push_back(g_nh->subscribe<visualization_msgs::MarkerArray>(
      g_node + "/detections", 100,
      boost::function<void(const visualization_msgs::MarkerArray::ConstPtr&)>(
          [](const visualization_msgs::MarkerArray::ConstPtr& msg) {
            std::lock_guard lock(g_seen.mutex);
            ++g_seen.marker_arrays;
            bool has_detection = false;
            for (const auto& m : msg->markers)
              has_detection = has_detection || (m.action == visualization_msgs::Marker::ADD &&
                                                m.header.frame_id == "map");
            g_seen.markers_with_detections += has_detection;
          })));
  g_subscribers.push_back(g_nh->subscribe<nav_msgs::OccupancyGrid>(
      g_node + "/dirt_map", 2,
      boost::function<void(const nav_msgs::OccupancyGrid::ConstPtr&)>(
          [](const nav_msgs::OccupancyGrid::ConstPtr& msg) {
            std::lock_guard lock(g_seen.mutex);
            g_seen.latched_map = *msg;
            ++g_seen.maps;
          })));
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return result;
}
