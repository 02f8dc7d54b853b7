// Source `ros_topic`: frames from a live ROS 1 camera, each with the camera pose looked up in
// tf at the frame's stamp. Two inputs, as RGB-D drivers publish them:
//   input: cloud   an organised sensor_msgs/PointCloud2 (x y z rgb) on `cloud_topic`;
//   input: images  sensor_msgs/Image depth (16UC1 mm or 32FC1 m) + colour (bgr8 or rgb8,
//                  registered to the depth, same size) + sensor_msgs/CameraInfo, paired by
//                  message_filters' approximate-time policy within `sync_slop`; the points are
//                  the depth back-projected with the CameraInfo's K (stages/io), the pose that
//                  of the depth image's frame.
//
// A cloud becomes a frame when detection is active, it has the layout of
// stages/io/point_cloud2.h (organised, float32 x y z, rgb) and tf gives the pose of its frame in
// `map_frame` at its stamp within `tf_timeout`. Anything else is counted under its reason
// (ros_link.h), logged once, and the cloud is left out: a live stream keeps going.
//
// Bounded queues, so the latency stays bounded: the graph takes a frame when fewer than
// max_in_flight are in it; up to `waiting_frames` converted and posed frames wait here for that,
// and up to `receive_queue` messages wait in the subscriber for the callback. A cloud that finds
// both full is dropped and counted (dropped_busy here, dropped_transport in the subscriber),
// never queued without bound. Deeper queues absorb a driver's bursts at the cost of latency; at
// a steady rate above the graph's own, frames are dropped whatever their depth. The 32 frames
// waiting by default (about a second at 30 Hz) are for the stream's first second, when memory
// is touched for the first time and the graph's threads, which `dirtflow ros` runs nicer than
// the reader, fall behind: the frames wait instead of being lost in the transport, and the queue
// is nearly empty once the graph is warm (benchmarks/results/ros_node).
//
// The camera's messages have a callback queue and a spinner thread of their own. On the node's
// shared multi-threaded spinner, the other threads retry a cloud callback that is still running
// (one subscription's callbacks never run concurrently) in a busy loop: a tenth of the node's
// CPU in its first seconds, when the callbacks are slow (benchmarks/results/ros_node).
//
// next() blocks until a frame is ready; it ends the stream when ROS shuts down (Ctrl-C,
// rosnode kill) or the run is asked to stop.
//
// YAML example:
//   source:
//     plugin: ros_topic
//     params: {cloud_topic: /cam3d/rgb/points, map_frame: map, tf_timeout: 0.1}
#include "ros_topic_source.h"

#include <cv_bridge/cv_bridge.h>
#include <dirtflow/log.h>
#include <dirtflow/param_table.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>
#include <ros/callback_queue.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <spdlog/spdlog.h>
#include <tf2_eigen/tf2_eigen.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string_view>

#include "io/point_cloud2.h"
#include "io/sequence_folder.h"

