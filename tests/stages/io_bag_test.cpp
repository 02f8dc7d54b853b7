// ROS 1 bags written with rosbag_storage (through BagWriter, which is rosbag::Bag in
// write mode) and read back with BagReader.
#include "io/bag.h"
#include "io/input_error.h"
#include "io_test_util.h"

#include <cmath>
#include <limits>

namespace dirtflow::stages {
namespace {
namespace fs = std::filesystem;
using testing::expect_error;
using testing::TempDir;

constexpr int kW = 8, kH = 6;
const std::string kTopic = "/cam3d/rgb/points";

OrganizedCloud make_cloud(int seed) {
  OrganizedCloud c;
  c.points.create(kH, kW, CV_32FC3);
  c.colour.create(kH, kW, CV_8UC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      c.points.at<cv::Vec3f>(v, u) = (u == v)
                                         ? cv::Vec3f(nan, nan, nan)
                                         : cv::Vec3f(0.01f * u, -0.02f * v, 1.0f + 0.1f * seed);
      c.colour.at<cv::Vec3b>(v, u) = cv::Vec3b(10 * u, 20 * v, 100 + seed);
    }
  return c;
}

Pose make_pose(double x, double y, double z, const Eigen::Quaterniond& q) {
  Pose p = Pose::Identity();
  p.linear() = q.normalized().toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

// map -> odom (fixed), odom -> base_link (moving: x = t - 10 m, yaw = 0.2 (t - 10) rad),
// base_link -> cam3d_link (fixed: 1.26 m up, optical axes tilted 30 deg down).
const Pose kMapOdom =
    make_pose(1.0, -2.0, 0.0, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())));
Pose odom_base(double t) {
  return make_pose(
      t - 10.0, 0.0, 0.0,
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * (t - 10.0), Eigen::Vector3d::UnitZ())));
}
const Pose kBaseCam = make_pose(
    0.1, 0.0, 1.26,
    Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2 - M_PI / 6, Eigen::Vector3d::UnitX())));
Pose expected_pose(double t) { return kMapOdom * odom_base(t) * kBaseCam; }

// tf at 10.0, 10.1, ..., 11.0; the map spelled "/map" and "map" alternately.
// legacy: record /tf as tf/tfMessage (as the database does) rather than tf2_msgs/TFMessage.
void write_tf(BagWriter& w, bool connected = true, bool with_map = true, bool legacy = true) {
  for (int i = 0; i <= 10; ++i) {
    const double t = 10.0 + 0.1 * i;
    std::vector<TransformRecord> tf;
    if (with_map) tf.push_back({i % 2 ? "/map" : "map", "/odom", t, kMapOdom});
    if (connected) tf.push_back({"odom", "base_link", t, odom_base(t)});
    tf.push_back({"/base_link", "cam3d_link", t, kBaseCam});
    w.write_tf("/tf", t, tf, legacy);
  }
}

fs::path write_good_bag(const TempDir& dir, BagCompression c,
                        const std::string& name = "scene.bag") {
  const fs::path path = dir / name;
  BagWriter w(path, c);
  write_tf(w);
  w.write_cloud(kTopic, 10.05, make_cloud(0), "/cam3d_link");
  w.write_cloud(kTopic, 10.55, make_cloud(1), "cam3d_link");
  w.write_cloud(kTopic, 12.0, make_cloud(2), "cam3d_link");  // after the last tf: skipped
  w.write_cloud(kTopic, 10.93, make_cloud(3), "cam3d_link");
  w.close();
  return path;
}

void expect_same_cloud(const OrganizedCloud& a, const OrganizedCloud& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(cv::norm(a.colour, b.colour, cv::NORM_INF), 0.0);
  for (int v = 0; v < a.height(); ++v)
    for (int u = 0; u < a.width(); ++u) {
      const cv::Vec3f p = a.points.at<cv::Vec3f>(v, u), q = b.points.at<cv::Vec3f>(v, u);
      for (int k = 0; k < 3; ++k) {
        if (std::isnan(q[k]))
          EXPECT_TRUE(std::isnan(p[k]));
        else
          EXPECT_EQ(p[k], q[k]);
      }
    }
}

class IoBagCompression : public ::testing::TestWithParam<BagCompression> {};

