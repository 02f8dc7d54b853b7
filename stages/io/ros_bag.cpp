// The only translation unit with ROS headers (built as C++17, see CMakeLists.txt). Bags are
// read through BagFile (bag_file.h), which checks the container, and messages are parsed here
// with every length checked; rosbag_storage only writes.
#include "io/atomic_file.h"
#include "io/bag.h"
#include "io/bag_file.h"
#include "io/config_files.h"
#include "io/input_error.h"
#include "io/point_cloud2.h"

#include <geometry_msgs/TransformStamped.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

// tf/tfMessage (ROS 1 tf, what the IPA database recorded): the same message as
// tf2_msgs/TFMessage under another datatype name, for BagWriter's legacy_datatype.
namespace dirtflow::stages::detail {
struct LegacyTfMessage {
  tf2_msgs::TFMessage msg;
};
}  // namespace dirtflow::stages::detail

namespace ros {
namespace message_traits {
using LegacyTf = dirtflow::stages::detail::LegacyTfMessage;
template <>
struct MD5Sum<LegacyTf> {
  static const char* value() { return MD5Sum<tf2_msgs::TFMessage>::value(); }
  static const char* value(const LegacyTf&) { return value(); }
};
template <>
struct DataType<LegacyTf> {
  static const char* value() { return "tf/tfMessage"; }
  static const char* value(const LegacyTf&) { return value(); }
};
template <>
struct Definition<LegacyTf> {
  static const char* value() { return Definition<tf2_msgs::TFMessage>::value(); }
  static const char* value(const LegacyTf&) { return value(); }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<dirtflow::stages::detail::LegacyTfMessage> {
  template <typename Stream>
  static void write(Stream& s, const dirtflow::stages::detail::LegacyTfMessage& m) {
    serialize(s, m.msg);
  }
  template <typename Stream>
  static void read(Stream& s, dirtflow::stages::detail::LegacyTfMessage& m) {
    deserialize(s, m.msg);
  }
  static uint32_t serializedLength(const dirtflow::stages::detail::LegacyTfMessage& m) {
    return serializationLength(m.msg);
  }
};
}  // namespace serialization
}  // namespace ros

namespace dirtflow::stages {
namespace fs = std::filesystem;

namespace {

std::string strip_slash(const std::string& frame) {
  std::size_t i = 0;
  while (i < frame.size() && frame[i] == '/') ++i;
  return frame.substr(i);
}

ros::Time to_ros_time(double t) {
  if (!std::isfinite(t) || t < 0 || t > 4e9)
    throw std::invalid_argument("bag time out of range: " + format_double(t));
  return ros::Time(t);
}

Pose pose_from_msg(const geometry_msgs::Transform& t) {
  Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  q.normalize();
  Pose p = Pose::Identity();
  p.linear() = q.toRotationMatrix();
  p.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return p;
}

const sensor_msgs::PointField* find_field(const sensor_msgs::PointCloud2& c, const char* name) {
  for (const auto& f : c.fields)
    if (f.name == name) return &f;
  return nullptr;
}

// A serialized ROS message, read field by field (little-endian, as ROS 1 writes), every length
// checked against what is left before anything is allocated for it: ros::serialization resizes a
// vector to the length it reads first, so a made-up length of 4e9 would allocate 4e9 elements.
class WireReader {
 public:
  explicit WireReader(BagBytes bytes) : p_(bytes.data), left_(bytes.size), size_(bytes.size) {}

  uint8_t u8() { return *take(1, "a byte"); }
  uint32_t u32() {
    const uint8_t* p = take(4, "a 32-bit number");
    return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
  }
  double f64() {
    double v;
    std::memcpy(&v, take(8, "a 64-bit float"), 8);
    return v;
  }
  std::string string(const char* what) {
    const uint32_t n = u32();
    const auto* p = reinterpret_cast<const char*>(take(n, what));
    return std::string(p, n);
  }
  ros::Time time(const char* what) {
    const uint32_t sec = u32(), nsec = u32();
    if (nsec >= 1000000000u)
      throw std::runtime_error(std::string(what) + " has " + std::to_string(nsec) +
                               " nanoseconds (>= 1e9)");
    return ros::Time(sec, nsec);
  }
  void header(std_msgs::Header& h) {
    h.seq = u32();
    h.stamp = time("the header stamp");
    h.frame_id = string("the frame_id");
  }
  /// A count of elements of at least `min_bytes` each that must fit in what is left.
  uint32_t count(std::size_t min_bytes, const char* what) {
    const uint32_t n = u32();
    if (n > left_ / min_bytes)
      throw std::runtime_error(std::to_string(n) + " " + what + " (at least " +
                               std::to_string(min_bytes) + " bytes each) do not fit in the " +
                               std::to_string(left_) + " bytes left of the message");
    return n;
  }
  void bytes(std::vector<uint8_t>& out, const char* what) {
    const uint32_t n = u32();
    const uint8_t* p = take(n, what);
    out.assign(p, p + n);
  }

