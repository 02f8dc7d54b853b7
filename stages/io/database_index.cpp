#include "io/database_index.h"

#include "io/atomic_file.h"
#include "io/input_error.h"
#include "io/rgbd_reader.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace dirtflow::stages {
namespace fs = std::filesystem;

namespace {
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}
bool parse_double(const std::string& s, double& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v);
}
}  // namespace

std::vector<IndexEntry> read_database_index(const fs::path& path,
                                            const DatabaseIndexOptions& options) {
  const std::string bytes = read_file_bytes(path);
  std::istringstream in{std::string(without_utf8_bom(bytes))};
  std::string raw;
  int n = 0;
  fs::path folder;
  long expected = -1;
  int count_line = 0;
  std::vector<IndexEntry> out;
  while (std::getline(in, raw)) {
    ++n;
    const std::string line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    if (folder.empty()) {
      folder = line;
      if (folder.is_relative()) folder = path.parent_path() / folder;
      continue;
    }
    if (expected < 0) {
      const auto r = std::from_chars(line.data(), line.data() + line.size(), expected);
      if (r.ec != std::errc() || r.ptr != line.data() + line.size() || expected < 0)
        throw InputError(path, n, "expected the number of scenes, got '" + line + "'");
      count_line = n;
      continue;
    }
    // "name ox oy": the last two tokens are the offset, the rest (spaces kept) the name.
    const auto s2 = line.find_last_of(" \t");
    const auto s1 = s2 == std::string::npos
                        ? std::string::npos
                        : line.find_last_of(" \t", line.find_last_not_of(" \t", s2));
    IndexEntry e;
    e.line = n;
    if (s1 == std::string::npos ||
        !parse_double(trim(line.substr(s1 + 1, s2 - s1 - 1)), e.offset.x()) ||
        !parse_double(trim(line.substr(s2 + 1)), e.offset.y()) || trim(line.substr(0, s1)).empty())
      throw InputError(path, n, "expected 'scene offset_x offset_y', got '" + line + "'");
    const std::string scene = trim(line.substr(0, s1));
    const fs::path as_path = fs::path(scene).is_absolute() ? fs::path(scene) : folder / scene;
    std::error_code ec;
    if (fs::is_directory(as_path, ec)) {
      e.path = as_path;
    } else {
      e.path = as_path;
      e.path += ".bag";
      if (options.require_existing && !fs::exists(e.path, ec))
        throw InputError(path, n,
                         "scene '" + scene + "': neither " + e.path.string() +
                             " nor a sequence folder " + as_path.string() + " exists");
    }
    e.name = scene_name_for(e.path);
    e.labels = labels_path_for(e.path);
    out.push_back(std::move(e));
  }
  if (folder.empty())
    throw InputError(path, "empty index (expected the database folder on line 1)");
  if (expected < 0) throw InputError(path, "index has no scene count (line 2)");
  if (static_cast<long>(out.size()) != expected)
    throw InputError(
        path, count_line,
        "index says " + std::to_string(expected) + " scenes, lists " + std::to_string(out.size()));
  return out;
}

GridSpec grid_for_index_entry(const IndexEntry& entry, double size_m, double cell_m) {
  GridSpec g;
  g.cell = cell_m;
  g.cols = g.rows = static_cast<int>(std::lround(size_m / cell_m));
  g.origin = entry.offset - Eigen::Vector2d(0.5 * g.cols * cell_m, 0.5 * g.rows * cell_m);
  return g;
}

}  // namespace dirtflow::stages