TEST_P(IoBagCompression, RoundTripPosesAtInterpolatedStamps) {
  TempDir dir;
  const fs::path path = write_good_bag(dir, GetParam());
  // /tf recorded as tf/tfMessage, like the database (ConfigurableTopicAndNames: tf2_msgs).
  EXPECT_NE(testing::read_text(path).find("type=tf/tfMessage"), std::string::npos);
  auto reader = open_reader(path);
  EXPECT_EQ(reader->size(), std::optional<std::size_t>(4));
  RgbdSample s;
  const std::pair<double, int> expected[] = {{10.05, 0}, {10.55, 1}, {10.93, 3}};
  for (const auto& [t, seed] : expected) {
    ASSERT_TRUE(reader->next(s));
    EXPECT_NEAR(s.timestamp, t, 1e-6);
    expect_same_cloud(s.cloud, make_cloud(seed));
    const Pose e = expected_pose(s.timestamp);
    EXPECT_LT((s.world_from_camera.translation() - e.translation()).norm(), 1e-6) << "t=" << t;
    EXPECT_LT((s.world_from_camera.linear() - e.linear()).cwiseAbs().maxCoeff(), 1e-6) << "t=" << t;
    EXPECT_FALSE(s.intrinsics.has_value());
  }
  EXPECT_FALSE(reader->next(s));
  const ReaderReport& r = reader->report();
  EXPECT_EQ(r.entries, 4u);
  EXPECT_EQ(r.delivered, 3u);
  EXPECT_EQ(r.skipped, 1u);
  EXPECT_EQ(r.skipped_by_reason.count("no transform (tf extrapolation)"), 1u) << r.summary();
}

INSTANTIATE_TEST_SUITE_P(AllChunkKinds, IoBagCompression,
                         ::testing::Values(BagCompression::none, BagCompression::bz2,
                                           BagCompression::lz4),
                         [](const auto& info) { return to_string(info.param); });

TEST(IoBag, ConfigurableTopicAndNames) {
  TempDir dir;
  const fs::path path = dir / "other.bag";
  {
    BagWriter w(path, BagCompression::lz4);
    write_tf(w, true, true, /*legacy=*/false);
    w.write_cloud("/camera/points", 10.5, make_cloud(0), "cam3d_link");
    w.close();
  }
  EXPECT_NE(testing::read_text(path).find("type=tf2_msgs/TFMessage"), std::string::npos);
  ReaderOptions o;
  o.cloud_topic = "/camera/points";
  o.map_frame = "/map";
  BagReader reader(path, o);
  RgbdSample s;
  ASSERT_TRUE(reader.next(s));
  EXPECT_LT((s.world_from_camera.translation() - expected_pose(10.5).translation()).norm(), 1e-6);
  expect_error<InputError>([&] { BagReader r(path); }, path.string() + ": ",
                           "no messages on topic /cam3d/rgb/points");
  EXPECT_EQ(parse_bag_compression("bz2"), BagCompression::bz2);
  EXPECT_FALSE(parse_bag_compression("zip").has_value());
  EXPECT_EQ(labels_path_for(path), dir / "other.xml");
  EXPECT_EQ(scene_name_for(path), "other");
}

// map -> odom published at 1 Hz only (like a slow localiser), the rest at 10 Hz, written
// interleaved with the clouds as a recorder would: the cloud at 10.55 must wait for the
// map -> odom message of 11.0 to be interpolated.
TEST(IoBag, SlowTfEdgeIsWaitedFor) {
  TempDir dir;
  const fs::path path = dir / "slow.bag";
  {
    BagWriter w(path, BagCompression::lz4);
    for (int i = 0; i <= 10; ++i) {
      const double t = 10.0 + 0.1 * i;
      std::vector<TransformRecord> tf = {{"odom", "base_link", t, odom_base(t)},
                                         {"base_link", "cam3d_link", t, kBaseCam}};
      if (i == 0 || i == 10) tf.push_back({"/map", "odom", t, kMapOdom});
      w.write_tf("/tf", t, tf, true);
      if (i == 5) w.write_cloud(kTopic, 10.55, make_cloud(0), "cam3d_link");
    }
    w.close();
  }
  RgbdSample s;
  {
    BagReader reader(path);
    ASSERT_TRUE(reader.next(s));
    EXPECT_LT((s.world_from_camera.translation() - expected_pose(10.55).translation()).norm(),
              1e-6);
    EXPECT_FALSE(reader.next(s));
  }
  ReaderOptions no_wait;
  no_wait.tf_wait_s = 0.2;  // gives up at tf 10.75, before map -> odom of 11.0 arrives
  BagReader impatient(path, no_wait);
  EXPECT_FALSE(impatient.next(s));
  EXPECT_EQ(impatient.report().skipped_by_reason.count("no transform (tf extrapolation)"), 1u)
      << impatient.report().summary();
}

