// Writes the seed bags of corpus/ros_bag with the project's BagWriter: tiny (2 x 2 point) clouds
// on /cam3d/rgb/points and tf (as tf/tfMessage, like the IPA database) on /tf, valid ones in
// each compression and broken ones the reader must refuse by name. Each is about 10-15 kB, most
// of it rosbag's 4 kB file header and the message definitions, so there are few of them: the
// fuzzer finds the other broken layouts by mutating these.
//
//   ninja -C build fuzz_make_bag_seeds && build/bin/fuzz_make_bag_seeds tests/fuzz/corpus/ros_bag
#include "io/bag.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

using namespace dirtflow;
using namespace dirtflow::stages;
namespace fs = std::filesystem;

const std::string kTopic = "/cam3d/rgb/points";

OrganizedCloud tiny_cloud(float z) {
  OrganizedCloud c;
  c.points.create(2, 2, CV_32FC3);
  c.colour.create(2, 2, CV_8UC3);
  for (int v = 0; v < 2; ++v)
    for (int u = 0; u < 2; ++u) {
      c.points.at<cv::Vec3f>(v, u) = cv::Vec3f(0.1f * u, 0.1f * v, z);
      c.colour.at<cv::Vec3b>(v, u) = cv::Vec3b(40 * u, 80 * v, 200);
    }
  return c;
}

void write_tf(BagWriter& w) {
  for (int i = 0; i < 3; ++i) {
    const double t = 10.0 + 0.5 * i;
    Pose odom_base = Pose::Identity();
    odom_base.translation().x() = 0.1 * i;
    std::vector<TransformRecord> tf;
    tf.push_back({"/map", "odom", t, Pose::Identity()});
    tf.push_back({"odom", "base_link", t, odom_base});
    tf.push_back({"base_link", "cam3d_link", t, Pose::Identity()});
    w.write_tf("/tf", t, tf, /*legacy_datatype=*/true);
  }
}

void good(const fs::path& path, BagCompression c) {
  BagWriter w(path, c);
  write_tf(w);
  w.write_cloud(kTopic, 10.2, tiny_cloud(1.0f), "cam3d_link");
  w.write_cloud(kTopic, 10.7, tiny_cloud(1.5f), "/cam3d_link");
  w.write_cloud(kTopic, 20.0, tiny_cloud(2.0f), "cam3d_link");  // after the last tf: skipped
  w.close();
}

void one_cloud(const fs::path& path, const RawPointCloud& cloud) {
  BagWriter w(path);
  write_tf(w);
  w.write_cloud(kTopic, 10.2, cloud);
  w.close();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FOLDER\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[1];
  fs::create_directories(dir);
  good(dir / "good_none.bag", BagCompression::none);
  good(dir / "good_bz2.bag", BagCompression::bz2);
  good(dir / "good_lz4.bag", BagCompression::lz4);
  {
    BagWriter w(dir / "no_tf.bag");
    w.write_cloud(kTopic, 10.2, tiny_cloud(1.0f), "cam3d_link");
    w.close();
  }
  // One broken cloud each (the reader stops at the first).
  const RawPointCloud ok = make_point_cloud(tiny_cloud(1.0f), "cam3d_link");
  RawPointCloud flat = ok;
  flat.width = 4;
  flat.height = 1;
  one_cloud(dir / "unorganised_cloud.bag", flat);
  RawPointCloud no_rgb = ok;
  no_rgb.fields.pop_back();
  one_cloud(dir / "cloud_without_rgb.bag", no_rgb);
  RawPointCloud short_data = ok;
  short_data.data.resize(short_data.data.size() / 2);
  one_cloud(dir / "cloud_data_short.bag", short_data);
  {
    // The first half of a good bag: no index at the end.
    std::ifstream in(dir / "good_none.bag", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir / "truncated.bag", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  return 0;
}
