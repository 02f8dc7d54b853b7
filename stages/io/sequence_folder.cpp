#include "io/sequence_folder.h"

#include "io/atomic_file.h"
#include "io/input_error.h"
#include "io/labels.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {
namespace fs = std::filesystem;

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Splits a list file into (line number, content) of its non-comment, non-blank lines.
std::vector<std::pair<int, std::string>> content_lines(const fs::path& path) {
  const std::string bytes = read_file_bytes(path);
  std::vector<std::pair<int, std::string>> out;
  std::istringstream in{std::string(without_utf8_bom(bytes))};
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    out.emplace_back(n, std::string(t));
  }
  return out;
}

bool parse_double(std::string_view s, double& v) {
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  return res.ec == std::errc() && res.ptr == s.data() + s.size() && std::isfinite(v);
}

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    std::size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

void check_order(const fs::path& path, int line, double prev, int prev_line, double t) {
  if (t == prev)
    throw InputError(path, line,
                     "duplicate timestamp " + format_double(t) + " (also on line " +
                         std::to_string(prev_line) + ")");
  if (t < prev)
    throw InputError(path, line,
                     "timestamps not sorted: " + format_double(t) + " after " +
                         format_double(prev) + " on line " + std::to_string(prev_line));
}

// The pixel limit OpenCV applies when decoding, as a user reads it.
std::string image_pixel_limit_text() {
  const char* limit = std::getenv("OPENCV_IO_MAX_IMAGE_PIXELS");
  return limit ? std::string("OPENCV_IO_MAX_IMAGE_PIXELS=") + limit
               : std::string("OpenCV's default, OPENCV_IO_MAX_IMAGE_PIXELS unset");
}

}  // namespace

