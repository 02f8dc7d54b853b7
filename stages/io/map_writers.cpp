#include "io/map_writers.h"

#include "io/atomic_file.h"
#include "io/config_files.h"
#include "io/input_error.h"

#include <opencv2/imgcodecs.hpp>

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dirtflow::stages {
namespace fs = std::filesystem;

std::string MapServerParams::validate() const {
  if (!(free_thresh >= 0 && free_thresh <= 1)) return "free_thresh must be in [0, 1]";
  if (!(occupied_thresh >= 0 && occupied_thresh <= 1)) return "occupied_thresh must be in [0, 1]";
  if (!(free_thresh < occupied_thresh)) return "free_thresh must be below occupied_thresh";
  return {};
}

cv::Mat map_server_image(const GridSpec& grid, const cv::Mat& dirty, const cv::Mat& observed) {
  if (grid.empty() || !(grid.cell > 0) || !grid.origin.allFinite())
    throw std::invalid_argument("map_server_image: empty or invalid grid");
  const cv::Size size(grid.cols, grid.rows);
  if (dirty.type() != CV_8UC1 || dirty.size() != size || observed.type() != CV_8UC1 ||
      observed.size() != size)
    throw std::invalid_argument("map_server_image: dirty and observed must be CV_8UC1 of " +
                                std::to_string(grid.cols) + "x" + std::to_string(grid.rows));
  cv::Mat img(size, CV_8UC1);
  for (int r = 0; r < grid.rows; ++r) {
    const uint8_t* d = dirty.ptr<uint8_t>(r);
    const uint8_t* o = observed.ptr<uint8_t>(r);
    uint8_t* out = img.ptr<uint8_t>(grid.rows - 1 - r);  // top PGM row = highest world y
    for (int c = 0; c < grid.cols; ++c)
      out[c] = !o[c] ? kMapUnobserved : (d[c] ? kMapDirty : kMapClean);
  }
  return img;
}

void write_map_server(const fs::path& base, const GridSpec& grid, const cv::Mat& dirty,
                      const cv::Mat& observed, const MapServerParams& params) {
  if (const std::string err = params.validate(); !err.empty())
    throw std::invalid_argument("write_map_server: " + err);
  const cv::Mat img = map_server_image(grid, dirty, observed);
  std::vector<uchar> pgm;
  cv::imencode(".pgm", img, pgm, {cv::IMWRITE_PXM_BINARY, 1});
  fs::path pgm_path = base, yaml_path = base;
  pgm_path += ".pgm";
  yaml_path += ".yaml";
  write_file_atomically(pgm_path,
                        std::string_view(reinterpret_cast<const char*>(pgm.data()), pgm.size()));
  std::ostringstream y;
  y << "image: " << pgm_path.filename().string() << "\n"
    << "resolution: " << format_double(grid.cell) << "\n"
    << "origin: [" << format_double(grid.origin.x()) << ", " << format_double(grid.origin.y())
    << ", 0.0]\n"
    << "negate: 0\n"
    << "occupied_thresh: " << format_double(params.occupied_thresh) << "\n"
    << "free_thresh: " << format_double(params.free_thresh) << "\n"
    << "mode: trinary\n";
  write_file_atomically(yaml_path, y.str());
}

void write_map_text(const fs::path& path, const cv::Mat& grid) {
  if (grid.empty() || grid.channels() != 1)
    throw std::invalid_argument("write_map_text: need a non-empty single-channel grid");
  cv::Mat g;
  const int depth = grid.depth();
  const bool integral =
      depth == CV_8U || depth == CV_8S || depth == CV_16U || depth == CV_16S || depth == CV_32S;
  grid.convertTo(g, integral ? CV_32S : CV_64F);
  std::string out;
  out.reserve(static_cast<std::size_t>(grid.total()) * 3);
  char buf[32];
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      char* end = integral ? std::to_chars(buf, buf + sizeof(buf), g.at<int32_t>(r, c)).ptr
                           : std::to_chars(buf, buf + sizeof(buf), g.at<double>(r, c)).ptr;
      out.append(buf, end);
      out += '\t';
    }
    out += '\n';
  }
  write_file_atomically(path, out);
}

cv::Mat read_map_text(const fs::path& path) {
  const std::string text = read_file_bytes(path);
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<double> row;
    std::size_t i = 0;
    while (i < line.size()) {
      const std::size_t tab = line.find('\t', i);
      const std::string tok =
          line.substr(i, tab == std::string::npos ? std::string::npos : tab - i);
      if (!tok.empty()) {
        double v;
        const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
        if (r.ec != std::errc() || r.ptr != tok.data() + tok.size())
          throw InputError(path, n, "not a number: '" + tok + "'");
        row.push_back(v);
      }
      if (tab == std::string::npos) break;
      i = tab + 1;
    }
    if (!rows.empty() && row.size() != rows.front().size())
      throw InputError(path, n,
                       "row has " + std::to_string(row.size()) + " values, the first row " +
                           std::to_string(rows.front().size()));
    rows.push_back(std::move(row));
  }
  if (rows.empty() || rows.front().empty()) throw InputError(path, "empty map");
  cv::Mat m(static_cast<int>(rows.size()), static_cast<int>(rows.front().size()), CV_64FC1);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) m.at<double>(r, c) = rows[r][c];
  return m;
}

MapTextNames map_text_names(const std::string& scene, double dirt_threshold) {
  std::ostringstream t;
  t << dirt_threshold;  // default stream format, as the 2012 tool: 0.15
  return map_text_names(scene, t.str());
}

MapTextNames map_text_names(const std::string& scene, const std::string& dirt_threshold) {
  return {scene + "-gt.map", scene + "-dt" + dirt_threshold + "-pv.map",
          scene + "-dt" + dirt_threshold + "-no.map"};
}

}  // namespace dirtflow::stages
