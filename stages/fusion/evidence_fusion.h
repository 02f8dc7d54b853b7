// Fusion of several per-pixel dirt evidence maps into one (the `dirt_saliency` the threshold
// reads).
//
// What it does
//   Every input is a CV_32F map of the same size in the same units (the local normalisation's
//   and the floor model's "sigma_scale per sigma", so T_d means the same for each). With
//   weights w_i, normalised to sum 1 for mean and geometric_mean, to a largest weight of 1 for
//   min and max:
//     mean            sum_i w_i e_i                 (evidence adds up)
//     geometric_mean  prod_i e_i^{w_i}              (every input must agree; 0 if one is 0)
//     min             min_i w_i e_i                 (AND)
//     max             max_i w_i e_i                 (OR: any input that is sure enough)
//     gated           e_0 * (g + (1 - g) * min(1, max_{i>0} e_i / gate_full))
//                     the first input is the evidence, the others open a gate on it: where
//                     they see nothing the first input counts gate_floor = g of itself (needs
//                     1/g times the evidence), where they reach gate_full it counts in full
//                     (a soft AND that never drops evidence to 0; weights unused)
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

enum class FusionMode { kMean, kGeometricMean, kMin, kMax, kGated };
/// "mean" | "geometric_mean" | "min" | "max" | "gated" -> mode; nullopt otherwise.
std::optional<FusionMode> parse_fusion_mode(std::string_view name);
std::string to_string(FusionMode mode);

/// The gate of mode gated.
struct FusionGate {
  double floor = 0.5;  ///< share of the first input kept where the gate inputs see nothing; (0, 1]
  double full = 0.15;  ///< gate input value that opens the gate fully; > 0
};

/// Throws std::invalid_argument when there is no map, the maps differ in size or type (not
/// CV_32F), the weights are not one positive finite number per map (empty = all 1), or (gated)
/// there is no gate input or the gate is out of range.
cv::Mat fuse_evidence(const std::vector<cv::Mat>& maps, const std::vector<double>& weights,
                      FusionMode mode, const FusionGate& gate = {});

}  // namespace dirtflow::stages
