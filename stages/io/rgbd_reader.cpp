#include "io/rgbd_reader.h"

#include "io/atomic_file.h"
#include "io/bag.h"
#include "io/input_error.h"
#include "io/sequence_folder.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {
namespace fs = std::filesystem;

RgbdReader::~RgbdReader() = default;

void ReaderReport::skip(const std::string& reason, const std::string& detail) {
  ++skipped;
  ++skipped_by_reason[reason];
  if (examples.size() < kMaxExamples) examples.push_back(reason + ": " + detail);
}

std::string ReaderReport::summary() const {
  std::ostringstream o;
  o << source.string() << ": " << entries << " entries, " << delivered << " frames, " << skipped
    << " skipped";
  if (!skipped_by_reason.empty()) {
    o << " (";
    bool first = true;
    for (const auto& [reason, n] : skipped_by_reason) {
      o << (first ? "" : ", ") << reason << ": " << n;
      first = false;
    }
    o << ")";
  }
  return o.str();
}

std::string ReaderOptions::validate() const {
  if (!(max_time_difference_s > 0) || !std::isfinite(max_time_difference_s))
    return "max_time_difference_s must be finite and > 0";
  if (cloud_topic.empty()) return "cloud_topic must not be empty";
  if (!(tf_wait_s >= 0) || !std::isfinite(tf_wait_s)) return "tf_wait_s must be finite and >= 0";
  if (tf_topics.empty()) return "tf_topics must name at least one topic";
  for (const auto& t : tf_topics)
    if (t.empty()) return "tf_topics must not contain an empty topic";
  if (map_frame.find_first_not_of('/') == std::string::npos) return "map_frame must not be empty";
  return {};
}

std::unique_ptr<RgbdReader> open_reader(const fs::path& path, const ReaderOptions& options) {
  if (const std::string err = options.validate(); !err.empty())
    throw std::invalid_argument("open_reader: " + err);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "no such file or folder");
  if (fs::is_directory(path, ec)) {
    if (!fs::exists(path / "rgb.txt", ec))
      throw InputError(path, "folder is not a sequence folder (no rgb.txt)");
    return std::make_unique<SequenceFolderReader>(path, options);
  }
  if (const std::string why = regular_file_problem(path); !why.empty()) throw InputError(path, why);
  bool bag = path.extension() == ".bag";
  if (!bag) {
    std::ifstream in(path, std::ios::binary);
    char magic[8] = {};
    in.read(magic, 8);
    bag = std::string(magic, 8) == "#ROSBAG ";
  }
  if (!bag) throw InputError(path, "not a ROS bag (*.bag) nor a sequence folder");
  return std::make_unique<BagReader>(path, options);
}

fs::path labels_path_for(const fs::path& source) {
  std::error_code ec;
  if (fs::is_directory(source, ec)) return source / "labels.xml";
  fs::path p = source;
  return p.replace_extension(".xml");
}

std::string scene_name_for(const fs::path& source) {
  std::error_code ec;
  fs::path p = source;
  if (fs::is_directory(p, ec)) {
    if (p.filename().empty()) p = p.parent_path();  // "folder/"
    return p.filename().string();
  }
  return p.stem().string();
}

SceneInfo scene_info_for(const fs::path& source) {
  const std::string name = scene_name_for(source);
  SceneInfo from_name = scene_info_from_name(name);
  std::error_code ec;
  if (!fs::is_directory(source, ec) || !fs::exists(source / "scene.yaml", ec)) return from_name;
  SceneInfo s = read_scene_yaml(source / "scene.yaml");
  s.name = name;
  if (s.floor.empty()) s.floor = from_name.floor;
  if (s.dirt.empty()) s.dirt = from_name.dirt;
  return s;
}

namespace detail {
void ensure_exclusive(cv::Mat& m, int rows, int cols, int type) {
  const bool reusable = !m.empty() && m.u != nullptr && m.u->refcount == 1 && m.rows == rows &&
                        m.cols == cols && m.type() == type && m.isContinuous();
  if (!reusable) m = cv::Mat(rows, cols, type);
}
}  // namespace detail

}  // namespace dirtflow::stages
