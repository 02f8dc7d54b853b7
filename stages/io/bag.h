// ROS 1 bags (the IPA dirt database, docs/formats.md section 2), read through BagFile
// (bag_file.h: the container, every length and offset checked) and written through Debian's
// rosbag_storage, without a ROS master. No ROS header is included here; the implementation
// (ros_bag.cpp) is the only ROS translation unit.
//
// BagReader:
//   - clouds: sensor_msgs/PointCloud2 on options.cloud_topic, organised (height > 1),
//     float32 x, y, z and rgb (float32 or uint32 holding 0x00RRGGBB), little-endian;
//     anything else is an InputError naming the bag, topic and message.
//   - poses: every message of options.tf_topics (tf/tfMessage = tf2_msgs/TFMessage) is
//     loaded into a tf2::BufferCore when the bag opens; the pose of a cloud is the
//     chain from options.map_frame to header.frame_id at header.stamp, each edge
//     interpolated by tf2. Frame names are compared without a leading '/', so "/map"
//     and "map" are the same frame. A cloud whose transform is not available is
//     skipped and counted (or an InputError when strict_transforms).
//   - chunks: uncompressed, bz2 and lz4.
//   - a bag that cannot be opened, is truncated or damaged (bag_file.h lists the checks),
//     a message whose fields do not fit in it, a bag without the cloud topic or without
//     tf, or a tf tree without the map frame is an InputError "bag: ...".
//
// BagWriter: writes clouds and tf messages (for tests, synthetic data and tools),
// atomically (temporary file renamed on close()).
#pragma once

#include "io/rgbd_reader.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dirtflow::stages {

enum class BagCompression { none, bz2, lz4 };
std::optional<BagCompression> parse_bag_compression(std::string_view s);  ///< "none", "bz2", "lz4"
std::string to_string(BagCompression c);

class BagReader final : public RgbdReader {
 public:
  explicit BagReader(const std::filesystem::path& path, const ReaderOptions& options = {});
  ~BagReader() override;
  std::optional<std::size_t> size() const override;  ///< clouds on the topic
  bool next(RgbdSample& out) override;
  const ReaderReport& report() const override;

  /// Frames known to the tf tree (without leading '/'), for diagnostics.
  std::vector<std::string> frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One field of a PointCloud2 (sensor_msgs/PointField).
struct RawPointField {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 7;  ///< 1 INT8 .. 7 FLOAT32, 8 FLOAT64 (sensor_msgs/PointField)
  uint32_t count = 1;
};
/// A PointCloud2 as raw bytes, to write unusual clouds (unorganised, missing fields).
struct RawPointCloud {
  std::string frame_id;
  uint32_t width = 0, height = 0;
  std::vector<RawPointField> fields;
  uint32_t point_step = 0, row_step = 0;
  bool is_dense = false;
  std::vector<uint8_t> data;
};

/// The standard layout the Kinect driver publishes: x 0, y 4, z 8, rgb 16 (float32
/// packed 0x00RRGGBB), point_step 32. colour is BGR.
RawPointCloud make_point_cloud(const OrganizedCloud& cloud, const std::string& frame_id);

/// One edge of the tf tree: parent_from_child at `stamp`.
struct TransformRecord {
  std::string parent, child;
  double stamp = 0.0;  ///< s
  Pose parent_from_child = Pose::Identity();
};

class BagWriter {
 public:
  BagWriter(const std::filesystem::path& path, BagCompression compression = BagCompression::none);
  ~BagWriter();  ///< an unclosed writer discards its temporary file
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  void write_cloud(const std::string& topic, double stamp, const RawPointCloud& cloud);
  void write_cloud(const std::string& topic, double stamp, const OrganizedCloud& cloud,
                   const std::string& frame_id);
  /// One TFMessage with these transforms (bag time = stamp). legacy_datatype: record
  /// the connection as "tf/tfMessage" (ROS 1 tf, as in the IPA database) instead of
  /// "tf2_msgs/TFMessage"; the wire format and MD5 are the same.
  void write_tf(const std::string& topic, double stamp, const std::vector<TransformRecord>& tf,
                bool legacy_datatype = false);
  /// Closes the bag and renames it into place. Throws OutputError.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dirtflow::stages
