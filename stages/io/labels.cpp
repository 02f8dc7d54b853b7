#include "io/labels.h"

#include "io/atomic_file.h"
#include "io/config_files.h"
#include "io/input_error.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <tinyxml2.h>

namespace dirtflow::stages {
namespace fs = std::filesystem;

namespace {

constexpr std::array<const char*, 9> kNumberKeys = {"center_x", "center_y", "center_z",
                                                    "width_x",  "width_y",  "width_z",
                                                    "height_x", "height_y", "height_z"};

// Farthest a label's corner may lie from a rasterised grid's origin, in cells: 5e7 km at 5 cm
// cells, far beyond any floor.
constexpr double kMaxLabelCells = 1e15;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

std::string escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

bool parse_number(std::string_view s, double& v) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  return res.ec == std::errc() && res.ptr == s.data() + s.size() && std::isfinite(v);
}

}  // namespace

namespace {

// Every <taggedRectangle> below `node`, in document order, wherever it sits (the database's
// files have one <image> block per labelled image; readers of old files must not care).
void collect_rectangles(const tinyxml2::XMLNode* node,
                        std::vector<const tinyxml2::XMLElement*>& out, bool& has_container) {
  for (const tinyxml2::XMLElement* e = node->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string_view name = e->Name();
    if (name == "taggedRectangle") out.push_back(e);
    if (name == "taggedRectangles") has_container = true;
    collect_rectangles(e, out, has_container);
  }
}

}  // namespace

DirtLabels parse_labels(std::string_view text, const fs::path& path) {
  // tinyxml2: comments, CDATA, entities and quoting as XML has them; a bare '&' (the old
  // writer's verbatim text) is kept as it is.
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    if (doc.ErrorID() == tinyxml2::XML_ERROR_EMPTY_DOCUMENT)
      throw InputError(path,
                       "empty: not an IPA label file (a clean scene has an empty "
                       "<taggedRectangles> element)");
    throw InputError(path, std::max(1, doc.ErrorLineNum()),
                     std::string("malformed XML: ") + doc.ErrorName());
  }
  std::vector<const tinyxml2::XMLElement*> rectangles;
  bool has_container = false;
  collect_rectangles(&doc, rectangles, has_container);
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (rectangles.empty() && !has_container)
    throw InputError(path, root ? root->GetLineNum() : 1,
                     std::string("no <taggedRectangles> element: not an IPA label file (root <") +
                         (root ? root->Name() : "") + ">)");
  DirtLabels labels;
  for (const tinyxml2::XMLElement* e : rectangles) {
    const int line = e->GetLineNum();
    double v[9];
    for (std::size_t i = 0; i < kNumberKeys.size(); ++i) {
      const char* value = e->Attribute(kNumberKeys[i]);
      if (!value)
        throw InputError(path, line,
                         std::string("taggedRectangle lacks attribute '") + kNumberKeys[i] + "'");
      if (!parse_number(value, v[i]))
        throw InputError(path, line,
                         std::string("taggedRectangle attribute '") + kNumberKeys[i] +
                             "' is not a number: '" + value + "'");
    }
    DirtLabel l;
    l.centre = {v[0], v[1], v[2]};
    l.width_end = {v[3], v[4], v[5]};
    l.height_end = {v[6], v[7], v[8]};
    if (const char* t = e->Attribute("text")) l.text = t;
    labels.push_back(std::move(l));
  }
  return labels;
}

DirtLabels read_labels(const fs::path& path) { return parse_labels(read_file_bytes(path), path); }

std::string format_labels(const DirtLabels& labels, const std::string& image_name) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<tagset>\n<image>\n <imageName>"
    << escape(image_name) << "</imageName>\n<taggedRectangles>\n";
  for (const DirtLabel& l : labels) {
    const Eigen::Vector3d* pts[3] = {&l.centre, &l.width_end, &l.height_end};
    o << "<taggedRectangle";
    for (int i = 0; i < 9; ++i)
      o << ' ' << kNumberKeys[i] << "=\"" << format_double((*pts[i / 3])(i % 3)) << '"';
    o << " text=\"" << escape(l.text) << "\" />\n";
  }
  o << "</taggedRectangles>\n</image>\n</tagset>\n";
  return o.str();
}

