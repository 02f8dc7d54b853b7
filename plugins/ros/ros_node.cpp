// `dirtflow ros [GRAPH]`: runs a graph live on a robot as a ROS 1 node (README "Running on a
// robot (ROS 1)"). The graph's source is replaced by `ros_topic`; the frames go through the
// same pipelined graph as a recording, and the node publishes what the graph finds:
//
//   ~dirt_map      nav_msgs/OccupancyGrid, latched, every 1 / ~map_rate s while it changes:
//                  degree of dirtiness per cell in percent, -1 unknown (ros_messages.h)
//   ~detections    visualization_msgs/MarkerArray per mapped frame, in the map frame,
//                  stamped with the cloud's stamp
//   ~birdseye      sensor_msgs/Image bgr8, the bird's-eye view (with ~publish_birdseye)
//   /diagnostics   diagnostic_msgs/DiagnosticArray, 1 Hz: frames, drops, every rejection
//                  counted by reason, latency from cloud stamp to published detections
//
// Services (the planner's view of the node):
//   ~activate_dirt_detection, ~deactivate_dirt_detection  std_srvs/Trigger
//   ~reset_dirt_map                                       std_srvs/Trigger
//   ~get_dirt_map                                         nav_msgs/GetMap
//   ~validate_cleaning_result                             dirtflow_msgs/ValidateCleaningResult
//
// The dirt map published is the graph's own dirt_map node's (slots::LiveDirtMap), so it has
// exactly the cells `dirtflow run` makes of the same frames. When ROS shuts down the graph
// drains and its sinks write their files into ~out, as at the end of `dirtflow run`.
#include "ros_node.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <dirtflow/graph.h>
#include <dirtflow/graph_edit.h>
#include <dirtflow/log.h>
#include <dirtflow/plugin_loader.h>
#include <dirtflow/runner.h>
#include <dirtflow_msgs/ValidateCleaningResult.h>
#include <nav_msgs/GetMap.h>
#include <sensor_msgs/Image.h>
#include <spdlog/spdlog.h>
#include <std_srvs/Trigger.h>
#include <yaml-cpp/yaml.h>

#ifdef DIRTFLOW_SCALABLE_MALLOC
#include <oneapi/tbb/scalable_allocator.h>
#endif

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <thread>

#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include "common/slots.h"
#include "ros_link.h"
#include "ros_messages.h"
#include "segmentation/ground_segmentation.h"
#include "warp/birdseye_warp.h"

namespace dirtflow::ros_node {
namespace {

namespace fs = std::filesystem;

extern "C" void request_ros_shutdown(int) { ros::requestShutdown(); }

// Stamps older than this (s) are of a replayed recording and left out of the latency.
constexpr double kLiveStampAge = 60.0;

// The source every graph runs with under ROS.
constexpr const char* kRosSource = "ros_topic";

template <class T>
T private_param(const ros::NodeHandle& nh, const std::string& name, T fallback) {
  T value = fallback;
  nh.param(name, value, fallback);
  return value;
}

// The grid the dirt map is kept in when it must line up with the robot's map.
struct GridAlignment {
  double origin_x = 0, origin_y = 0, resolution = 0;
  int cols = 0, rows = 0;
  std::string from;  // "/map", "parameters"
};

// A map_server map (YAML + PGM) whose occupied cells are never reported.
struct ExclusionMask {
  cv::Mat occupied;  // CV_8U, nonzero = excluded, row 0 = top of the image (highest y)
  double resolution = 0, origin_x = 0, origin_y = 0;