 private:
  const uint8_t* take(std::size_t n, const char* what) {
    if (n > left_)
      throw std::runtime_error(std::string(what) + " of " + std::to_string(n) +
                               " bytes runs past the end of the " + std::to_string(size_) +
                               "-byte message");
    const uint8_t* p = p_;
    p_ += n;
    left_ -= n;
    return p;
  }
  const uint8_t* p_;
  std::size_t left_, size_;
};

// sensor_msgs/PointCloud2.
void parse_cloud(BagBytes bytes, sensor_msgs::PointCloud2& c) {
  WireReader r(bytes);
  r.header(c.header);
  c.height = r.u32();
  c.width = r.u32();
  c.fields.resize(r.count(13, "point fields"));  // name length, offset, datatype, count
  for (sensor_msgs::PointField& f : c.fields) {
    f.name = r.string("a field name");
    f.offset = r.u32();
    f.datatype = r.u8();
    f.count = r.u32();
  }
  c.is_bigendian = r.u8();
  c.point_step = r.u32();
  c.row_step = r.u32();
  r.bytes(c.data, "the point data");
  c.is_dense = r.u8();
}

// tf2_msgs/TFMessage (= tf/tfMessage).
void parse_tf(BagBytes bytes, tf2_msgs::TFMessage& m) {
  WireReader r(bytes);
  // header 16, child_frame_id length 4, translation and rotation 56
  m.transforms.resize(r.count(76, "transforms"));
  for (geometry_msgs::TransformStamped& t : m.transforms) {
    r.header(t.header);
    t.child_frame_id = r.string("the child_frame_id");
    t.transform.translation.x = r.f64();
    t.transform.translation.y = r.f64();
    t.transform.translation.z = r.f64();
    t.transform.rotation.x = r.f64();
    t.transform.rotation.y = r.f64();
    t.transform.rotation.z = r.f64();
    t.transform.rotation.w = r.f64();
  }
}

}  // namespace

CloudConversion organized_cloud_from_msg(const sensor_msgs::PointCloud2& c, OrganizedCloud& cloud) {
  if (c.height <= 1)
    return {CloudProblem::kUnorganised, "cloud is not organised (width " + std::to_string(c.width) +
                                            ", height " + std::to_string(c.height) + ")"};
  if (c.width == 0)
    return {CloudProblem::kUnorganised,
            "cloud has no columns (width 0, height " + std::to_string(c.height) + ")"};
  if (c.is_bigendian) return {CloudProblem::kLayout, "big-endian clouds are not supported"};
  const sensor_msgs::PointField* f[4] = {find_field(c, "x"), find_field(c, "y"), find_field(c, "z"),
                                         find_field(c, "rgb")};
  if (!f[3]) f[3] = find_field(c, "rgba");
  const char* names[4] = {"x", "y", "z", "rgb"};
  for (int i = 0; i < 4; ++i) {
    if (!f[i])
      return {CloudProblem::kLayout, std::string("cloud lacks the '") + names[i] + "' field"};
    const bool ok = i < 3 ? f[i]->datatype == sensor_msgs::PointField::FLOAT32
                          : (f[i]->datatype == sensor_msgs::PointField::FLOAT32 ||
                             f[i]->datatype == sensor_msgs::PointField::UINT32);
    if (!ok)
      return {CloudProblem::kLayout, std::string("field '") + names[i] +
                                         "' must be 32-bit (float32" +
                                         (i == 3 ? " or uint32)" : ")")};
    if (f[i]->offset + 4 > c.point_step)
      return {CloudProblem::kLayout,
              std::string("field '") + names[i] + "' lies outside point_step"};
  }
  if (static_cast<uint64_t>(c.row_step) < static_cast<uint64_t>(c.width) * c.point_step ||
      c.data.size() < static_cast<uint64_t>(c.row_step) * c.height)
    return {CloudProblem::kLayout, "cloud data is shorter than width x height points"};
  const int rows = static_cast<int>(c.height), cols = static_cast<int>(c.width);
  detail::ensure_exclusive(cloud.points, rows, cols, CV_32FC3);
  detail::ensure_exclusive(cloud.colour, rows, cols, CV_8UC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const uint32_t ox = f[0]->offset, oy = f[1]->offset, oz = f[2]->offset, oc = f[3]->offset;
  for (int v = 0; v < rows; ++v) {
    const uint8_t* row = c.data.data() + static_cast<std::size_t>(v) * c.row_step;
    cv::Vec3f* p = cloud.points.ptr<cv::Vec3f>(v);
    cv::Vec3b* col = cloud.colour.ptr<cv::Vec3b>(v);
    for (int u = 0; u < cols; ++u) {
      const uint8_t* pt = row + static_cast<std::size_t>(u) * c.point_step;
      float x, y, z;
      uint32_t rgb;
      std::memcpy(&x, pt + ox, 4);
      std::memcpy(&y, pt + oy, 4);
      std::memcpy(&z, pt + oz, 4);
      std::memcpy(&rgb, pt + oc, 4);
      if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z))
        p[u] = cv::Vec3f(x, y, z);
      else
        p[u] = cv::Vec3f(nan, nan, nan);
      col[u] = cv::Vec3b(rgb & 0xff, (rgb >> 8) & 0xff, (rgb >> 16) & 0xff);
    }
  }
  return {};
}

std::optional<BagCompression> parse_bag_compression(std::string_view s) {
  if (s == "none") return BagCompression::none;
  if (s == "bz2") return BagCompression::bz2;
  if (s == "lz4") return BagCompression::lz4;
  return std::nullopt;
}

std::string to_string(BagCompression c) {
  switch (c) {
    case BagCompression::none:
      return "none";
    case BagCompression::bz2:
      return "bz2";
    case BagCompression::lz4:
      return "lz4";
  }
  return "none";
}

// ---------------------------------------------------------------------------
// Reader
// ---------------------------------------------------------------------------

// At most this many clouds (about 10 MB each) wait for tf behind the oldest one.
constexpr std::size_t kMaxPendingClouds = 48;

struct BagReader::Impl {
  struct Pending {
    boost::shared_ptr<sensor_msgs::PointCloud2> cloud;
    std::string where;  // "message N on topic"
    std::string frame;  // without leading '/'
    double stamp = 0.0;
  };

