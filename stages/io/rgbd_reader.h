// Sources of RGB-D frames: the common reader interface and open_reader().
//
// A reader yields RgbdSample's in capture order: an organised XYZRGB cloud in the
// camera optical frame, the camera pose in the world (map) frame and the timestamp.
// Entries that cannot become a frame (no depth or pose within the association window,
// no transform at a cloud's stamp) are skipped and counted in report(); malformed
// files are an InputError ("path:line: ..." / "path: ...").
//
// Readers are stateful: call one from one thread, serially.
//
// Implementations: SequenceFolderReader (sequence_folder.h), BagReader (bag.h).
//
// YAML example (the source plugin):
//   source:
//     plugin: rgbd_reader
//     params: {path: data/carpet-food.bag, cloud_topic: /cam3d/rgb/points, tf_topic: /tf}
#pragma once

#include "io/config_files.h"

#include <dirtflow/rgbd.h>

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dirtflow::stages {

struct RgbdSample {
  OrganizedCloud cloud;                        ///< points CV_32FC3 (m), colour CV_8UC3 BGR
  Pose world_from_camera = Pose::Identity();   ///< T_WC at `timestamp`
  double timestamp = 0.0;                      ///< seconds
  std::size_t index = 0;                       ///< 0-based index of the delivered frame
  std::optional<CameraIntrinsics> intrinsics;  ///< when the source knows them
};

/// What a reader skipped and why.
struct ReaderReport {
  std::filesystem::path source;
  std::size_t entries = 0;    ///< entries seen so far (rgb lines, cloud messages)
  std::size_t delivered = 0;  ///< samples returned by next()
  std::size_t skipped = 0;    ///< entries that did not become a sample
  std::map<std::string, std::size_t> skipped_by_reason;  ///< short reason -> count
  std::vector<std::string> examples;  ///< the first kMaxExamples skips, with detail

  static constexpr std::size_t kMaxExamples = 20;
  void skip(const std::string& reason, const std::string& detail);
  /// One line: "<source>: 120 entries, 118 frames, 2 skipped (no depth within 0.02 s: 2)".
  std::string summary() const;
};

class RgbdReader {
 public:
  virtual ~RgbdReader();
  /// Number of samples next() will deliver when known up front (before skips that
  /// can only be found while reading, such as a missing transform).
  virtual std::optional<std::size_t> size() const = 0;
  /// Fills `out` with the next sample; false at the end. Throws InputError.
  /// Images are freshly allocated unless `out` holds the only reference to buffers of
  /// the right size, which are then reused.
  virtual bool next(RgbdSample& out) = 0;
  virtual const ReaderReport& report() const = 0;
};

struct ReaderOptions {
  double max_time_difference_s = 0.02;  ///< sequence: rgb-depth-pose association window (s)
  std::string cloud_topic = "/cam3d/rgb/points";  ///< bag: sensor_msgs/PointCloud2 topic
  std::vector<std::string> tf_topics = {
      "/tf"};                      ///< bag: tf/tfMessage topics ("/tf_static" = static)
  std::string map_frame = "map";   ///< bag: world frame ("/map" and "map" alike)
  bool strict_transforms = false;  ///< bag: a cloud without a transform throws
  /// bag: how far (s, in tf stamps) tf may run past a cloud's stamp before a missing
  /// transform counts as unavailable (covers slow tf edges; clouds wait in memory).
  double tf_wait_s = 1.0;

  /// Empty when valid, else the first problem ("max_time_difference_s must be > 0").
  std::string validate() const;
};

/// Picks the reader by content: a folder with rgb.txt -> SequenceFolderReader; a file
/// ending in .bag (or starting with the "#ROSBAG" magic) -> BagReader. Throws InputError.
std::unique_ptr<RgbdReader> open_reader(const std::filesystem::path& path,
                                        const ReaderOptions& options = {});

/// Label file of a source: "<scene>.xml" beside "<scene>.bag", "labels.xml" in a folder.
std::filesystem::path labels_path_for(const std::filesystem::path& source);
/// Scene name of a source: the bag's stem or the folder's name.
std::string scene_name_for(const std::filesystem::path& source);
/// Scene metadata of a source: the folder's scene.yaml when present, with floor and
/// dirt that it leaves out taken from the name "<floor>-<dirt>"; else the name alone.
SceneInfo scene_info_for(const std::filesystem::path& source);

namespace detail {
/// cv::Mat of this size/type; reuses `m`'s buffer only when nobody else shares it.
void ensure_exclusive(cv::Mat& m, int rows, int cols, int type);
}  // namespace detail

}  // namespace dirtflow::stages