  // Cells of `grid` whose centre lies on an occupied pixel (CV_8U of the grid's size).
  cv::Mat cells_of(const stages::GridSpec& grid) const {
    cv::Mat cells(grid.rows, grid.cols, CV_8U, cv::Scalar(0));
    for (int row = 0; row < grid.rows; ++row)
      for (int col = 0; col < grid.cols; ++col) {
        const Eigen::Vector2d c = grid.centre_of(col, row);
        const int u = static_cast<int>(std::floor((c.x() - origin_x) / resolution));
        const int v =
            occupied.rows - 1 - static_cast<int>(std::floor((c.y() - origin_y) / resolution));
        if (u >= 0 && v >= 0 && u < occupied.cols && v < occupied.rows &&
            occupied.at<std::uint8_t>(v, u))
          cells.at<std::uint8_t>(row, col) = 255;
      }
    return cells;
  }
};

ExclusionMask load_exclusion_mask(const fs::path& yaml_file) {
  const std::string where = "~exclusion_mask '" + yaml_file.string() + "'";
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(yaml_file.string());
  } catch (const std::exception& e) {
    throw std::runtime_error(where + ": cannot read the map_server YAML: " + e.what());
  }
  const YAML::Node& cdoc = doc;
  for (const char* key : {"image", "resolution", "origin"})
    if (!cdoc[key].IsDefined()) throw std::runtime_error(where + ": no '" + key + "' key");
  ExclusionMask mask;
  mask.resolution = cdoc["resolution"].as<double>();
  const auto origin = cdoc["origin"].as<std::vector<double>>();
  if (origin.size() < 2 || !(mask.resolution > 0))
    throw std::runtime_error(where + ": needs origin [x, y, yaw] and a positive resolution");
  if (origin.size() > 2 && std::abs(origin[2]) > 1e-9)
    throw std::runtime_error(where + ": a rotated map (yaw " + std::to_string(origin[2]) +
                             ") is not supported");
  mask.origin_x = origin[0];
  mask.origin_y = origin[1];
  const double occupied_thresh =
      cdoc["occupied_thresh"].IsDefined() ? cdoc["occupied_thresh"].as<double>() : 0.65;
  const bool negate = cdoc["negate"].IsDefined() && cdoc["negate"].as<int>() != 0;
  fs::path image = cdoc["image"].as<std::string>();
  if (image.is_relative()) image = yaml_file.parent_path() / image;
  const cv::Mat grey = cv::imread(image.string(), cv::IMREAD_GRAYSCALE);
  if (grey.empty())
    throw std::runtime_error(where + ": cannot read its image '" + image.string() + "'");
  // map_server: occupancy p = (255 - v) / 255 (v / 255 when negated); occupied above the threshold.
  mask.occupied = cv::Mat(grey.size(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < grey.rows; ++v)
    for (int u = 0; u < grey.cols; ++u) {
      const double value = grey.at<std::uint8_t>(v, u);
      const double p = negate ? value / 255.0 : (255.0 - value) / 255.0;
      if (p > occupied_thresh) mask.occupied.at<std::uint8_t>(v, u) = 255;
    }
  return mask;
}

// What one validate_cleaning_result call observes: a fresh map with the dirt map's rules.
struct Validation {
  std::unique_ptr<stages::DirtMap> map;
  bool reference_rule = false;
  std::uint32_t frames_wanted = 0;
  std::uint32_t frames_seen = 0;
};

class RosNode {
 public:
  RosNode(CommandContext& ctx) : ctx_(ctx), log_(node_logger("ros")) {}

  int run();

 private:
  GraphConfig load_graph();
  std::optional<GridAlignment> grid_alignment();
  void advertise();
  void on_frame(const Frame& frame);
  void publish_map(bool force);
  void publish_diagnostics();
  std::shared_ptr<stages::DirtMap> live_map() const;