  fs::path path;
  ReaderOptions options;
  std::string map_frame;
  std::set<std::string> tf_topics, static_topics;
  std::unique_ptr<BagFile> bag;
  std::vector<BagIndexEntry> view;  // clouds and tf together, in bag-time order
  std::size_t it = 0;               // next entry of `view`
  bool end_reached = false;
  std::size_t cloud_count = 0;
  std::unique_ptr<tf2::BufferCore> buffer;
  double latest_tf = -std::numeric_limits<double>::infinity();  // newest tf stamp seen
  std::deque<Pending> pending;  // clouds waiting for tf past their stamp
  ReaderReport report;

  [[noreturn]] void fail(const std::string& what) const { throw InputError(path, what); }

  std::string topics_in_bag() {
    std::set<std::string> topics;
    for (const BagIndexEntry& e : bag->entries([](const BagConnection&) { return true; })) {
      const BagConnection& c = bag->connection(e.connection);
      topics.insert(c.topic + " (" + c.datatype + ")");
    }
    std::string s;
    for (const auto& t : topics) s += (s.empty() ? "" : ", ") + t;
    return s.empty() ? "none" : s;
  }

  std::string frames_text() const {
    std::vector<std::string> names;
    buffer->_getFrameStrings(names);
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
    return s.empty() ? "none" : s;
  }

  // The connection's message type is T (same MD5; "*" is rosbag's wildcard).
  template <typename T>
  static bool holds(const BagConnection& c) {
    return c.md5sum == "*" || c.md5sum == ros::message_traits::MD5Sum<T>::value();
  }