// A fixed camera: the whole tree on /tf_static, written once before the clouds; /tf
// holds an unrelated frame. Clouds resolve at once (no dynamic tf past them needed).
TEST(IoBag, StaticTreeOnTfStatic) {
  TempDir dir;
  const fs::path path = dir / "static.bag";
  {
    BagWriter w(path);
    w.write_tf("/tf_static", 1.0,
               {{"map", "odom", 1.0, kMapOdom}, {"odom", "cam3d_link", 1.0, kBaseCam}});
    w.write_tf("/tf", 1.0, {{"map", "elsewhere", 1.0, Pose::Identity()}});
    for (int i = 0; i < 60; ++i) w.write_cloud(kTopic, 10.0 + i, make_cloud(0), "cam3d_link");
    w.close();
  }
  ReaderOptions o;
  o.tf_topics = {"/tf", "/tf_static"};
  BagReader reader(path, o);
  RgbdSample s;
  int n = 0;
  while (reader.next(s)) {
    EXPECT_LT((s.world_from_camera.translation() - (kMapOdom * kBaseCam).translation()).norm(),
              1e-9);
    ++n;
  }
  EXPECT_EQ(n, 60);
  EXPECT_EQ(reader.report().skipped, 0u);
}

TEST(IoBag, TruncatedAndMissingBags) {
  TempDir dir;
  const fs::path good = write_good_bag(dir, BagCompression::none);
  const std::string bytes = testing::read_text(good);
  for (const double fraction : {0.5, 0.9, 0.02}) {
    const fs::path cut = dir / "cut.bag";
    testing::write_text(cut, bytes.substr(0, static_cast<std::size_t>(bytes.size() * fraction)));
    std::string message;
    try {
      BagReader r(cut);
      RgbdSample s;
      while (r.next(s)) {
      }
    } catch (const InputError& e) {
      message = e.what();
    }
    EXPECT_EQ(message.rfind(cut.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find("cannot read bag"), std::string::npos) << message;
  }
  expect_error<InputError>([&] { BagReader r(dir / "missing.bag"); },
                           (dir / "missing.bag").string() + ": ", "does not exist");
  testing::write_text(dir / "text.bag", "this is not a bag\n");
  expect_error<InputError>([&] { BagReader r(dir / "text.bag"); },
                           (dir / "text.bag").string() + ": ", "cannot read bag");
}

// Bytes of a bag, for damaging it: little-endian 32-bit value at `pos`.
void put_u32(std::string& bytes, std::size_t pos, uint32_t v) {
  ASSERT_LE(pos + 4, bytes.size());
  for (int i = 0; i < 4; ++i) bytes[pos + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}
uint32_t get_u32(const std::string& bytes, std::size_t pos) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(static_cast<unsigned char>(bytes[pos + i])) << (8 * i);
  return v;
}
// Where `what` first occurs at or after `from`; fails the test when it does not.
std::size_t find(const std::string& bytes, const std::string& what, std::size_t from = 0) {
  const std::size_t at = bytes.find(what, from);
  EXPECT_NE(at, std::string::npos) << what;
  return at == std::string::npos ? 0 : at;
}

// Every length, count and offset of the container is checked before it is used (rosbag's own
// reader trusts them): each damage is named, with the byte it is at.
TEST(IoBag, DamagedStructureIsNamed) {
  TempDir dir;
  const std::string good =
      testing::read_text(write_good_bag(dir, BagCompression::none, "good.bag"));
  const std::string good_bz2 =
      testing::read_text(write_good_bag(dir, BagCompression::bz2, "good_bz2.bag"));
  const std::string index_op = std::string("op=") + '\x04';
  const std::string chunk_op = std::string("op=") + '\x05';
  auto expect = [&](const std::string& bytes, const std::string& part) {
    const fs::path path = dir / "damaged.bag";
    testing::write_text(path, bytes);
    expect_error<InputError>(
        [&] {
          BagReader r(path);
          RgbdSample s;
          while (r.next(s)) {
          }
        },
        path.string() + ": ", part);
  };
  {
    std::string b = good;
    b.replace(0, 12, "#ROSBAG V1.2");
    expect(b, "bag format version '1.2' is not supported (only 2.0)");
  }
  {
    std::string b = good;
    put_u32(b, 13, 0xfffffff0u);  // the file header's header length
    expect(
        b,
        "cannot read bag: file header record at byte 13: a header of 4294967280 bytes runs past the end of the file");
  }
  {
    std::string b = good;
    const std::size_t at = find(b, "index_pos=") + 10;
    put_u32(b, at, 0);
    put_u32(b, at + 4, 0);
    expect(b, "the bag has no index");
  }
  {
    std::string b = good;  // the first index record names connection 99
    const std::size_t op = find(b, index_op);
    put_u32(b, b.rfind("conn=", op) + 5, 99);
    expect(b, ": connection 99 is not declared in the bag's index");
  }
  {
    std::string b = good;  // its first entry points far past the chunk
    const std::size_t entries = find(b, "ver=", find(b, index_op)) + 4 + 4 + 4;
    put_u32(b, entries + 8, 0xffffff00u);
    expect(b, "entry 0 points to offset 4294967040 of a chunk of");
  }
  {
    std::string b = good;
    const std::size_t size = find(b, "size=", find(b, chunk_op)) + 5;
    put_u32(b, size, get_u32(b, size) + 1);
    expect(b, "an uncompressed chunk of");
  }
  {
    std::string b = good_bz2;
    const std::size_t size = find(b, "size=", find(b, chunk_op)) + 5;
    const uint32_t real = get_u32(b, size);
    put_u32(b, size, 0xffffffffu);
    expect(b, "4294967295 bytes uncompressed is more than 1073741824");
    put_u32(b, size, real - 1);
    expect(b, "decompresses to more than the " + std::to_string(real - 1) +
                  " bytes its header declares");
  }
  {
    // The first cloud's point data claims 4 GiB (point_step 32, row_step 256, then its length).
    std::string b = good;
    const std::string steps("\x20\0\0\0\x00\x01\0\0", 8);
    const std::size_t at = find(b, steps) + steps.size();
    ASSERT_EQ(get_u32(b, at), 32u * kW * kH);
    put_u32(b, at, 0xfffffff0u);
    expect(
        b,
        "message 0 on /cam3d/rgb/points is not a PointCloud2: the point data of 4294967280 bytes runs past the end of the");
  }
}

TEST(IoBag, BadCloudsAreClearErrors) {
  TempDir dir;
  const fs::path path = dir / "bad.bag";
  {
    BagWriter w(path);
    write_tf(w);
    RawPointCloud flat = make_point_cloud(make_cloud(0), "cam3d_link");
    flat.width = kW * kH;
    flat.height = 1;
    flat.row_step = flat.point_step * flat.width;
    w.write_cloud(kTopic, 10.2, flat);
    RawPointCloud no_rgb = make_point_cloud(make_cloud(0), "cam3d_link");
    no_rgb.fields.pop_back();
    w.write_cloud(kTopic, 10.3, no_rgb);
    w.close();
  }
  BagReader reader(path);
  RgbdSample s;
  expect_error<InputError>([&] { reader.next(s); }, path.string() + ": ", "not organised");
  expect_error<InputError>([&] { reader.next(s); }, path.string() + ": ", "lacks the 'rgb' field");
}

TEST(IoBag, TfTreeWithoutPathToMap) {
  TempDir dir;
  const fs::path path = dir / "nopath.bag";
  {
    BagWriter w(path);
    write_tf(w, /*connected=*/false);
    w.write_cloud(kTopic, 10.5, make_cloud(0), "cam3d_link");
    w.close();
  }
  BagReader reader(path);
  RgbdSample s;
  EXPECT_FALSE(reader.next(s));
  EXPECT_EQ(reader.report().skipped, 1u);
  EXPECT_EQ(reader.report().skipped_by_reason.count("no transform (no tf path to map)"), 1u)
      << reader.report().summary();
  ReaderOptions strict;
  strict.strict_transforms = true;
  BagReader strict_reader(path, strict);
  expect_error<InputError>([&] { strict_reader.next(s); }, path.string() + ": ",
                           "no transform from map");

  const fs::path nomap = dir / "nomap.bag";
  {
    BagWriter w(nomap);
    write_tf(w, true, /*with_map=*/false);
    w.write_cloud(kTopic, 10.5, make_cloud(0), "cam3d_link");
    w.close();
  }
  {  // known only once the whole tf stream has been read
    BagReader r(nomap);
    expect_error<InputError>([&] { r.next(s); }, nomap.string() + ": ", "no frame 'map'");
  }

  const fs::path notf = dir / "notf.bag";
  {
    BagWriter w(notf);
    w.write_cloud(kTopic, 10.5, make_cloud(0), "cam3d_link");
    w.close();
  }
  expect_error<InputError>([&] { BagReader r(notf); }, notf.string() + ": ",
                           "no tf messages on /tf");
}

}  // namespace
}  // namespace dirtflow::stages
