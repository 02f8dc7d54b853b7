#include "io/config_files.h"

#include "io/atomic_file.h"
#include "io/input_error.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

namespace dirtflow::stages {
namespace fs = std::filesystem;

std::string format_double(double value) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, res.ptr);
}

namespace {

int line_of(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 1; }

// Parses the file and returns its root, which must be a map without duplicate keys.
YAML::Node load_map(const fs::path& path) {
  const std::string text = read_file_bytes(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(path, "expected a YAML map of keys at the top level");
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (!seen.insert(key).second)
      throw InputError(path, line_of(kv.first), "duplicate key '" + key + "'");
  }
  return root;
}

template <typename T>
T scalar_as(const fs::path& path, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) throw InputError(path, line_of(node), "key '" + key + "' must be a number");
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(path, line_of(node),
                     "key '" + key + "' is malformed: '" + node.Scalar() + "'");
  }
}

template <typename T>
T required(const fs::path& path, const YAML::Node& root, const std::string& key) {
  const YAML::Node node = root[key];
  if (!node.IsDefined() || node.IsNull())
    throw InputError(path, line_of(root), "missing key '" + key + "'");
  return scalar_as<T>(path, node, key);
}

std::string optional_string(const fs::path& path, const YAML::Node& root, const std::string& key) {
  const YAML::Node node = root[key];
  if (!node.IsDefined() || node.IsNull()) return {};
  if (!node.IsScalar()) throw InputError(path, line_of(node), "key '" + key + "' must be a string");
  return node.Scalar();
}

}  // namespace

CameraConfig read_camera_yaml(const fs::path& path) {
  const YAML::Node root = load_map(path);
  CameraConfig c;
  c.intrinsics.width = required<int>(path, root, "width");
  c.intrinsics.height = required<int>(path, root, "height");
  c.intrinsics.fx = required<double>(path, root, "fx");
  c.intrinsics.fy = required<double>(path, root, "fy");
  c.intrinsics.cx = required<double>(path, root, "cx");
  c.intrinsics.cy = required<double>(path, root, "cy");
  c.depth_scale = required<double>(path, root, "depth_scale");
  auto bad = [&](const char* key, const std::string& why) {
    throw InputError(path, line_of(root[key]), std::string("key '") + key + "' " + why);
  };
  if (c.intrinsics.width <= 0) bad("width", "must be > 0");
  if (c.intrinsics.height <= 0) bad("height", "must be > 0");
  if (!(c.intrinsics.fx > 0) || !std::isfinite(c.intrinsics.fx))
    bad("fx", "must be finite and > 0");
  if (!(c.intrinsics.fy > 0) || !std::isfinite(c.intrinsics.fy))
    bad("fy", "must be finite and > 0");
  if (!std::isfinite(c.intrinsics.cx)) bad("cx", "must be finite");
  if (!std::isfinite(c.intrinsics.cy)) bad("cy", "must be finite");
  if (!(c.depth_scale > 0) || !std::isfinite(c.depth_scale))
    bad("depth_scale", "must be finite and > 0");
  return c;
}

void write_camera_yaml(const fs::path& path, const CameraConfig& c) {
  std::ostringstream o;
  o << "width: " << c.intrinsics.width << "\n"
    << "height: " << c.intrinsics.height << "\n"
    << "fx: " << format_double(c.intrinsics.fx) << "\n"
    << "fy: " << format_double(c.intrinsics.fy) << "\n"
    << "cx: " << format_double(c.intrinsics.cx) << "\n"
    << "cy: " << format_double(c.intrinsics.cy) << "\n"
    << "depth_scale: " << format_double(c.depth_scale) << "\n";
  write_file_atomically(path, o.str());
}

SceneInfo read_scene_yaml(const fs::path& path) {
  const YAML::Node root = load_map(path);
  SceneInfo s;
  s.floor = optional_string(path, root, "floor");
  s.dirt = optional_string(path, root, "dirt");
  const YAML::Node grid = root["grid"];
  if (grid.IsDefined() && !grid.IsNull()) {
    if (!grid.IsMap()) throw InputError(path, line_of(grid), "key 'grid' must be a map");
    GridSpec g;
    for (const char* key : {"origin", "size"}) {
      const YAML::Node seq = grid[key];
      if (!seq.IsDefined())
        throw InputError(path, line_of(grid), std::string("missing key 'grid.") + key + "'");
      if (!seq.IsSequence() || seq.size() != 2)
        throw InputError(path, line_of(seq), std::string("key 'grid.") + key + "' must be [a, b]");
    }
    g.origin.x() = scalar_as<double>(path, grid["origin"][0], "grid.origin");
    g.origin.y() = scalar_as<double>(path, grid["origin"][1], "grid.origin");
    g.cols = scalar_as<int>(path, grid["size"][0], "grid.size");
    g.rows = scalar_as<int>(path, grid["size"][1], "grid.size");
    g.cell = required<double>(path, grid, "cell");
    if (g.cols <= 0 || g.rows <= 0)
      throw InputError(path, line_of(grid["size"]), "key 'grid.size' must be positive");
    if (!(g.cell > 0) || !std::isfinite(g.cell))
      throw InputError(path, line_of(grid["cell"]), "key 'grid.cell' must be > 0");
    if (!g.origin.allFinite())
      throw InputError(path, line_of(grid["origin"]), "key 'grid.origin' must be finite");
    s.grid = g;
  }
  return s;
}

void write_scene_yaml(const fs::path& path, const SceneInfo& s) {
  std::ostringstream o;
  if (!s.floor.empty()) o << "floor: " << s.floor << "\n";
  if (!s.dirt.empty()) o << "dirt: " << s.dirt << "\n";
  if (s.grid) {
    o << "grid:\n"
      << "  origin: [" << format_double(s.grid->origin.x()) << ", "
      << format_double(s.grid->origin.y()) << "]\n"
      << "  size: [" << s.grid->cols << ", " << s.grid->rows << "]\n"
      << "  cell: " << format_double(s.grid->cell) << "\n";
  }
  if (o.str().empty()) o << "{}\n";
  write_file_atomically(path, o.str());
}

SceneInfo scene_info_from_name(std::string_view name) {
  SceneInfo s;
  s.name = std::string(name);
  const auto dash = name.find('-');
  if (dash != std::string_view::npos && dash > 0 && dash + 1 < name.size() &&
      name.find('-', dash + 1) == std::string_view::npos) {
    s.floor = std::string(name.substr(0, dash));
    s.dirt = std::string(name.substr(dash + 1));
  }
  return s;
}

}  // namespace dirtflow::stages