std::vector<TimedFile> read_timestamp_list(const fs::path& path) {
  std::vector<TimedFile> out;
  for (const auto& [line, text] : content_lines(path)) {
    const std::string_view t(text);
    const std::size_t sp = t.find_first_of(" \t");
    TimedFile f;
    f.line = line;
    if (sp == std::string_view::npos || !parse_double(t.substr(0, sp), f.timestamp))
      throw InputError(path, line, "expected 'timestamp filename', got '" + text + "'");
    f.file = std::string(trim(t.substr(sp)));
    if (!out.empty()) check_order(path, line, out.back().timestamp, out.back().line, f.timestamp);
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<TimedPose> read_trajectory(const fs::path& path) {
  std::vector<TimedPose> out;
  for (const auto& [line, text] : content_lines(path)) {
    const auto tok = split_ws(text);
    double v[8];
    bool ok = tok.size() == 8;
    for (std::size_t i = 0; ok && i < 8; ++i) ok = parse_double(tok[i], v[i]);
    if (!ok)
      throw InputError(path, line, "expected 'timestamp tx ty tz qx qy qz qw', got '" + text + "'");
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // (w, x, y, z)
    const double norm = q.norm();
    if (!(norm > 1e-6) || !std::isfinite(norm))
      throw InputError(path, line, "quaternion has zero length");
    if (std::abs(norm - 1.0) > 1e-2)
      throw InputError(path, line,
                       "quaternion is not unit length (|q| = " + format_double(norm) + ")");
    q.normalize();
    TimedPose p;
    p.timestamp = v[0];
    p.line = line;
    p.pose = Pose::Identity();
    p.pose.linear() = q.toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    if (!out.empty()) check_order(path, line, out.back().timestamp, out.back().line, p.timestamp);
    out.push_back(p);
  }
  return out;
}

Pose interpolate_pose(const Pose& a, const Pose& b, double s) {
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  Pose out = Pose::Identity();
  out.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  out.translation() = (1.0 - s) * a.translation() + s * b.translation();
  return out;
}

std::optional<Pose> pose_at(const std::vector<TimedPose>& traj, double t, double max_difference) {
  if (traj.empty()) return std::nullopt;
  const auto it = std::lower_bound(traj.begin(), traj.end(), t,
                                   [](const TimedPose& p, double v) { return p.timestamp < v; });
  // Nearest pose must be within the window.
  double nearest = std::numeric_limits<double>::infinity();
  if (it != traj.end()) nearest = std::min(nearest, it->timestamp - t);
  if (it != traj.begin()) nearest = std::min(nearest, t - std::prev(it)->timestamp);
  if (!(nearest < max_difference)) return std::nullopt;
  if (it == traj.end()) return traj.back().pose;
  if (it == traj.begin() || it->timestamp == t) return it->pose;
  const TimedPose& a = *std::prev(it);
  const TimedPose& b = *it;
  return interpolate_pose(a.pose, b.pose, (t - a.timestamp) / (b.timestamp - a.timestamp));
}

std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<TimedFile>& a,
                                                           const std::vector<TimedFile>& b,
                                                           double max_difference) {
  struct Candidate {
    double diff;
    std::size_t i, j;
  };
  std::vector<Candidate> candidates;
  std::size_t lo = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {  // both lists are sorted
    while (lo < b.size() && b[lo].timestamp <= a[i].timestamp - max_difference) ++lo;
    for (std::size_t j = lo; j < b.size() && b[j].timestamp < a[i].timestamp + max_difference; ++j)
      candidates.push_back({std::abs(a[i].timestamp - b[j].timestamp), i, j});
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& x, const Candidate& y) { return x.diff < y.diff; });
  std::vector<char> used_a(a.size(), 0), used_b(b.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const Candidate& c : candidates) {
    if (used_a[c.i] || used_b[c.j]) continue;
    used_a[c.i] = used_b[c.j] = 1;
    out.emplace_back(c.i, c.j);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void backproject_depth(const cv::Mat& depth, const CameraIntrinsics& k, double depth_scale,
                       cv::Mat& points) {
  if (depth.empty() || depth.type() != CV_16UC1)
    throw std::invalid_argument("backproject_depth: depth must be a non-empty CV_16UC1 image");
  if (!k.valid()) throw std::invalid_argument("backproject_depth: invalid intrinsics");
  if (depth.cols != k.width || depth.rows != k.height)
    throw std::invalid_argument("backproject_depth: depth is " + std::to_string(depth.cols) + "x" +
                                std::to_string(depth.rows) + ", intrinsics say " +
                                std::to_string(k.width) + "x" + std::to_string(k.height));
  if (!(depth_scale > 0) || !std::isfinite(depth_scale))
    throw std::invalid_argument("backproject_depth: depth_scale must be > 0");
  detail::ensure_exclusive(points, depth.rows, depth.cols, CV_32FC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inv_scale = static_cast<float>(1.0 / depth_scale);
  const float ifx = static_cast<float>(1.0 / k.fx), ify = static_cast<float>(1.0 / k.fy);
  // Per-column factor (u - cx) / fx, computed once.
  thread_local std::vector<float> xf;
  xf.resize(depth.cols);
  for (int u = 0; u < depth.cols; ++u) xf[u] = static_cast<float>((u - k.cx)) * ifx;
  for (int v = 0; v < depth.rows; ++v) {
    const uint16_t* d = depth.ptr<uint16_t>(v);
    cv::Vec3f* p = points.ptr<cv::Vec3f>(v);
    const float yf = static_cast<float>(v - k.cy) * ify;
    for (int u = 0; u < depth.cols; ++u) {
      if (d[u] == 0) {
        p[u] = cv::Vec3f(nan, nan, nan);
      } else {
        const float z = d[u] * inv_scale;
        p[u] = cv::Vec3f(xf[u] * z, yf * z, z);
      }
    }
  }
}

// ---------------------------------------------------------------------------
// Reader
// ---------------------------------------------------------------------------

SequenceFolderReader::SequenceFolderReader(const fs::path& folder, const ReaderOptions& options)
    : folder_(folder) {
  report_.source = folder;
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw InputError(folder, "not a sequence folder (no such folder)");
  if (const std::string err = options.validate(); !err.empty())
    throw std::invalid_argument("SequenceFolderReader: " + err);
  camera_ = read_camera_yaml(folder / "camera.yaml");
  const auto rgb = read_timestamp_list(folder / "rgb.txt");
  const auto depth = read_timestamp_list(folder / "depth.txt");
  const auto traj = read_trajectory(folder / "groundtruth.txt");
  const double window = options.max_time_difference_s;
  const auto pairs = associate(rgb, depth, window);
  report_.entries = rgb.size();
  std::vector<long> depth_of(rgb.size(), -1);
  for (const auto& [i, j] : pairs) depth_of[i] = static_cast<long>(j);
  const std::string window_text = format_double(window) + " s";
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    const std::string where =
        "rgb.txt:" + std::to_string(rgb[i].line) + " t=" + format_double(rgb[i].timestamp);
    if (depth_of[i] < 0) {
      report_.skip("no depth within " + window_text, where);
      continue;
    }
    const auto pose = pose_at(traj, rgb[i].timestamp, window);
    if (!pose) {
      report_.skip("no pose within " + window_text, where);
      continue;
    }
    frames_.push_back({rgb[i].timestamp, rgb[i].file, depth[depth_of[i]].file, *pose});
  }
}

cv::Mat SequenceFolderReader::decode(const fs::path& path, int expected_type) {
  if (const std::string why = regular_file_problem(path); !why.empty())
    throw InputError(path, "image " + why);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "image file does not exist or cannot be opened");
  in.seekg(0, std::ios::end);
  const std::streamoff n = in.tellg();
  in.seekg(0);
  bytes_.resize(static_cast<std::size_t>(std::max<std::streamoff>(n, 0)));
  if (n <= 0 || !in.read(reinterpret_cast<char*>(bytes_.data()), n))
    throw InputError(path, "image file is empty or unreadable");
  cv::Mat img;
  try {
    img = cv::imdecode(bytes_, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    // OpenCV checks the size the header declares before it allocates anything
    // (OPENCV_IO_MAX_IMAGE_PIXELS, which dirtflow sets): say so in words.
    if (e.err.find("CV_IO_MAX_IMAGE") != std::string::npos)
      throw InputError(path, "the image header declares more pixels than the limit (" +
                                 image_pixel_limit_text() + "); not decoded");
    throw InputError(path, std::string("cannot decode image: ") + e.what());
  }
  if (img.empty()) throw InputError(path, "cannot decode image (truncated or not an image)");
  if (img.type() != expected_type) {
    const bool depth = expected_type == CV_16UC1;
    throw InputError(path, std::string(depth ? "depth image must be 16-bit, 1 channel"
                                             : "colour image must be 8-bit, 3 channels") +
                               ", got " + cv::typeToString(img.type()));
  }
  return img;
}

bool SequenceFolderReader::next(RgbdSample& out) {
  if (next_ >= frames_.size()) return false;
  const Frame& f = frames_[next_];
  const fs::path rgb_path = folder_ / f.rgb, depth_path = folder_ / f.depth;
  cv::Mat colour = decode(rgb_path, CV_8UC3);
  depth_ = decode(depth_path, CV_16UC1);
  const CameraIntrinsics& k = camera_.intrinsics;
  if (colour.cols != k.width || colour.rows != k.height)
    throw InputError(rgb_path, "colour image is " + std::to_string(colour.cols) + "x" +
                                   std::to_string(colour.rows) + ", camera.yaml says " +
                                   std::to_string(k.width) + "x" + std::to_string(k.height));
  if (depth_.size() != colour.size())
    throw InputError(depth_path, "depth image is " + std::to_string(depth_.cols) + "x" +
                                     std::to_string(depth_.rows) + ", colour image " + f.rgb +
                                     " is " + std::to_string(colour.cols) + "x" +
                                     std::to_string(colour.rows));
  backproject_depth(depth_, k, camera_.depth_scale, out.cloud.points);
  out.cloud.colour = colour;
  out.world_from_camera = f.pose;
  out.timestamp = f.timestamp;
  out.index = report_.delivered;
  out.intrinsics = k;
  ++report_.delivered;
  ++next_;
  return true;
}

// ---------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------

std::string SequenceFolderWriter::file_stem(double timestamp) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", timestamp);
  return buf;
}

SequenceFolderWriter::SequenceFolderWriter(const fs::path& folder, const CameraConfig& camera)
    : folder_(folder), camera_(camera) {
  if (!camera.intrinsics.valid() || !(camera.depth_scale > 0))
    throw std::invalid_argument("SequenceFolderWriter: invalid camera");
  std::error_code ec;
  fs::create_directories(folder / "rgb", ec);
  if (!ec) fs::create_directories(folder / "depth", ec);
  if (ec) throw OutputError(folder, "cannot create folder: " + ec.message());
  write_camera_yaml(folder / "camera.yaml", camera);
  rgb_list_ = "# color images\n# timestamp filename\n";
  depth_list_ = "# depth maps\n# timestamp filename\n";
  pose_list_ = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
}

SequenceFolderWriter::~SequenceFolderWriter() {
  try {
    close();
  } catch (...) {
  }
}

void SequenceFolderWriter::write_frame(double t, const cv::Mat& colour, const cv::Mat& depth,
                                       const Pose& pose) {
  if (closed_) throw std::invalid_argument("SequenceFolderWriter: write after close()");
  const cv::Size size(camera_.intrinsics.width, camera_.intrinsics.height);
  if (colour.type() != CV_8UC3 || colour.size() != size)
    throw std::invalid_argument("SequenceFolderWriter: colour must be CV_8UC3 of the camera size");
  if (depth.type() != CV_16UC1 || depth.size() != size)
    throw std::invalid_argument("SequenceFolderWriter: depth must be CV_16UC1 of the camera size");
  if (!std::isfinite(t) || t <= last_timestamp_)
    throw std::invalid_argument("SequenceFolderWriter: timestamps must be finite and increasing");
  if (!is_valid_pose(pose)) throw std::invalid_argument("SequenceFolderWriter: invalid pose");
  last_timestamp_ = t;
  const std::string stem = file_stem(t);
  std::vector<uchar> buf;
  cv::imencode(".png", colour, buf);
  write_file_atomically(folder_ / "rgb" / (stem + ".png"),
                        std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
  cv::imencode(".png", depth, buf);
  write_file_atomically(folder_ / "depth" / (stem + ".png"),
                        std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
  const std::string ts = format_double(t);
  rgb_list_ += ts + " rgb/" + stem + ".png\n";
  depth_list_ += ts + " depth/" + stem + ".png\n";
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d p = pose.translation();
  pose_list_ += ts + " " + format_double(p.x()) + " " + format_double(p.y()) + " " +
                format_double(p.z()) + " " + format_double(q.x()) + " " + format_double(q.y()) +
                " " + format_double(q.z()) + " " + format_double(q.w()) + "\n";
}

void SequenceFolderWriter::write_frame_metres(double t, const cv::Mat& colour,
                                              const cv::Mat& depth_m, const Pose& pose) {
  if (depth_m.type() != CV_32FC1)
    throw std::invalid_argument("SequenceFolderWriter: depth in metres must be CV_32FC1");
  cv::Mat depth(depth_m.size(), CV_16UC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* m = depth_m.ptr<float>(v);
    uint16_t* d = depth.ptr<uint16_t>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const double units =
          std::isfinite(m[u]) && m[u] > 0 ? std::round(m[u] * camera_.depth_scale) : 0.0;
      d[u] = static_cast<uint16_t>(std::clamp(units, 0.0, 65535.0));
    }
  }
  write_frame(t, colour, depth, pose);
}

void SequenceFolderWriter::write_labels(const DirtLabels& labels) {
  stages::write_labels(folder_ / "labels.xml", labels);
}

void SequenceFolderWriter::write_scene(const SceneInfo& scene) {
  write_scene_yaml(folder_ / "scene.yaml", scene);
}

void SequenceFolderWriter::write_lists() {
  write_file_atomically(folder_ / "rgb.txt", rgb_list_);
  write_file_atomically(folder_ / "depth.txt", depth_list_);
  write_file_atomically(folder_ / "groundtruth.txt", pose_list_);
}

void SequenceFolderWriter::close() {
  if (closed_) return;
  closed_ = true;
  write_lists();
}

}  // namespace dirtflow::stages