namespace dirtflow::ros_node {
namespace {

std::string without_leading_slash(const std::string& frame) {
  return !frame.empty() && frame.front() == '/' ? frame.substr(1) : frame;
}

// One received cloud, converted, with its pose: what next() hands to the graph.
struct ReadyFrame {
  double stamp = 0;
  OrganizedCloud cloud;
  Pose world_from_camera = Pose::Identity();
  std::optional<CameraIntrinsics> intrinsics;
};

using ImagePairPolicy =
    message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::Image,
                                                    sensor_msgs::CameraInfo>;

enum class RosInput { kCloud, kImages };
std::optional<RosInput> parse_ros_input(std::string_view name) {
  if (name == "cloud") return RosInput::kCloud;
  if (name == "images") return RosInput::kImages;
  return std::nullopt;
}

struct RosTopicParams {
  RosInput input = RosInput::kCloud;
  std::string cloud_topic = "/cam3d/rgb/points";
  std::string depth_topic = "/cam3d/depth_registered/image_raw";
  std::string colour_topic = "/cam3d/rgb/image_raw";
  std::string camera_info_topic = "/cam3d/rgb/camera_info";
  double sync_slop = 0.02;
  std::string map_frame = "map";
  double tf_timeout = 0.1;
  // At 30 Hz on 2 processing threads (ros_node_benchmark, a driver's queue of 10): 4 messages
  // and 4 frames lost no cloud in 2 runs of 600 after a warm-up, where one each lost 4-5; 32
  // frames, with the graph's threads nicer than the reader, cut the clouds lost in the stream's
  // first 3 s from a median of 19 of 90 to 3 (benchmarks/results/ros_node/README.md).
  std::int64_t receive_queue = 4;    // messages the subscriber holds for the callback
  std::int64_t waiting_frames = 32;  // frames that wait here for the graph
};

const ParamTable<RosTopicParams>& param_table() {
  static const auto table = [] {
    using S = RosTopicParams;
    ParamTable<S> t;
    t.enumeration("input", &S::input, {"cloud", "images"}, parse_ros_input)
        .doc("cloud: one PointCloud2 topic; images: depth + colour + camera info, synchronised");
    t.string("cloud_topic", &S::cloud_topic)
        .doc("organised sensor_msgs/PointCloud2 with x, y, z, rgb");
    t.string("depth_topic", &S::depth_topic)
        .doc("input images: sensor_msgs/Image depth, 16UC1 (mm) or 32FC1 (m)");
    t.string("colour_topic", &S::colour_topic)
        .doc("input images: sensor_msgs/Image colour registered to the depth, bgr8 or rgb8");
    t.string("camera_info_topic", &S::camera_info_topic)
        .doc("input images: sensor_msgs/CameraInfo of the depth image");
    t.real("sync_slop", &S::sync_slop)
        .range(0, 1)
        .unit_of("s")
        .doc("input images: largest stamp difference within one depth/colour/info triple");
    t.string("map_frame", &S::map_frame).doc("fixed frame the camera pose is looked up in");
    t.real("tf_timeout", &S::tf_timeout)
        .range(0, 10)
        .unit_of("s")
        .doc("longest wait for the camera's transform at a cloud's stamp");
    t.integer("receive_queue", &S::receive_queue)
        .range(1, 64)
        .unit_of("messages")
        .doc("messages the subscriber holds while the callback is busy; older ones are dropped");
    t.integer("waiting_frames", &S::waiting_frames)
        .range(1, 64)
        .unit_of("frames")
        .doc(
            "posed frames that wait for the graph when max_in_flight are in it; a frame "
            "that finds them all taken is dropped (dropped_busy)");
    return t;
  }();
  return table;
}

class RosTopicSource : public Source {
 public:
  RosTopicSource(const NodeContext& ctx, std::shared_ptr<RosLink> link)
      : RosTopicSource(ctx, std::move(link), param_table().read(ctx.params)) {}

  RosTopicSource(const NodeContext& ctx, std::shared_ptr<RosLink> link, const RosTopicParams& p)
      : run_(ctx.run),
        link_(std::move(link)),
        cloud_topic_(p.cloud_topic),
        map_frame_(without_leading_slash(p.map_frame)),
        tf_timeout_(p.tf_timeout),
        receive_queue_(static_cast<std::uint32_t>(p.receive_queue)),
        waiting_frames_(static_cast<std::size_t>(p.waiting_frames)),
        camera_node_(link_->node()),
        camera_spinner_(1, &camera_queue_) {
    camera_node_.setCallbackQueue(&camera_queue_);
    camera_spinner_.start();
    if (p.input == RosInput::kImages) {
      ros::NodeHandle& nh = camera_node_;
      const auto hints = ros::TransportHints().tcpNoDelay();
      depth_sub_.subscribe(nh, p.depth_topic, receive_queue_ + 1, hints);
      colour_sub_.subscribe(nh, p.colour_topic, receive_queue_ + 1, hints);
      info_sub_.subscribe(nh, p.camera_info_topic, receive_queue_ + 1, hints);
      sync_ = std::make_unique<message_filters::Synchronizer<ImagePairPolicy>>(
          ImagePairPolicy(5), depth_sub_, colour_sub_, info_sub_);
      sync_->setMaxIntervalDuration(ros::Duration(p.sync_slop));
      sync_->registerCallback(&RosTopicSource::on_images, this);
      link_->log().info("source: depth {} + colour {} + camera info {}, poses in '{}' from tf",
                        depth_sub_.getTopic(), colour_sub_.getTopic(), info_sub_.getTopic(),
                        map_frame_);
      return;
    }
    subscriber_ = camera_node_.subscribe(cloud_topic_, receive_queue_, &RosTopicSource::on_cloud,
                                         this, ros::TransportHints().tcpNoDelay());
    link_->log().info("source: subscribed to {} (sensor_msgs/PointCloud2), poses in '{}' from tf",
                      subscriber_.getTopic(), map_frame_);
  }

