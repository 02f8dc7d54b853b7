// TUM RGB-D sequence folders (docs/formats.md section 1): reader and writer.
//
// Reader: rgb.txt, depth.txt, groundtruth.txt and camera.yaml are required;
// labels.xml and scene.yaml are optional (labels_path_for / read_scene_yaml).
//   - each list must have strictly increasing timestamps (unsorted or duplicate ->
//     InputError "file:line: ...");
//   - rgb and depth are associated one-to-one by TUM's associate.py rule: all pairs
//     closer than max_time_difference_s, greedily by smallest difference;
//   - the pose is interpolated at the rgb timestamp (linear translation, slerp) between
//     the bracketing groundtruth poses; the nearest pose must be within the window, and
//     outside the trajectory's span the end pose is used (no extrapolation);
//   - rgb entries without depth or pose are skipped and counted in report();
//   - depth v -> z = v / depth_scale (m), x = (u - cx) z / fx, y = (v - cy) z / fy;
//     v = 0 -> NaN. Colour is the rgb image (BGR).
//   Image errors (missing, truncated, wrong type or size) are InputError naming the image.
//
// Writer: rgb/<t>.png, depth/<t>.png, rgb.txt, depth.txt, groundtruth.txt, camera.yaml,
// optional labels.xml and scene.yaml; every file written atomically. The three lists
// are written by close() (or the destructor): until then the folder is incomplete.
//
// Parameters (ReaderOptions): max_time_difference_s (s, reference 0.02).
//
// YAML example (the source plugin, and `dirtflow synth --out DIR` for the writer):
//   source:
//     plugin: sequence_folder
//     params: {path: data/office-paper1, max_time_difference_s: 0.02}
#pragma once

#include "common/dirt_label.h"
#include "io/config_files.h"
#include "io/rgbd_reader.h"

#include <filesystem>
#include <string>
#include <vector>

namespace dirtflow::stages {

struct TimedFile {
  double timestamp = 0.0;  ///< s
  std::string file;        ///< relative to the sequence folder
  int line = 0;            ///< line in the list file (1-based)
};
struct TimedPose {
  double timestamp = 0.0;  ///< s
  Pose pose = Pose::Identity();
  int line = 0;
};

/// rgb.txt / depth.txt. Throws InputError on malformed, unsorted or duplicate lines.
std::vector<TimedFile> read_timestamp_list(const std::filesystem::path& path);
/// groundtruth.txt (t tx ty tz qx qy qz qw). Same checks; quaternions are normalised.
std::vector<TimedPose> read_trajectory(const std::filesystem::path& path);
/// Pose at t: interpolated between the bracketing poses, clamped to the ends; nullopt
/// when the nearest pose is farther than max_difference.
std::optional<Pose> pose_at(const std::vector<TimedPose>& trajectory, double t,
                            double max_difference);
/// Linear translation, slerp rotation; s in [0, 1].
Pose interpolate_pose(const Pose& a, const Pose& b, double s);
/// associate.py: pairs (index in a, index in b) with |ta - tb| < max_difference,
/// greedily by increasing difference, each entry used once; sorted by index in a.
std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<TimedFile>& a,
                                                           const std::vector<TimedFile>& b,
                                                           double max_difference);

/// Back-projects a CV_16UC1 depth image into `points` (CV_32FC3, NaN where depth is 0).
/// Throws std::invalid_argument on a wrong type, size or scale.
void backproject_depth(const cv::Mat& depth, const CameraIntrinsics& intrinsics, double depth_scale,
                       cv::Mat& points);

class SequenceFolderReader final : public RgbdReader {
 public:
  explicit SequenceFolderReader(const std::filesystem::path& folder,
                                const ReaderOptions& options = {});
  std::optional<std::size_t> size() const override { return frames_.size(); }
  bool next(RgbdSample& out) override;
  const ReaderReport& report() const override { return report_; }

  const CameraConfig& camera() const { return camera_; }
  const std::filesystem::path& folder() const { return folder_; }

 private:
  struct Frame {
    double timestamp;
    std::string rgb, depth;
    Pose pose;
  };
  cv::Mat decode(const std::filesystem::path& path, int expected_type);

  std::filesystem::path folder_;
  CameraConfig camera_;
  std::vector<Frame> frames_;
  std::size_t next_ = 0;
  ReaderReport report_;
  std::vector<uchar> bytes_;  // reused file buffer
  cv::Mat depth_;             // reused decoded depth
};

class SequenceFolderWriter {
 public:
  /// Creates the folder (and rgb/, depth/) and writes camera.yaml.
  SequenceFolderWriter(const std::filesystem::path& folder, const CameraConfig& camera);
  ~SequenceFolderWriter();  ///< calls close() if needed (errors swallowed)
  SequenceFolderWriter(const SequenceFolderWriter&) = delete;
  SequenceFolderWriter& operator=(const SequenceFolderWriter&) = delete;

  /// colour: CV_8UC3 BGR; depth: CV_16UC1 in depth units (0 = no reading); both of the
  /// camera's size. Timestamps must increase. Throws std::invalid_argument / OutputError.
  void write_frame(double timestamp, const cv::Mat& colour, const cv::Mat& depth,
                   const Pose& world_from_camera);
  /// Same with depth in metres (CV_32FC1, NaN or <= 0 = no reading), scaled and rounded.
  void write_frame_metres(double timestamp, const cv::Mat& colour, const cv::Mat& depth_m,
                          const Pose& world_from_camera);
  void write_labels(const DirtLabels& labels);  ///< labels.xml
  void write_scene(const SceneInfo& scene);     ///< scene.yaml
  /// Writes rgb.txt, depth.txt and groundtruth.txt. Idempotent.
  void close();

  static std::string file_stem(double timestamp);  ///< "%.6f"

 private:
  void write_lists();
  std::filesystem::path folder_;
  CameraConfig camera_;
  std::string rgb_list_, depth_list_, pose_list_;
  double last_timestamp_ = -1e300;
  bool closed_ = false;
};

}  // namespace dirtflow::stages
