#include "io/detections_writer.h"

#include "io/input_error.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace dirtflow::stages {

namespace {
nlohmann::json num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
nlohmann::json vec(const Eigen::Vector3d& p) {
  return nlohmann::json::array({num(p.x()), num(p.y()), num(p.z())});
}
}  // namespace

DetectionsWriter::DetectionsWriter(const std::filesystem::path& path) : out_(path) {}

DetectionsWriter::~DetectionsWriter() {
  try {
    close();
  } catch (...) {
  }
}

std::string DetectionsWriter::format_frame(std::size_t frame_index, double timestamp,
                                           const WorldDetections& detections) {
  nlohmann::json j;
  j["frame"] = frame_index;
  j["timestamp"] = num(timestamp);
  nlohmann::json list = nlohmann::json::array();
  for (const WorldDetection& d : detections) {
    nlohmann::json corners = nlohmann::json::array();
    for (const auto& c : d.corners) corners.push_back(vec(c));
    list.push_back({{"centre", vec(d.centre)},
                    {"corners", std::move(corners)},
                    {"area_m2", num(d.area_m2)},
                    {"score", num(d.score)},
                    {"mean_score", num(d.mean_score)}});
  }
  j["detections"] = std::move(list);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void DetectionsWriter::write_frame(std::size_t frame_index, double timestamp,
                                   const WorldDetections& detections) {
  if (done_) throw OutputError(out_.path(), "write_frame after close()");
  out_.write(format_frame(frame_index, timestamp, detections) + "\n");
  out_.flush();
  ++frames_;
}

void DetectionsWriter::close() {
  if (done_) return;
  done_ = true;
  out_.commit();
}

void DetectionsWriter::discard() {
  done_ = true;
  out_.discard();
}

}  // namespace dirtflow::stages