  ~RosTopicSource() override {
    subscriber_.shutdown();
    depth_sub_.unsubscribe();
    colour_sub_.unsubscribe();
    info_sub_.unsubscribe();
    camera_spinner_.stop();  // waits for a callback that is running
  }

  bool next(Frame& frame) override {
    std::unique_lock lock(mutex_);
    // Polls for the end of the stream: ROS shutdown does not notify this condition.
    while (ready_.empty()) {
      if (!ros::ok() || run_.stop_requested.load()) return false;
      ready_changed_.wait_for(lock, std::chrono::milliseconds(100));
    }
    ReadyFrame ready = std::move(ready_.front());
    ready_.pop_front();
    lock.unlock();
    frame.timestamp = ready.stamp;
    frame.cloud = std::move(ready.cloud);
    frame.world_from_camera = ready.world_from_camera;
    frame.intrinsics = ready.intrinsics;
    return true;
  }

 private:
  // Counts the messages between the last one and this one that never reached the callback.
  // A sequence that restarts or stands still (a replayed or re-stamped recording) counts none.
  void count_sequence_gap(std::uint32_t seq) {
    if (last_seq_ && seq > *last_seq_ + 1) link_->count(kDroppedTransport, seq - *last_seq_ - 1);
    last_seq_ = seq;
  }

  void on_cloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
    link_->count(kCloudsReceived);
    count_sequence_gap(msg->header.seq);
    if (!link_->active.load()) return link_->count(kIgnoredInactive);
    // Checked before the conversion and the tf wait: a busy graph costs nothing more.
    if (waiting_full()) return link_->count(kDroppedBusy);
    const std::string where = "cloud on " + subscriber_.getTopic() + " at stamp " +
                              std::to_string(msg->header.stamp.toSec());
    ReadyFrame ready;
    const stages::CloudConversion conversion = stages::organized_cloud_from_msg(*msg, ready.cloud);
    if (!conversion.ok()) {
      const bool unorganised = conversion.problem == stages::CloudProblem::kUnorganised;
      return link_->problem(unorganised ? kRejectedUnorganised : kRejectedLayout,
                            where + ": " + conversion.reason);
    }
    offer(msg->header, where, std::move(ready));
  }

  void on_images(const sensor_msgs::ImageConstPtr& depth, const sensor_msgs::ImageConstPtr& colour,
                 const sensor_msgs::CameraInfoConstPtr& info) {
    link_->count(kCloudsReceived);
    count_sequence_gap(depth->header.seq);
    if (!link_->active.load()) return link_->count(kIgnoredInactive);
    if (waiting_full()) return link_->count(kDroppedBusy);
    const std::string where = "images on " + depth_sub_.getTopic() + " + " +
                              colour_sub_.getTopic() + " at stamp " +
                              std::to_string(depth->header.stamp.toSec());
    auto reject = [&](const std::string& why) {
      link_->problem(kRejectedImages, where + ": " + why);
    };
    if (depth->width != colour->width || depth->height != colour->height)
      return reject("depth is " + std::to_string(depth->width) + "x" +
                    std::to_string(depth->height) + ", colour " + std::to_string(colour->width) +
                    "x" + std::to_string(colour->height) + ": not registered");
    if (info->width != depth->width || info->height != depth->height || !(info->K[0] > 0) ||
        !(info->K[4] > 0))
      return reject("camera info does not describe the depth image (size or focal length)");
    if (depth->height <= 1) return reject("depth image has a single row");
    namespace enc = sensor_msgs::image_encodings;
    ReadyFrame ready;
    CameraIntrinsics k;
    k.width = static_cast<int>(info->width);
    k.height = static_cast<int>(info->height);
    k.fx = info->K[0];
    k.fy = info->K[4];
    k.cx = info->K[2];
    k.cy = info->K[5];
    try {
      cv::Mat depth_mm;
      if (depth->encoding == enc::TYPE_16UC1) {
        depth_mm = cv_bridge::toCvShare(depth)->image;
      } else if (depth->encoding == enc::TYPE_32FC1) {
        cv::Mat metres = cv_bridge::toCvShare(depth)->image.clone();
        cv::patchNaNs(metres, 0.0);
        metres.convertTo(depth_mm, CV_16U, 1000.0);  // the driver's 16UC1 unit
      } else {
        return reject("depth encoding '" + depth->encoding +
                      "' is neither 16UC1 (mm) nor 32FC1 (m)");
      }
      if (colour->encoding != enc::BGR8 && colour->encoding != enc::RGB8)
        return reject("colour encoding '" + colour->encoding + "' is neither bgr8 nor rgb8");
      ready.cloud.colour = cv_bridge::toCvCopy(colour, enc::BGR8)->image;
      stages::backproject_depth(depth_mm, k, 1000.0, ready.cloud.points);
    } catch (const std::exception& e) {
      return reject(e.what());
    }
    ready.intrinsics = k;
    offer(depth->header, where, std::move(ready));
  }

