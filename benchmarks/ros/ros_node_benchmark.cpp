// The ROS node under a live 30 Hz stream: latency from a cloud's stamp to its detections
// arriving on ~detections, and the clouds the node dropped. Needs a running master and node
// (run_ros_node_benchmark.sh starts both, then this).
//
// Set-up (not timed): frames of the synthetic office scene rendered at the Kinect's 640 x 480
// into sensor_msgs/PointCloud2 messages. Timed: `frames` clouds published at `rate_hz`, each
// stamped with the wall time it is sent and preceded by its camera pose on /tf at that stamp,
// as a driver does; then a wait for the node to finish them.
//
// Counters: p50_ms and p99_ms (cloud stamp -> MarkerArray received), received (marker arrays),
// dropped (the node's dropped_busy on /diagnostics), lost (its dropped_transport: header.seq
// gaps, clouds that never reached its callback), sent. `publisher_queue` is the benchmark's own
// outgoing queue: roscpp drops a publisher's oldest message when more than that many wait to be
// written to a subscriber, which the node then counts as lost. `warmup` clouds go first, at the
// same rate, untimed; what the node dropped or lost of them is in warmup_dropped and
// warmup_lost. The timed frames without detections are listed on stderr as index ranges, to
// see when in the run they went missing.
#include <benchmark/benchmark.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include "io/bag.h"
#include "synth/synthetic_scene.h"

namespace {

using namespace dirtflow;

sensor_msgs::PointCloud2 to_message(const stages::RawPointCloud& raw) {
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = raw.frame_id;
  msg.width = raw.width;
  msg.height = raw.height;
  for (const auto& f : raw.fields) {
    sensor_msgs::PointField field;
    field.name = f.name;
    field.offset = f.offset;
    field.datatype = f.datatype;
    field.count = f.count;
    msg.fields.push_back(field);
  }
  msg.point_step = raw.point_step;
  msg.row_step = raw.row_step;
  msg.is_dense = raw.is_dense;
  msg.data = raw.data;
  return msg;
}

struct Received {
  std::mutex mutex;
  std::vector<double> latencies;  // s
  std::vector<ros::Time> stamps;  // of the clouds whose detections arrived
  double dropped = 0;             // the node's dropped_busy
  double lost = 0;                // the node's dropped_transport
};

// Prints the indices of the frames whose detections never arrived, as ranges ("12-14, 301").
// The node's frames carry their stamp as seconds in a double, so a marker's stamp matches its
// cloud's to a microsecond, not to the nanosecond.
void report_missing_frames(const std::vector<ros::Time>& sent, std::vector<ros::Time> arrived,
                           std::uint32_t publisher_queue) {
  std::sort(arrived.begin(), arrived.end());
  const ros::Duration tolerance(0, 1000);
  auto has_arrived = [&](const ros::Time& stamp) {
    const auto it = std::lower_bound(arrived.begin(), arrived.end(), stamp - tolerance);
    return it != arrived.end() && *it <= stamp + tolerance;
  };
  const int count = static_cast<int>(sent.size());
  std::string ranges;
  int missing = 0;
  for (int first = 0; first < count; ++first) {
    if (has_arrived(sent[first])) continue;
    int last = first;
    while (last + 1 < count && !has_arrived(sent[last + 1])) ++last;
    missing += last - first + 1;
    ranges += (ranges.empty() ? "" : ", ") + std::to_string(first) +
              (last > first ? "-" + std::to_string(last) : std::string());
    first = last;
  }
  std::fprintf(stderr, "publisher queue %u: %d of %d frames without detections%s%s\n",
               publisher_queue, missing, count, missing ? ": " : "", ranges.c_str());
}

void BM_RosNode_LiveStream(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  const double rate_hz = static_cast<double>(state.range(1));
  const auto publisher_queue = static_cast<std::uint32_t>(state.range(2));
  const int warmup_frames = static_cast<int>(state.range(3));
  const std::string node =
      std::getenv("DIRTFLOW_NODE") ? std::getenv("DIRTFLOW_NODE") : "/dirtflow";
  if (!ros::isInitialized()) {
    int argc = 0;
    ros::init(argc, nullptr, "dirtflow_node_benchmark", ros::init_options::AnonymousName);
  }
  if (!ros::master::check())
    return state.SkipWithError("no ROS master (run_ros_node_benchmark.sh)");

  constexpr int kRendered = 30;  // rendered once, sent in a loop (one second of the drive)
  stages::SynthParams p;
  p.floor = stages::FloorType::kOffice;
  p.dirt = stages::DirtGroup::kPaper2;
  p.frame_count = kRendered;
  p.frame_rate_hz = rate_hz;
  const stages::SyntheticScene scene(p);
  std::vector<sensor_msgs::PointCloud2> clouds;
  std::vector<Pose> poses;
  stages::SyntheticFrame f;
  stages::SynthWorkspace ws;
  for (int i = 0; i < kRendered; ++i) {
    scene.render(i, f, ws);
    clouds.push_back(to_message(stages::make_point_cloud(f.cloud, "cam3d_link")));
    poses.push_back(f.world_from_camera);
  }

  ros::NodeHandle nh;
  Received received;
  ros::Subscriber markers = nh.subscribe<visualization_msgs::MarkerArray>(
      node + "/detections", 100,
      boost::function<void(const visualization_msgs::MarkerArray::ConstPtr&)>(
          [&](const visualization_msgs::MarkerArray::ConstPtr& msg) {
            const ros::Time stamp = msg->markers.front().header.stamp;
            const double latency = (ros::Time::now() - stamp).toSec();
            std::lock_guard lock(received.mutex);
            received.latencies.push_back(latency);
            received.stamps.push_back(stamp);
          }));
  ros::Subscriber diagnostics = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10,
      boost::function<void(const diagnostic_msgs::DiagnosticArray::ConstPtr&)>(
          [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
            for (const auto& s : msg->status)
              for (const auto& kv : s.values)
                if (s.name.rfind(node + ":", 0) == 0 && kv.key == "dropped_busy") {
                  std::lock_guard lock(received.mutex);
                  received.dropped = std::stod(kv.value);
                } else if (s.name.rfind(node + ":", 0) == 0 && kv.key == "dropped_transport") {
                  std::lock_guard lock(received.mutex);
                  received.lost = std::stod(kv.value);
                }
          }));
  ros::Publisher cloud_pub =
      nh.advertise<sensor_msgs::PointCloud2>("/cam3d/rgb/points", publisher_queue);
  ros::Publisher tf_pub = nh.advertise<tf2_msgs::TFMessage>("/tf", 10);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  for (int i = 0;
       i < 100 && (cloud_pub.getNumSubscribers() == 0 || markers.getNumPublishers() == 0); ++i)
    ros::WallDuration(0.1).sleep();
  if (cloud_pub.getNumSubscribers() == 0)
    return state.SkipWithError(("no node subscribed: " + node).c_str());
  // Publishes `count` clouds at rate_hz, numbered from `first_seq` as a driver numbers its
  // clouds, each after its camera pose at the same stamp.
  auto stream = [&](int count, int first_seq, std::vector<ros::Time>& stamps) {
    ros::Rate rate(rate_hz);
    for (int i = 0; i < count; ++i) {
      const int seq = first_seq + i;
      const ros::Time stamp = ros::Time::now();
      stamps.push_back(stamp);
      tf2_msgs::TFMessage tf;
      geometry_msgs::TransformStamped t = tf2::eigenToTransform(poses[seq % kRendered]);
      t.header.stamp = stamp;
      t.header.frame_id = "map";
      t.child_frame_id = "cam3d_link";
      tf.transforms.push_back(t);
      tf_pub.publish(tf);
      sensor_msgs::PointCloud2& cloud = clouds[seq % kRendered];
      cloud.header.stamp = stamp;
      cloud.header.seq = static_cast<std::uint32_t>(seq);
      cloud_pub.publish(cloud);
      rate.sleep();
    }
  };
  // The node's counts as its last /diagnostics message (1 Hz) gave them; clears the arrivals.
  auto counts_after_a_diagnostics_message = [&] {
    ros::WallDuration(1.5).sleep();
    std::lock_guard lock(received.mutex);
    const std::pair<double, double> dropped_lost{received.dropped, received.lost};
    received.latencies.clear();
    received.stamps.clear();
    return dropped_lost;
  };