  void add_tf(const BagIndexEntry& e, const BagConnection& c) {
    if (!holds<tf2_msgs::TFMessage>(c))
      fail("topic " + c.topic + " holds " + c.datatype +
           ", expected tf/tfMessage or tf2_msgs/TFMessage");
    tf2_msgs::TFMessage msg;
    try {
      parse_tf(bag->message(e), msg);
    } catch (const InputError&) {
      throw;
    } catch (const std::runtime_error& error) {
      fail("message at bag time " + format_double(e.time.seconds()) + " on " + c.topic +
           " is not a TFMessage: " + error.what());
    }
    const bool is_static = static_topics.count(c.topic) > 0;
    for (geometry_msgs::TransformStamped t : msg.transforms) {
      t.header.frame_id = strip_slash(t.header.frame_id);
      t.child_frame_id = strip_slash(t.child_frame_id);
      if (t.header.frame_id.empty() || t.child_frame_id.empty()) continue;
      if (buffer->setTransform(t, "bag", is_static) && !is_static)
        latest_tf = std::max(latest_tf, t.header.stamp.toSec());
    }
  }

  void add_cloud(const BagIndexEntry& e, const BagConnection& c) {
    const std::size_t n = report.entries++;
    Pending p;
    p.where = "message " + std::to_string(n) + " on " + options.cloud_topic;
    if (!holds<sensor_msgs::PointCloud2>(c))
      fail(p.where + " is " + c.datatype + ", expected sensor_msgs/PointCloud2");
    p.cloud = boost::make_shared<sensor_msgs::PointCloud2>();
    try {
      parse_cloud(bag->message(e), *p.cloud);
    } catch (const InputError&) {
      throw;
    } catch (const std::runtime_error& error) {
      fail(p.where + " is not a PointCloud2: " + error.what());
    }
    p.stamp = p.cloud->header.stamp.isZero() ? e.time.seconds() : p.cloud->header.stamp.toSec();
    p.frame = strip_slash(p.cloud->header.frame_id);
    if (p.frame.empty()) {
      const std::string at = p.where + " t=" + format_double(p.stamp);
      if (options.strict_transforms) fail(at + ": cloud has no frame_id");
      report.skip("cloud without frame_id", at);
      return;
    }
    pending.push_back(std::move(p));
  }

  // Reads one more message; false at the end of the bag.
  bool read_one() {
    if (it == view.size()) return false;
    const BagIndexEntry& e = view[it++];
    const BagConnection& c = bag->connection(e.connection);
    if (tf_topics.count(c.topic))
      add_tf(e, c);
    else
      add_cloud(e, c);
    return true;
  }

  void convert(const sensor_msgs::PointCloud2& c, const std::string& where, RgbdSample& out) {
    const CloudConversion conversion = organized_cloud_from_msg(c, out.cloud);
    if (!conversion.ok()) fail(where + ": " + conversion.reason);
  }
};

BagReader::BagReader(const fs::path& path, const ReaderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.path = path;
  d.options = options;
  d.map_frame = strip_slash(options.map_frame);
  d.report.source = path;
  if (const std::string err = options.validate(); !err.empty())
    throw std::invalid_argument("BagReader: " + err);
  for (const std::string& t : options.tf_topics) {
    d.tf_topics.insert(t);
    if (strip_slash(t) == "tf_static") d.static_topics.insert(t);
  }
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "bag file does not exist");
  if (const std::string why = regular_file_problem(path); !why.empty())
    throw InputError(path, "bag " + why);
  try {
    d.bag = std::make_unique<BagFile>(path);
    // Counts come from the bag's index: nothing is decompressed here.
    const std::string cloud_topic = options.cloud_topic;
    d.view = d.bag->entries([&](const BagConnection& c) {
      return c.topic == cloud_topic || d.tf_topics.count(c.topic) > 0;
    });
    std::size_t tf_count = 0;
    for (const BagIndexEntry& e : d.view) {
      if (d.bag->connection(e.connection).topic == cloud_topic)
        ++d.cloud_count;
      else
        ++tf_count;
    }
    if (d.cloud_count == 0)
      d.fail("no messages on topic " + options.cloud_topic +
             " (topics in bag: " + d.topics_in_bag() + ")");
    if (tf_count == 0) {
      std::string names;
      for (const auto& t : options.tf_topics) names += (names.empty() ? "" : ", ") + t;
      d.fail("no tf messages on " + names + " (topics in bag: " + d.topics_in_bag() + ")");
    }
    // tf is kept for the whole bag (with an hour to spare); at most 2e9 s, what ros::Duration
    // holds.
    const auto all = d.bag->entries([](const BagConnection&) { return true; });
    const double span = all.back().time.seconds() - all.front().time.seconds();
    d.buffer = std::make_unique<tf2::BufferCore>(ros::Duration(std::min(span + 3600.0, 2e9)));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, std::string("cannot read bag (truncated or not a bag?): ") + e.what());
  }
}