  bool waiting_full() {
    std::lock_guard lock(mutex_);
    return ready_.size() >= waiting_frames_;
  }

  // Looks up the pose of `header`'s frame and hands the frame to next(), or counts why not.
  void offer(const std_msgs::Header& header, const std::string& where, ReadyFrame ready) {
    const std::string camera_frame = without_leading_slash(header.frame_id);
    if (camera_frame.empty())
      return link_->problem(kRejectedNoTf,
                            where + ": header.frame_id is empty, no pose to look up");
    try {
      const geometry_msgs::TransformStamped t = link_->tf().lookupTransform(
          map_frame_, camera_frame, header.stamp, ros::Duration(tf_timeout_));
      ready.world_from_camera = tf2::transformToEigen(t);
    } catch (const tf2::TransformException& e) {
      return link_->problem(kRejectedNoTf, where + ": no pose of '" + camera_frame + "' in '" +
                                               map_frame_ + "' within " +
                                               std::to_string(tf_timeout_) + " s: " + e.what());
    }
    ready.stamp = header.stamp.toSec();
    {
      std::lock_guard lock(mutex_);
      if (ready_.size() >= waiting_frames_) return link_->count(kDroppedBusy);
      ready_.push_back(std::move(ready));
    }
    link_->count(kFramesQueued);
    ready_changed_.notify_one();
  }

  RunContext& run_;
  std::shared_ptr<RosLink> link_;
  std::string cloud_topic_;
  std::string map_frame_;
  double tf_timeout_;
  std::uint32_t receive_queue_;      // messages the subscriber holds for the callback
  std::size_t waiting_frames_;       // frames that wait here for the graph
  ros::CallbackQueue camera_queue_;  // the camera's messages only, for camera_spinner_
  ros::NodeHandle camera_node_;      // the link's node handle, with camera_queue_
  ros::AsyncSpinner camera_spinner_;
  ros::Subscriber subscriber_;
  message_filters::Subscriber<sensor_msgs::Image> depth_sub_, colour_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::Synchronizer<ImagePairPolicy>> sync_;
  std::mutex mutex_;
  std::condition_variable ready_changed_;
  std::deque<ReadyFrame> ready_;           // at most waiting_frames_, oldest first
  std::optional<std::uint32_t> last_seq_;  // callbacks of one subscription run one at a time
};

// A plain `dirtflow run` of a graph with this source: the process is a ROS node of its own.
std::shared_ptr<RosLink> own_link() {
  if (!ros::isInitialized()) {
    int argc = 0;
    ros::init(argc, nullptr, "dirtflow", ros::init_options::NoSigintHandler);
  }
  static ros::AsyncSpinner spinner(2);
  spinner.start();
  return std::make_shared<RosLink>(node_logger("ros_topic"));
}

}  // namespace

PluginSpec ros_topic_source_spec() {
  PluginSpec spec;
  spec.name = "ros_topic";
  spec.kind = PluginKind::kSource;
  spec.description =
      "Live frames from a ROS 1 camera (a PointCloud2 topic, or depth + colour + CameraInfo "
      "images), "
      "posed from tf at each frame's stamp.";
  spec.params = param_table().schema();
  spec.example =
      "source:\n"
      "  plugin: ros_topic\n"
      "  params: {cloud_topic: /cam3d/rgb/points, map_frame: map, tf_timeout: 0.1}\n";
  spec.create_source = [](const NodeContext& ctx) -> std::unique_ptr<Source> {
    std::shared_ptr<RosLink> link;
    if (const auto* shared = ctx.run.scene.find(kRosLink); shared && *shared) link = *shared;
    if (!link) link = own_link();
    return std::make_unique<RosTopicSource>(ctx, std::move(link));
  };
  return spec;
}

}  // namespace dirtflow::ros_node
