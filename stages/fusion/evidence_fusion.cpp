#include "fusion/evidence_fusion.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace dirtflow::stages {

std::optional<FusionMode> parse_fusion_mode(std::string_view name) {
  if (name == "mean") return FusionMode::kMean;
  if (name == "geometric_mean") return FusionMode::kGeometricMean;
  if (name == "min") return FusionMode::kMin;
  if (name == "max") return FusionMode::kMax;
  if (name == "gated") return FusionMode::kGated;
  return std::nullopt;
}

std::string to_string(FusionMode mode) {
  switch (mode) {
    case FusionMode::kMean:
      return "mean";
    case FusionMode::kGeometricMean:
      return "geometric_mean";
    case FusionMode::kMin:
      return "min";
    case FusionMode::kMax:
      return "max";
    case FusionMode::kGated:
      return "gated";
  }
  return "unknown";
}

cv::Mat fuse_evidence(const std::vector<cv::Mat>& maps, const std::vector<double>& weights_in,
                      FusionMode mode, const FusionGate& gate) {
  if (maps.empty()) throw std::invalid_argument("evidence_fusion: no input map");
  for (const cv::Mat& m : maps)
    if (m.type() != CV_32F || m.size() != maps.front().size() || m.empty())
      throw std::invalid_argument("evidence_fusion: every input must be a CV_32F map of one size");
  std::vector<double> weights =
      weights_in.empty() ? std::vector<double>(maps.size(), 1.0) : weights_in;
  if (weights.size() != maps.size())
    throw std::invalid_argument("evidence_fusion: " + std::to_string(weights.size()) +
                                " weights for " + std::to_string(maps.size()) + " inputs");
  for (double w : weights)
    if (!(w > 0.0) || !std::isfinite(w))
      throw std::invalid_argument("evidence_fusion: weights must be positive and finite");
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  for (double& w : weights) w /= total;

  cv::Mat out;
  if (mode == FusionMode::kGated) {
    if (maps.size() < 2)
      throw std::invalid_argument("evidence_fusion: gated needs the evidence and a gate input");
    if (!(gate.floor > 0.0 && gate.floor <= 1.0) || !(gate.full > 0.0) || !std::isfinite(gate.full))
      throw std::invalid_argument("evidence_fusion: gate_floor must be in (0, 1], gate_full > 0");
    cv::Mat opening = maps[1].clone();
    for (std::size_t i = 2; i < maps.size(); ++i) cv::max(opening, maps[i], opening);
    // g + (1 - g) * clamp(opening / full, 0, 1)
    opening.convertTo(opening, CV_32F, 1.0 / gate.full);
    cv::min(opening, 1.0, opening);
    cv::max(opening, 0.0, opening);
    opening.convertTo(opening, CV_32F, 1.0 - gate.floor, gate.floor);
    return maps[0].mul(opening);
  }
  switch (mode) {
    case FusionMode::kMean:
      out = cv::Mat(maps.front().size(), CV_32F, cv::Scalar(0));
      for (std::size_t i = 0; i < maps.size(); ++i) cv::scaleAdd(maps[i], weights[i], out, out);
      break;
    case FusionMode::kGeometricMean: {
      // exp(sum w_i log e_i), with log 0 = -inf giving 0.
      out = cv::Mat(maps.front().size(), CV_32F, cv::Scalar(1));
      cv::Mat power;
      for (std::size_t i = 0; i < maps.size(); ++i) {
        cv::Mat clipped = cv::max(maps[i], 0.0);
        cv::pow(clipped, weights[i], power);
        out = out.mul(power);
      }
      break;
    }
    case FusionMode::kMin:
    case FusionMode::kMax: {
      // Each input scaled by its weight relative to the largest: weights [0.6, 1] mean the
      // first input needs 1 / 0.6 times the evidence to count as much.
      const double largest = *std::max_element(weights.begin(), weights.end());
      maps.front().convertTo(out, CV_32F, weights.front() / largest);
      cv::Mat scaled;
      for (std::size_t i = 1; i < maps.size(); ++i) {
        maps[i].convertTo(scaled, CV_32F, weights[i] / largest);
        if (mode == FusionMode::kMin)
          cv::min(out, scaled, out);
        else
          cv::max(out, scaled, out);
      }
      break;
    }
    case FusionMode::kGated:
      break;  // handled above
  }
  return out;
}

}  // namespace dirtflow::stages