  // Warm-up (not timed, counted apart): a node's first second is slower than the rest (its
  // threads, buffers and caches start cold), and what it loses then is not its steady state.
  const auto [dropped_at_start, lost_at_start] = counts_after_a_diagnostics_message();
  std::vector<ros::Time> warmup_stamps;
  stream(warmup_frames, 0, warmup_stamps);
  const auto [dropped_before, lost_before] = counts_after_a_diagnostics_message();
  state.counters["warmup_dropped"] = dropped_before - dropped_at_start;
  state.counters["warmup_lost"] = lost_before - lost_at_start;

  std::vector<ros::Time> sent_stamps;
  for (auto _ : state) {
    stream(frames, warmup_frames, sent_stamps);
    ros::WallDuration(3.0).sleep();  // the last frames and a diagnostics message
  }
  spinner.stop();
  std::lock_guard lock(received.mutex);
  std::vector<double> l = received.latencies;
  std::sort(l.begin(), l.end());
  auto percentile = [&](double q) {
    return l.empty() ? 0.0 : l[std::min(l.size() - 1, static_cast<std::size_t>(q * l.size()))];
  };
  state.counters["sent"] = frames;
  state.counters["received"] = static_cast<double>(l.size());
  state.counters["dropped"] = received.dropped - dropped_before;
  state.counters["lost"] = received.lost - lost_before;
  state.counters["p50_ms"] = 1e3 * percentile(0.50);
  state.counters["p99_ms"] = 1e3 * percentile(0.99);
  state.counters["max_ms"] = l.empty() ? 0.0 : 1e3 * l.back();
  report_missing_frames(sent_stamps, received.stamps, publisher_queue);
}

BENCHMARK(BM_RosNode_LiveStream)
    ->ArgNames({"frames", "rate_hz", "publisher_queue", "warmup"})
    ->Args({600, 30, 2, 90})
    ->Args({600, 30, 10, 90})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