BagReader::~BagReader() = default;

std::optional<std::size_t> BagReader::size() const { return impl_->cloud_count; }
const ReaderReport& BagReader::report() const { return impl_->report; }

std::vector<std::string> BagReader::frames() const {
  std::vector<std::string> names;
  impl_->buffer->_getFrameStrings(names);
  return names;
}

// One pass over the bag in time order. A cloud waits (in `pending`) until tf has run
// tf_wait_s past its stamp or the bag ends; it is delivered as soon as the lookup
// succeeds. Reading tf and clouds together touches every chunk once, which matters:
// rosbag reads (and decompresses) a whole chunk to get any message in it.
bool BagReader::next(RgbdSample& out) {
  Impl& d = *impl_;
  try {
    for (;;) {
      if (d.pending.empty()) {
        if (d.end_reached || !d.read_one()) {
          d.end_reached = true;
          if (!d.buffer->_frameExists(d.map_frame))
            d.fail("tf tree has no frame '" + d.map_frame + "' (frames: " + d.frames_text() + ")");
          return false;
        }
        continue;
      }
      Impl::Pending& p = d.pending.front();
      // tf2 never extrapolates: a lookup that succeeds now is final, so try first.
      std::string error, kind;
      geometry_msgs::TransformStamped tf;
      try {
        tf = d.buffer->lookupTransform(d.map_frame, p.frame, ros::Time(p.stamp));
      } catch (const tf2::TransformException& e) {
        error = e.what();
        kind = "unavailable";
        if (dynamic_cast<const tf2::ConnectivityException*>(&e))
          kind = "no tf path to " + d.map_frame;
        else if (dynamic_cast<const tf2::ExtrapolationException*>(&e))
          kind = "tf extrapolation";
        else if (dynamic_cast<const tf2::LookupException*>(&e))
          kind = "unknown tf frame";
      }
      if (!error.empty()) {
        // Wait for more tf while it has not run tf_wait_s past the cloud (bounded, so a
        // tree that never resolves cannot pile clouds up in memory).
        if (!d.end_reached && d.latest_tf < p.stamp + d.options.tf_wait_s &&
            d.pending.size() <= kMaxPendingClouds) {
          if (!d.read_one()) d.end_reached = true;
          continue;
        }
        const std::string at =
            p.where + " t=" + format_double(p.stamp) + " frame '" + p.frame + "'";
        if (d.options.strict_transforms)
          d.fail(at + ": no transform from " + d.map_frame + ": " + error);
        d.report.skip("no transform (" + kind + ")", at + ": " + error);
        d.pending.pop_front();
        continue;
      }
      const Impl::Pending cloud = std::move(p);
      d.pending.pop_front();
      d.convert(*cloud.cloud, cloud.where, out);
      out.world_from_camera = pose_from_msg(tf.transform);
      out.timestamp = cloud.stamp;
      out.index = d.report.delivered++;
      out.intrinsics.reset();
      return true;
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(d.path, std::string("cannot read bag (truncated?): ") + e.what());
  }
}

// ---------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------

RawPointCloud make_point_cloud(const OrganizedCloud& cloud, const std::string& frame_id) {
  if (cloud.points.type() != CV_32FC3 || cloud.colour.type() != CV_8UC3 ||
      cloud.points.size() != cloud.colour.size())
    throw std::invalid_argument("make_point_cloud: points CV_32FC3 and colour CV_8UC3 of one size");
  RawPointCloud c;
  c.frame_id = frame_id;
  c.width = cloud.points.cols;
  c.height = cloud.points.rows;
  c.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"rgb", 16, 7, 1}};
  c.point_step = 32;
  c.row_step = c.point_step * c.width;
  c.data.assign(static_cast<std::size_t>(c.row_step) * c.height, 0);
  for (int v = 0; v < cloud.points.rows; ++v) {
    for (int u = 0; u < cloud.points.cols; ++u) {
      uint8_t* pt = c.data.data() + static_cast<std::size_t>(v) * c.row_step +
                    static_cast<std::size_t>(u) * c.point_step;
      const cv::Vec3f p = cloud.points.at<cv::Vec3f>(v, u);
      const cv::Vec3b b = cloud.colour.at<cv::Vec3b>(v, u);
      const uint32_t rgb = (uint32_t(b[2]) << 16) | (uint32_t(b[1]) << 8) | uint32_t(b[0]);
      std::memcpy(pt + 0, &p[0], 4);
      std::memcpy(pt + 4, &p[1], 4);
      std::memcpy(pt + 8, &p[2], 4);
      std::memcpy(pt + 16, &rgb, 4);
    }
  }
  return c;
}