void write_labels(const fs::path& path, const DirtLabels& labels, const std::string& image_name) {
  write_file_atomically(path, format_labels(labels, image_name));
}

std::optional<LabelRaster> parse_label_raster(std::string_view s) {
  if (s == "filled") return LabelRaster::filled;
  if (s == "ipa_cross") return LabelRaster::ipa_cross;
  return std::nullopt;
}

std::string to_string(LabelRaster r) { return r == LabelRaster::filled ? "filled" : "ipa_cross"; }

cv::Mat rasterise_labels(const DirtLabels& labels, const GridSpec& grid, LabelRaster mode) {
  if (grid.empty() || !(grid.cell > 0) || !grid.origin.allFinite())
    throw std::invalid_argument("rasterise_labels: empty or invalid grid");
  cv::Mat gt(grid.rows, grid.cols, CV_32SC1, cv::Scalar(0));
  cv::Mat touched(grid.rows, grid.cols, CV_8UC1);
  for (const DirtLabel& l : labels) {
    if (!l.centre.allFinite() || !l.width_end.allFinite() || !l.height_end.allFinite())
      throw std::invalid_argument("rasterise_labels: label '" + l.text + "' is not finite");
    touched.setTo(0);
    // Cell coordinates (continuous): cell (c, r) spans [c, c+1) x [r, r+1).
    auto to_cell = [&](const Eigen::Vector3d& p) {
      return Eigen::Vector2d((p.x() - grid.origin.x()) / grid.cell,
                             (p.y() - grid.origin.y()) / grid.cell);
    };
    const Eigen::Vector2d c = to_cell(l.centre);
    const Eigen::Vector2d w = to_cell(l.width_end) - c, h = to_cell(l.height_end) - c;
    // Finite metres can still be absurd cells (a label 1e300 m away): refused, so that every
    // count and index below fits its integer type.
    const Eigen::Vector2d corners[4] = {c - w - h, c + w - h, c + w + h, c - w + h};
    for (const Eigen::Vector2d& p : corners)
      if (!(std::abs(p.x()) <= kMaxLabelCells && std::abs(p.y()) <= kMaxLabelCells))
        throw std::invalid_argument("rasterise_labels: label '" + l.text +
                                    "' lies too far from the grid (more than " +
                                    format_double(kMaxLabelCells) + " cells)");
    auto mark = [&](const Eigen::Vector2d& p) {
      // Compared as doubles: a point far outside the grid does not fit an int.
      if (p.x() >= 0 && p.x() < grid.cols && p.y() >= 0 && p.y() < grid.rows)
        touched.at<uint8_t>(static_cast<int>(p.y()), static_cast<int>(p.x())) = 1;
    };
    mark(c);
    if (mode == LabelRaster::ipa_cross) {
      // Sample both full axes densely enough to hit every cell they cross: samples i = 0..n,
      // of which only those that can fall inside the grid are visited (the others mark
      // nothing), so a label far larger than the grid costs no more than the grid.
      for (const Eigen::Vector2d& axis : {w, h}) {
        const std::int64_t n = 2 * static_cast<std::int64_t>(std::ceil(axis.norm() * 4.0)) + 1;
        const Eigen::Vector2d start = c - axis, step = axis * (2.0 / n);
        double lo = 0, hi = static_cast<double>(n);
        for (int d = 0; d < 2; ++d) {
          const double size = d == 0 ? grid.cols : grid.rows;
          if (step(d) == 0) {
            if (!(start(d) >= 0 && start(d) < size)) hi = -1;
            continue;
          }
          const double t0 = -start(d) / step(d), t1 = (size - start(d)) / step(d);
          lo = std::max(lo, std::floor(std::min(t0, t1)) - 1);
          hi = std::min(hi, std::ceil(std::max(t0, t1)) + 1);
        }
        for (auto i = static_cast<std::int64_t>(lo); i <= static_cast<std::int64_t>(hi); ++i)
          mark(c - axis + axis * (2.0 * i / n));
      }
    } else {
      // A cell is touched when the rectangle and the cell square overlap: test by the
      // separating axis theorem on the two rectangle axes and the two grid axes.
      double lo_x = corners[0].x(), hi_x = lo_x, lo_y = corners[0].y(), hi_y = lo_y;
      for (const auto& p : corners) {
        lo_x = std::min(lo_x, p.x());
        hi_x = std::max(hi_x, p.x());
        lo_y = std::min(lo_y, p.y());
        hi_y = std::max(hi_y, p.y());
      }
      // The bounding box's cells, clamped to the grid (an empty range when it lies outside).
      auto first = [](double v, int size) {
        return v <= 0 ? 0 : v >= size ? size : static_cast<int>(std::floor(v));
      };
      auto last = [](double v, int size) {
        return v < 0 ? -1 : v >= size ? size - 1 : static_cast<int>(std::floor(v));
      };
      const int c0 = first(lo_x, grid.cols), c1 = last(hi_x, grid.cols);
      const int r0 = first(lo_y, grid.rows), r1 = last(hi_y, grid.rows);
      const double wn = w.norm(), hn = h.norm();
      for (int row = r0; row <= r1; ++row) {
        for (int col = c0; col <= c1; ++col) {
          // Open overlap: a rectangle that only touches a cell's edge does not count.
          bool separated = hi_x <= col || lo_x >= col + 1 || hi_y <= row || lo_y >= row + 1;
          const Eigen::Vector2d cell_centre(col + 0.5, row + 0.5);
          const Eigen::Vector2d axes[2] = {w, h};
          const double halves[2] = {wn, hn};
          for (int a = 0; a < 2 && !separated; ++a) {
            if (halves[a] <= 0) continue;
            const Eigen::Vector2d u = axes[a] / halves[a];
            const double d = std::abs(u.dot(cell_centre - c));
            const double cell_half = 0.5 * (std::abs(u.x()) + std::abs(u.y()));
            // The rectangle projects onto u as [-extent, extent] (the other axis adds
            // nothing when the label's axes are orthogonal, as they should be).
            const double extent = halves[a] + std::abs(u.dot(axes[1 - a]));
            if (d >= extent + cell_half) separated = true;
          }
          if (!separated) touched.at<uint8_t>(row, col) = 1;
        }
      }
    }
    cv::add(gt, cv::Scalar(1), gt, touched);
  }
  return gt;
}

GridSpec grid_covering(const std::vector<Eigen::Vector2d>& points, const DirtLabels& labels,
                       double cell, double margin) {
  if (!(cell > 0) || !std::isfinite(cell) || !(margin >= 0))
    throw std::invalid_argument("grid_covering: cell must be > 0 and margin >= 0");
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  auto add = [&](const Eigen::Vector2d& p) {
    if (!p.allFinite()) return;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& p : points) add(p);
  for (const DirtLabel& l : labels)
    for (const auto& c : l.corners()) add(c.head<2>());
  if (!(lo.x() <= hi.x())) throw std::invalid_argument("grid_covering: no finite point or label");
  lo -= Eigen::Vector2d::Constant(margin);
  hi += Eigen::Vector2d::Constant(margin);
  GridSpec g;
  g.cell = cell;
  g.origin = Eigen::Vector2d(std::floor(lo.x() / cell) * cell, std::floor(lo.y() / cell) * cell);
  g.cols = std::max(1, static_cast<int>(std::floor((hi.x() - g.origin.x()) / cell)) + 1);
  g.rows = std::max(1, static_cast<int>(std::floor((hi.y() - g.origin.y()) / cell)) + 1);
  return g;
}

}  // namespace dirtflow::stages