  bool activate(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool deactivate(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool get_map(nav_msgs::GetMap::Request&, nav_msgs::GetMap::Response& res);
  bool validate(dirtflow_msgs::ValidateCleaningResult::Request& req,
                dirtflow_msgs::ValidateCleaningResult::Response& res);

  CommandContext& ctx_;
  std::shared_ptr<spdlog::logger> log_;
  std::shared_ptr<RosLink> link_;
  std::shared_ptr<slots::LiveDirtMap> live_ = std::make_shared<slots::LiveDirtMap>();
  std::string graph_file_;
  std::vector<std::string> sets_;
  std::string map_frame_ = "map";
  bool publish_birdseye_ = false;
  std::optional<ExclusionMask> exclusion_;
  cv::Mat excluded_cells_;  // for excluded_grid_, under live_->mutex
  stages::GridSpec excluded_grid_;

  ros::Publisher map_pub_, markers_pub_, birdseye_pub_, diagnostics_pub_;
  std::vector<ros::ServiceServer> services_;
  ros::Timer map_timer_, diagnostics_timer_;

  std::atomic<std::uint64_t> frames_done_{0}, frames_mapped_{0}, frames_skipped_{0},
      frames_failed_{0};
  std::atomic<std::uint64_t> map_version_{0};  // frames mapped + resets: the map changed
  static constexpr std::uint64_t kNeverPublished = ~std::uint64_t{0};
  std::uint64_t published_version_ = kNeverPublished;  // under live_->mutex
  LatencyRecorder latency_;                            // cloud stamp -> detections published (s)

  std::mutex validation_mutex_;
  std::condition_variable validation_progress_;
  std::optional<Validation> validation_;
};

// The graph file with the node's `set` overrides, its source replaced by ros_topic with the
// node's private parameters, and every dirt_map in the robot map's cells: one GraphEdit, so the
// graph the node runs is validated as a graph file is (ros_topic's own check included) and a
// refused private parameter is a ConfigError that names it.
GraphConfig RosNode::load_graph() {
  std::vector<ParamOverride> overrides;
  for (const auto& s : sets_) overrides.push_back(parse_override(s));
  // `source.*` overrides are for ros_topic, not for the file's own source.
  GraphEdit edit(load_graph_file(graph_file_, ctx_.loader, without_source_overrides(overrides)),
                 ctx_.loader.registry());
  edit.use_source(kRosSource, {graph_file_, 0, 0});
  const PluginSpec* source = edit.graph().source.spec;
  if (!source || source->name != kRosSource) return edit.finish();  // throws: not registered

  // ros_topic's parameters as private parameters of the same names; one not given keeps the
  // graph's value (ros_topic's default unless the graph file's source is ros_topic).
  ros::NodeHandle& pnh = link_->private_node();
  for (const ParamSpec& spec : source->params) {
    if (spec.name == "map_frame" || !pnh.hasParam(spec.name)) continue;
    const SourceLocation where{"~" + spec.name, 0, 0};
    switch (spec.type) {
      case ParamType::kString:
      case ParamType::kEnum:
        edit.set_value(kSourceNodeName, spec.name, private_param<std::string>(pnh, spec.name, ""),
                       where);
        break;
      case ParamType::kDouble:
        edit.set_value(kSourceNodeName, spec.name, private_param(pnh, spec.name, 0.0), where);
        break;
      case ParamType::kInt:
        edit.set_value(kSourceNodeName, spec.name, std::int64_t{private_param(pnh, spec.name, 0)},
                       where);
        break;
      case ParamType::kBool:
        edit.set_value(kSourceNodeName, spec.name, private_param(pnh, spec.name, false), where);
        break;
      default:
        throw ConfigError({{where, "a list parameter cannot be given as a private parameter"}});
    }
  }
  // The node's map frame is the source's: poses are looked up in the frame the map is kept in.
  edit.set_value(kSourceNodeName, "map_frame", map_frame_, SourceLocation{"~map_frame", 0, 0});
  for (const ParamOverride& o : overrides)
    if (o.node == kSourceNodeName) edit.apply(o);

  if (const auto grid = grid_alignment()) {
    const SourceLocation where{"grid of " + grid->from, 0, 0};
    for (const std::string& name : edit.nodes_of_plugin("dirt_map")) {
      edit.set_value(name, "grid_origin", std::vector<double>{grid->origin_x, grid->origin_y},
                     where);
      edit.set_value(name, "grid_size", std::vector<std::int64_t>{grid->cols, grid->rows}, where);
      edit.set_value(name, "cell", grid->resolution, where);
      edit.set_value(name, "grow_to_fit", false, where);
      log_->info("node '{}': grid of {}: {} x {} cells of {} m at ({}, {})", name, grid->from,
                 grid->cols, grid->rows, grid->resolution, grid->origin_x, grid->origin_y);
    }
  }
  return edit.finish();
}

std::optional<GridAlignment> RosNode::grid_alignment() {
  ros::NodeHandle& pnh = link_->private_node();
  const std::string map_topic = private_param<std::string>(pnh, "map_topic", "");
  GridAlignment g;
  if (!map_topic.empty()) {
    const double wait = private_param(pnh, "map_wait", 10.0);
    const auto map = ros::topic::waitForMessage<nav_msgs::OccupancyGrid>(map_topic, link_->node(),
                                                                         ros::Duration(wait));
    if (!map)
      throw std::runtime_error("~map_topic '" + map_topic + "': no nav_msgs/OccupancyGrid within " +
                               std::to_string(wait) + " s (~map_wait)");
    const auto& q = map->info.origin.orientation;
    if (std::abs(q.x) > 1e-6 || std::abs(q.y) > 1e-6 || std::abs(q.z) > 1e-6)
      throw std::runtime_error("~map_topic '" + map_topic +
                               "': the map's origin is rotated; not supported");
    g = {map->info.origin.position.x, map->info.origin.position.y, map->info.resolution,
         int(map->info.width),        int(map->info.height),       map_topic};
  } else if (pnh.hasParam("grid_resolution")) {
    std::vector<double> origin;
    std::vector<int> size;
    pnh.getParam("grid_origin", origin);
    pnh.getParam("grid_size", size);
    g.resolution = private_param(pnh, "grid_resolution", 0.05);
    if (origin.size() != 2 || size.size() != 2 || size[0] <= 0 || size[1] <= 0 ||
        !(g.resolution > 0))
      throw std::runtime_error(
          "~grid_resolution is set: ~grid_origin must be [x, y], ~grid_size [cols, rows] > 0 "
          "and the resolution > 0");
    g = {origin[0], origin[1], g.resolution, size[0], size[1], "parameters"};
  } else {
    return std::nullopt;
  }
  if (g.cols <= 0 || g.rows <= 0 || !(g.resolution > 0))
    throw std::runtime_error("grid of " + g.from + ": empty or without a resolution");
  return g;
}

void RosNode::advertise() {
  ros::NodeHandle& pnh = link_->private_node();
  map_pub_ = pnh.advertise<nav_msgs::OccupancyGrid>("dirt_map", 1, /*latch=*/true);
  markers_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("detections", 10);
  if (publish_birdseye_) birdseye_pub_ = pnh.advertise<sensor_msgs::Image>("birdseye", 2);
  diagnostics_pub_ = link_->node().advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  services_.push_back(pnh.advertiseService("activate_dirt_detection", &RosNode::activate, this));
  services_.push_back(
      pnh.advertiseService("deactivate_dirt_detection", &RosNode::deactivate, this));
  services_.push_back(pnh.advertiseService("reset_dirt_map", &RosNode::reset, this));
  services_.push_back(pnh.advertiseService("get_dirt_map", &RosNode::get_map, this));
  services_.push_back(pnh.advertiseService("validate_cleaning_result", &RosNode::validate, this));
  const double map_rate = private_param(pnh, "map_rate", 1.0);
  if (!(map_rate > 0))
    throw std::runtime_error("~map_rate must be > 0 Hz, got " + std::to_string(map_rate));
  map_timer_ = pnh.createTimer(ros::Duration(1.0 / map_rate),
                               [this](const ros::TimerEvent&) { publish_map(false); });
  diagnostics_timer_ = pnh.createTimer(ros::Duration(1.0),
                                       [this](const ros::TimerEvent&) { publish_diagnostics(); });
}

std::shared_ptr<stages::DirtMap> RosNode::live_map() const {
  std::lock_guard lock(live_->mutex);
  return live_->map;
}

void RosNode::on_frame(const Frame& frame) {
  ++frames_done_;
  if (frame.status() == FrameStatus::kSkipped) ++frames_skipped_;
  if (frame.status() == FrameStatus::kFailed) ++frames_failed_;
  if (!frame.ok()) return;
  const ros::Time stamp(frame.timestamp);
  if (const auto* detections = frame.find(slots::kDetections)) {
    markers_pub_.publish(detection_markers(*detections, map_frame_, stamp));
    // A replayed recording keeps its old stamps: only live ones say how late the node is.
    const double latency = (ros::Time::now() - stamp).toSec();
    if (latency >= 0 && latency < kLiveStampAge) latency_.add(latency);
  }
  ++frames_mapped_;
  ++map_version_;
  const auto* view = frame.find(slots::kBirdseye);
  if (view && birdseye_pub_ && birdseye_pub_.getNumSubscribers() > 0) {
    sensor_msgs::Image image;
    image.header.stamp = stamp;
    image.header.frame_id = map_frame_;
    image.height = static_cast<std::uint32_t>(view->image.rows);
    image.width = static_cast<std::uint32_t>(view->image.cols);
    image.encoding = "bgr8";
    image.step = static_cast<std::uint32_t>(view->image.cols * 3);
    for (int row = 0; row < view->image.rows; ++row)
      image.data.insert(image.data.end(), view->image.ptr<std::uint8_t>(row),
                        view->image.ptr<std::uint8_t>(row) + image.step);
    birdseye_pub_.publish(image);
  }
  // Frames for a running validation (on_frame is called serially).
  std::lock_guard lock(validation_mutex_);
  if (!validation_ || !view || validation_->frames_seen >= validation_->frames_wanted) return;
  const auto* detections = frame.find(slots::kDetections);
  if (!detections) return;
  stages::DirtMapUpdate update;
  if (validation_->reference_rule) {
    const auto* floor = frame.find(slots::kFloor);
    if (!floor) return;
    update = validation_->map->add_frame(*detections, view->mapping, view->valid_mask,
                                         frame.cloud.points, floor->floor_mask);
  } else {
    update = validation_->map->add_frame(*detections, view->mapping, view->valid_mask);
  }
  if (update.ok) ++validation_->frames_seen;
  validation_progress_.notify_all();
}

void RosNode::publish_map(bool force) {
  std::lock_guard lock(live_->mutex);
  const std::uint64_t version = map_version_.load();
  if ((!force && version == published_version_) || !live_->map) return;
  if (published_version_ == kNeverPublished) {
    // For planners that threshold the grid: the smallest value of a dirty cell.
    link_->private_node().setParam("dirty_level", dirty_level(live_->map->params()));
  }
  if (exclusion_ && !(excluded_grid_ == live_->map->grid())) {
    excluded_grid_ = live_->map->grid();
    excluded_cells_ = exclusion_->cells_of(excluded_grid_);
  }
  map_pub_.publish(occupancy_grid(*live_->map, excluded_cells_, map_frame_, ros::Time::now()));
  published_version_ = version;
}

void RosNode::publish_diagnostics() {
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  diagnostic_msgs::DiagnosticStatus status;
  status.name = ros::this_node::getName() + ": dirt detection";
  status.hardware_id = "dirtflow";
  auto add = [&](const std::string& key, const std::string& value) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = value;
    status.values.push_back(kv);
  };
  const bool active = link_->active.load();
  add("active", active ? "true" : "false");
  add("frames_done", std::to_string(frames_done_.load()));
  add("frames_mapped", std::to_string(frames_mapped_.load()));
  add("frames_skipped", std::to_string(frames_skipped_.load()));
  add("frames_failed", std::to_string(frames_failed_.load()));
  const auto counters = link_->counters();
  for (const char* key :
       {kCloudsReceived, kFramesQueued, kDroppedBusy, kDroppedTransport, kIgnoredInactive,
        kRejectedNoTf, kRejectedLayout, kRejectedUnorganised, kRejectedImages}) {
    const auto it = counters.find(key);
    add(key, std::to_string(it == counters.end() ? 0 : it->second));
  }
  const LatencySummary latency = latency_.summary();
  add("latency_p50_s", std::to_string(latency.p50));
  add("latency_p99_s", std::to_string(latency.p99));
  const auto reasons = link_->last_reasons();
  for (const auto& [counter, reason] : reasons) add("last_reason_" + counter, reason);
  status.level = reasons.empty() && active ? diagnostic_msgs::DiagnosticStatus::OK
                                           : diagnostic_msgs::DiagnosticStatus::WARN;
  status.message = !active           ? "detection deactivated"
                   : reasons.empty() ? "mapping"
                                     : "mapping; some input rejected (see last_reason_*)";
  array.status.push_back(status);
  diagnostics_pub_.publish(array);
}

bool RosNode::activate(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const bool was = link_->active.exchange(true);
  res.success = true;
  res.message = was ? "dirt detection was already active" : "dirt detection activated";
  log_->info("{}", res.message);
  return true;
}

bool RosNode::deactivate(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const bool was = link_->active.exchange(false);
  res.success = true;
  res.message = was ? "dirt detection deactivated" : "dirt detection was already inactive";
  log_->info("{}", res.message);
  return true;
}

bool RosNode::reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  {
    std::lock_guard lock(live_->mutex);
    if (!live_->map) {
      res.success = false;
      res.message = "the graph has no dirt_map node: nothing to reset";
      return true;
    }
    const int frames = live_->map->frames();
    live_->map->reset();
    res.message = "dirt map cleared (" + std::to_string(frames) + " frames forgotten)";
  }
  ++map_version_;
  publish_map(true);
  res.success = true;
  log_->info("{}", res.message);
  return true;
}

bool RosNode::get_map(nav_msgs::GetMap::Request&, nav_msgs::GetMap::Response& res) {
  std::lock_guard lock(live_->mutex);
  if (!live_->map) return false;  // the caller sees "service call failed"; logged at start
  if (exclusion_ && !(excluded_grid_ == live_->map->grid())) {
    excluded_grid_ = live_->map->grid();
    excluded_cells_ = exclusion_->cells_of(excluded_grid_);
  }
  res.map = occupancy_grid(*live_->map, excluded_cells_, map_frame_, ros::Time::now());
  return true;
}

bool RosNode::validate(dirtflow_msgs::ValidateCleaningResult::Request& req,
                       dirtflow_msgs::ValidateCleaningResult::Response& res) {
  auto refuse = [&](const std::string& why) {
    res.success = false;
    res.message = "validate_cleaning_result: " + why;
    log_->warn("{}", res.message);
    return true;
  };
  if (req.positions.empty()) return refuse("the list of positions is empty");
  if (req.frames == 0) return refuse("frames must be at least 1");
  if (!(req.timeout >= 0) || !std::isfinite(req.timeout)) return refuse("timeout must be >= 0 s");
  for (const auto& p : req.positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return refuse("a position is not finite");
  const std::shared_ptr<stages::DirtMap> live = live_map();
  if (!live) return refuse("the graph has no dirt_map node");
  if (!link_->active.load()) return refuse("dirt detection is deactivated: no frames to observe");

  stages::DirtMapParams params;
  {
    std::lock_guard lock(live_->mutex);
    params = live->params();
    if (!live->grid().empty()) params.grid = live->grid();  // the same cells as the dirt map
  }
  {
    std::lock_guard lock(validation_mutex_);
    if (validation_) return refuse("another validation is running");
    Validation v;
    v.map = std::make_unique<stages::DirtMap>(params);
    v.reference_rule = params.observations == stages::ObservationRule::floor_inliers;
    v.frames_wanted = req.frames;
    validation_ = std::move(v);
  }
  const double timeout = req.timeout > 0 ? req.timeout : 2.0 * req.frames;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  std::unique_lock lock(validation_mutex_);
  while (validation_->frames_seen < validation_->frames_wanted && ros::ok() &&
         std::chrono::steady_clock::now() < deadline)
    validation_progress_.wait_for(lock, std::chrono::milliseconds(100));
  Validation v = std::move(*validation_);
  validation_.reset();
  lock.unlock();

  res.frames_observed = v.frames_seen;
  if (v.frames_seen < v.frames_wanted)
    return refuse("only " + std::to_string(v.frames_seen) + " of " +
                  std::to_string(v.frames_wanted) + " frames were mapped within " +
                  std::to_string(timeout) + " s");
  const stages::GridSpec& grid = v.map->grid();
  const cv::Mat decided = v.map->decided_observations();
  const cv::Mat dirty = v.map->dirty();
  const cv::Mat excluded = exclusion_ ? exclusion_->cells_of(grid) : cv::Mat();
  for (const auto& p : req.positions) {
    const auto cell = grid.cell_of({p.x, p.y});
    if (!cell || (!excluded.empty() && excluded.at<std::uint8_t>(cell->y(), cell->x())) ||
        decided.at<std::int32_t>(cell->y(), cell->x()) == 0)
      res.not_observed.push_back(p);
    else if (dirty.at<std::uint8_t>(cell->y(), cell->x()))
      res.dirty.push_back(p);
    else
      res.clean.push_back(p);
  }
  res.success = true;
  res.message = std::to_string(res.dirty.size()) + " dirty, " + std::to_string(res.clean.size()) +
                " clean, " + std::to_string(res.not_observed.size()) + " not observed in " +
                std::to_string(v.frames_seen) + " frames";
  log_->info("validate_cleaning_result: {}", res.message);
  return true;
}

// Every cloud from the camera arrives in fresh memory: roscpp reads each message into a new
// buffer, and the PointCloud2 and the frame made from it are new too, megabytes each, 30 times
// a second. The scalable allocator keeps a freed large block for reuse only for a while, then
// gives it back to the system, and the next block of that size is faulted in again page by page
// (12-15 us a page on the development VM: up to 2 s of CPU in a 23 s run at 30 Hz). Blocks of
// `kKeepFreedBlocksFrom` and more are kept instead, given back only by the allocator's hard
// clean-up when memory runs short: the node's faults halve and its p99 latency falls to a
// quarter (benchmarks/results/ros_node), and with a camera of one resolution its peak memory
// stays the same. TBB_MALLOC_SET_HUGE_SIZE_THRESHOLD, where set, decides instead.
void keep_freed_large_blocks() {
#ifdef DIRTFLOW_SCALABLE_MALLOC
  constexpr std::size_t kKeepFreedBlocksFrom = std::size_t{1} << 20;
  if (std::getenv("TBB_MALLOC_SET_HUGE_SIZE_THRESHOLD")) return;
  scalable_allocation_mode(TBBMALLOC_SET_HUGE_SIZE_THRESHOLD, kKeepFreedBlocksFrom);
#endif
}

// A page the process touches for the first time costs a fault (12-15 us on the development VM);
// a page mapped with its memory filled in at once costs about 1 us. So the node locks its memory,
// now and from then on (mlockall MCL_CURRENT | MCL_FUTURE; ~lock_memory, default true): every
// mapping is filled in when it is made, so the first seconds of the stream, whose clouds and
// frames all land in new memory, do not fault page by page, and nothing the node holds is ever
// paged out (the usual practice for a real-time process). Measured: without it a few of the
// stream's first clouds were lost in some runs at 30 Hz, with it none; the start-up's latency
// tail about halves and the peak resident memory about doubles (benchmarks/results/ros_node).
// Locking needs an unlimited RLIMIT_MEMLOCK or root (CAP_IPC_LOCK): under a finite limit later
// allocations would fail once the node outgrew it, so the node then does not lock and says why.
void lock_memory(spdlog::logger& log) {
  rlimit limit{};
  const bool may_lock =
      geteuid() == 0 || (getrlimit(RLIMIT_MEMLOCK, &limit) == 0 && limit.rlim_cur == RLIM_INFINITY);
  if (!may_lock) {
    log.warn(
        "~lock_memory: not locked: RLIMIT_MEMLOCK is finite ({} bytes) and the node is not root "
        "(`ulimit -l unlimited` or CAP_IPC_LOCK allows it); the stream's first clouds may be "
        "lost while new memory is faulted in",
        limit.rlim_cur);
    return;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    log.warn("~lock_memory: mlockall failed: {}", std::strerror(errno));
    return;
  }
  log.info("memory locked (mlockall): new memory is filled in when it is mapped");
}

int RosNode::run() {
  keep_freed_large_blocks();
  CLI::App app{"Runs a graph live as a ROS 1 node (ROS remappings and _param:=value work too)",
               "dirtflow ros"};
  std::string out = "out/ros";
  int threads = 0;
  app.add_option("graph", graph_file_, "graph YAML (or the private parameter ~graph)");
  app.add_option("--set", sets_, "node.param=value (added to ~set)");
  app.add_option("--threads", threads, "processing threads (~threads; default: the graph's)");
  app.add_option("--out", out, "folder for the files the graph's sinks write at shutdown (~out)");

  // ros::init takes its own arguments (name:=value remappings, __name, _param) out of argv.
  std::vector<std::string> storage{ctx_.program + " ros"};
  storage.insert(storage.end(), ctx_.args.begin(), ctx_.args.end());
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  int argc = static_cast<int>(argv.size());
  ros::init(argc, argv.data(), "dirtflow", ros::init_options::NoSigintHandler);
  try {
    app.parse(argc, argv.data());
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  // Ctrl-C and `kill`: stop taking clouds, finish the frames in flight, write the outputs.
  std::signal(SIGINT, request_ros_shutdown);
  std::signal(SIGTERM, request_ros_shutdown);

  if (!ros::master::check()) {
    log_->error("no ROS master at {} (start roscore, or set ROS_MASTER_URI)",
                ros::master::getURI());
    return 1;
  }
  ros::AsyncSpinner spinner(3);  // services wait for frames while clouds and timers go on
  spinner.start();
  link_ = std::make_shared<RosLink>(node_logger("ros_topic"));
  ros::NodeHandle& pnh = link_->private_node();
  if (graph_file_.empty()) graph_file_ = private_param<std::string>(pnh, "graph", "");
  if (graph_file_.empty()) {
    log_->error("no graph: give it as an argument or set the private parameter ~graph");
    return 2;
  }
  std::vector<std::string> param_sets;
  pnh.getParam("set", param_sets);
  sets_.insert(sets_.begin(), param_sets.begin(), param_sets.end());
  threads = private_param(pnh, "threads", threads);
  out = private_param(pnh, "out", out);
  map_frame_ = private_param<std::string>(pnh, "map_frame", "map");
  publish_birdseye_ = private_param(pnh, "publish_birdseye", false);
  const int processing_nice = private_param(pnh, "processing_nice", 10);
  if (processing_nice < 0 || processing_nice > 19) {
    log_->error(
        "~processing_nice must be in [0, 19] (steps of nice the graph's threads run "
        "below the node's), got {}",
        processing_nice);
    return 2;
  }
  if (private_param(pnh, "lock_memory", true)) lock_memory(*log_);

  GraphConfig graph;
  try {
    const std::string mask = private_param<std::string>(pnh, "exclusion_mask", "");
    if (!mask.empty()) exclusion_ = load_exclusion_mask(mask);
    graph = load_graph();
  } catch (const ConfigError&) {
    throw;  // printed by the command line, exit 2
  } catch (const std::exception& e) {
    log_->error("{}", e.what());
    return 2;
  }
  const int processing_threads = threads > 0         ? threads
                                 : graph.threads > 0 ? graph.threads
                                                     : int(std::thread::hardware_concurrency());
  RunOptions options;
  // One more worker than asked: the source's next() waits for the next cloud on one of them.
  options.threads = processing_threads + 1;
  options.output_dir = out;
  // While the graph falls behind (its first second, mostly), the threads that read the clouds
  // must not: a cloud they do not take in time is lost in the transport, where a frame that
  // waits for the graph is not (benchmarks/results/ros_node).
  options.worker_nice = processing_nice;
  options.on_frame = [this](const Frame& frame) { on_frame(frame); };
  GraphRunner runner(graph, options);
  runner.context().scene.set(kRosLink, link_);
  runner.context().scene.set(slots::kLiveDirtMap, live_);
  advertise();
  log_->info("running graph '{}' on {} processing threads, max_in_flight {}; services under {}",
             graph.name, processing_threads, graph.max_in_flight, pnh.getNamespace());

  RunStats stats;
  try {
    stats = runner.run();
  } catch (const RunError& e) {
    log_->error("{}: {}", graph_file_, e.what());
    return 1;
  }
  publish_map(true);
  const LatencySummary latency = latency_.summary();
  const auto counters = link_->counters();
  auto counter = [&](const char* key) {
    const auto it = counters.find(key);
    return it == counters.end() ? std::uint64_t{0} : it->second;
  };
  log_->info(
      "{} clouds received, {} frames mapped, {} skipped, {} failed, {} dropped (busy), {} lost "
      "before the callback (header.seq gaps), {} rejected; cloud stamp -> detections published: "
      "p50 {:.1f} ms, p99 {:.1f} ms, max {:.1f} ms over {} live stamps",
      counter(kCloudsReceived), frames_mapped_.load(), stats.frames_skipped, stats.frames_failed,
      counter(kDroppedBusy), counter(kDroppedTransport),
      counter(kRejectedNoTf) + counter(kRejectedLayout) + counter(kRejectedUnorganised),
      latency.p50 * 1e3, latency.p99 * 1e3, latency.max * 1e3, latency.count);
  for (const auto& e : stats.errors) log_->error("{}", e);
  spinner.stop();
  ros::shutdown();  // no callback runs while the source and the node's handles go away
  return stats.errors.empty() ? 0 : 1;
}

}  // namespace

CommandSpec ros_command_spec() {
  CommandSpec spec;
  spec.name = "ros";
  spec.summary =
      "run a graph live as a ROS 1 node: clouds and tf in, dirt map, markers, services out";
  spec.run = [](CommandContext& ctx) { return RosNode(ctx).run(); };
  return spec;
}

}  // namespace dirtflow::ros_node