struct BagWriter::Impl {
  fs::path path, tmp;
  rosbag::Bag bag;
  bool open = false;
};

BagWriter::BagWriter(const fs::path& path, BagCompression compression)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->tmp = temporary_path_for(path);
  try {
    impl_->bag.open(impl_->tmp.string(), rosbag::bagmode::Write);
    impl_->bag.setCompression(compression == BagCompression::bz2 ? rosbag::compression::BZ2
                              : compression == BagCompression::lz4
                                  ? rosbag::compression::LZ4
                                  : rosbag::compression::Uncompressed);
  } catch (const std::exception& e) {
    throw OutputError(path, std::string("cannot create bag: ") + e.what());
  }
  impl_->open = true;
}

BagWriter::~BagWriter() {
  if (impl_ && impl_->open) {
    try {
      impl_->bag.close();
    } catch (...) {
    }
    std::error_code ec;
    fs::remove(impl_->tmp, ec);
  }
}

void BagWriter::write_cloud(const std::string& topic, double stamp, const RawPointCloud& c) {
  if (!impl_->open) throw OutputError(impl_->path, "write after close()");
  sensor_msgs::PointCloud2 msg;
  msg.header.stamp = to_ros_time(stamp);
  msg.header.frame_id = c.frame_id;
  msg.width = c.width;
  msg.height = c.height;
  for (const RawPointField& f : c.fields) {
    sensor_msgs::PointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = f.count;
    msg.fields.push_back(pf);
  }
  msg.is_bigendian = false;
  msg.point_step = c.point_step;
  msg.row_step = c.row_step;
  msg.data = c.data;
  msg.is_dense = c.is_dense;
  impl_->bag.write(topic, msg.header.stamp, msg);
}

void BagWriter::write_cloud(const std::string& topic, double stamp, const OrganizedCloud& cloud,
                            const std::string& frame_id) {
  write_cloud(topic, stamp, make_point_cloud(cloud, frame_id));
}

void BagWriter::write_tf(const std::string& topic, double stamp,
                         const std::vector<TransformRecord>& tf, bool legacy_datatype) {
  if (!impl_->open) throw OutputError(impl_->path, "write after close()");
  tf2_msgs::TFMessage msg;
  for (const TransformRecord& r : tf) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = to_ros_time(r.stamp);
    t.header.frame_id = r.parent;
    t.child_frame_id = r.child;
    const Eigen::Quaterniond q(r.parent_from_child.linear());
    const Eigen::Vector3d p = r.parent_from_child.translation();
    t.transform.translation.x = p.x();
    t.transform.translation.y = p.y();
    t.transform.translation.z = p.z();
    t.transform.rotation.x = q.x();
    t.transform.rotation.y = q.y();
    t.transform.rotation.z = q.z();
    t.transform.rotation.w = q.w();
    msg.transforms.push_back(t);
  }
  if (legacy_datatype)
    impl_->bag.write(topic, to_ros_time(stamp), detail::LegacyTfMessage{std::move(msg)});
  else
    impl_->bag.write(topic, to_ros_time(stamp), msg);
}

void BagWriter::close() {
  if (!impl_->open) return;
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(impl_->tmp, ec);
    throw OutputError(impl_->path, std::string("cannot write bag: ") + e.what());
  }
  std::error_code ec;
  fs::rename(impl_->tmp, impl_->path, ec);
  if (ec)
    throw OutputError(impl_->path, "cannot rename " + impl_->tmp.string() + ": " + ec.message());
}

}  // namespace dirtflow::stages
