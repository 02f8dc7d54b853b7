// Fusion of several per-pixel dirt evidence maps into one (the `dirt_saliency` the threshold
// reads).
//
// What it does
//   Every input is a CV_32F map of the same size in the same units (the local normalisation's
//   and the floor model's "sigma_scale per sigma", so T_d means the same for each). With
//   weights w_i (normalised to sum 1):
//     mean            sum_i w_i e_i                 (evidence adds up)
//     geometric_mean  prod_i e_i^{w_i}              (every input must agree; 0 if one is 0)
//     min             min_i e_i                     (AND)
//     max             max_i e_i                     (OR)
//   The output is CV_32F of the input size, >= 0 where every input is.
//
// Graph node example:
//   - name: fusion
//     plugin: evidence_fusion
//     after: [normalise, floor_model]
//     params: {inputs: [saliency_evidence, colour_evidence], weights: [1, 1], mode: geometric_mean}
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dirtflow::stages {

enum class FusionMode { kMean, kGeometricMean, kMin, kMax };
/// "mean" | "geometric_mean" | "min" | "max" -> mode; nullopt otherwise.
std::optional<FusionMode> parse_fusion_mode(std::string_view name);
std::string to_string(FusionMode mode);

/// Throws std::invalid_argument when there is no map, the maps differ in size or type (not
/// CV_32F), or the weights are not one positive finite number per map (empty = all 1).
cv::Mat fuse_evidence(const std::vector<cv::Mat>& maps, const std::vector<double>& weights,
                      FusionMode mode);

}  // namespace dirtflow::stages
