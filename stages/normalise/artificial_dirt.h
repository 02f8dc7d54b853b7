// Normalisation of the saliency against artificial dirt (docs/algorithm.md section 4).
//
// What it does
//   The spectral residual amplifies noise on a clean floor, so its raw output cannot be
//   thresholded. This stage draws four standard dots (two white, two black) into the warped
//   image, re-runs the same saliency with the same mask and settings to get D_a, and scales the
//   saliency D of the real image by the dots' response:
//     reference: D_s = (D - min D_a) * min(1, max D_a / M) / (max D_a - min D_a), no clamp
//                (values above 1 and, off the floor where D = 0, below 0 are kept; equals
//                D / max(max D_a, M) when min D_a = 0); min and max over the floor mask
//                plus the dots
//     paper (eq. 15-17): r = min(max D_a / M, 1), s = r / (max D_a - min D_a),
//                        D_s = clamp(s * (D - min D), 0, r)               (in [0, r])
//     local (dirtflow): no dots; each pixel is compared with the floor around it, a
//                        constant-false-alarm-rate test: over the ring between a
//                        local_window_px and a local_guard_px square centred on the pixel
//                        (restricted floor only) take the mean mu and standard deviation sigma
//                        of D; D_s = min(local_sigma_scale * max(D - mu, 0) / sigma, 1).
//                        sigma is floored at 10 % of its mean over the floor; mu and sigma
//                        are taken at local_stats_ratio of the size and interpolated back.
//                        The result is in units of the local noise, so a fixed T_d means
//                        "k sigma above its
//                        surroundings" on every floor and at every range: busy texture (wood
//                        grain, tile grooves, the sharp near field of the view) raises sigma
//                        and needs more to stand out; a quiet floor lets faint dirt through.
//                        It is invariant to the saliency's raw scale (no M needed).
//   paper mode: min D, min D_a and max D_a are taken over the restricted floor (where the
//   saliency is kept); outside it D_s = 0. M = the largest artificial-dirt response expected over
//   all scenes; it only makes sense for one raw saliency scale, so it is given per saliency variant
//   by default_max_response().
//
// Dots
//   Positions (0.4375, 0.4167), (0.5625, 0.4167), (0.4375, 0.5833), (0.5625, 0.5833) of (W, H);
//   white (255, 255, 255) at upper-left and lower-right, black (0, 0, 0) at the other two.
//   Size: dot_radius_px per 640 px of width (scale_dots_with_width) or in px. dot_shape: disc
//   (filled, 29 px at radius 3), square (the paper's 7x7 px at radius 3) or ellipse (the
//   reference's stroke: the outline of an ellipse in an r x r box drawn r px thick, 39 px at
//   r = 3).
//   dot_placement move_onto_floor: a dot whose position is not on the restricted floor (or whose
//   shape would leave it) moves to the nearest pixel where the whole dot fits on the restricted
//   floor; if there is none, to the nearest restricted-floor pixel; if there is none, to the
//   nearest valid floor pixel; with no valid floor at all the output is all zero and
//   NormaliseInfo::reason says why. dot_placement fixed_in_mask (the reference): the dots stay
//   where they are and are drawn into the floor mask too, so D_a is restricted by the mask with
//   the dots (the saliency stage's own restriction, recomputed) and they always count.
//
// Inputs
//   bgr CV_8UC3 warped floor image; valid_mask CV_8U same size or empty (= all floor);
//   saliency D: CV_32F same size, the output of compute_saliency with the same params.
// Outputs
//   D_s CV_32F same size; NormaliseInfo (dot positions, max/min D_a, r, s) for overlays.
//
// Parameters (ArtificialDirtParams)
//   mode                  reference | paper | local
//   local_window_px       81       local: ring outer side per 640 px of width (px; 81 = 27 cm
//                                  at 300 px/m)
//   local_guard_px        35       local: ring inner side per 640 px of width (px; larger than
//                                  the items, 35 = 12 cm)
//   local_sigma_scale     0.04     local: D_s per sigma of the surroundings (1/sigma)
//   local_stats_ratio     0.25     local: size at which the ring statistics are taken (1 =
//                                  full size; the saliency has no detail finer than 1/4)
//   max_expected_response 0        M in raw saliency units; 0 = default_max_response(variant)
//   dot_radius_px         3        dot radius per 640 px of width (px)
//   scale_dots_with_width true     scale dot_radius_px by W/640
//   dot_shape             disc     disc | square (side 2 r + 1) | ellipse (reference stroke)
//   dot_placement         move_onto_floor  move_onto_floor | fixed_in_mask (reference)
//
// Thread safety: reentrant with one NormaliseWorkspace per thread.
//
// Graph node example:
//   - name: normalise
//     plugin: artificial_dirt_normalise
//     params: {mode: reference, max_expected_response: 1500, dot_radius_px: 3}
//   - name: normalise   # graphs/default.yaml
//     plugin: artificial_dirt_normalise
//     params: {mode: local, local_window_px: 81, local_guard_px: 35, local_sigma_scale: 0.04}
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "saliency/spectral_residual.h"

namespace dirtflow::stages {

enum class NormalisationMode { kReference, kPaper, kLocal };
/// "reference" | "paper" | "local" -> mode; nullopt otherwise.
std::optional<NormalisationMode> parse_normalisation_mode(std::string_view name);
std::string to_string(NormalisationMode mode);

enum class DotShape { kDisc, kSquare, kEllipse };
/// "disc" | "square" | "ellipse" -> shape; nullopt otherwise.
std::optional<DotShape> parse_dot_shape(std::string_view name);
std::string to_string(DotShape shape);

enum class DotPlacement { kMoveOntoFloor, kFixedInMask };
/// "move_onto_floor" | "fixed_in_mask" -> placement; nullopt otherwise.
std::optional<DotPlacement> parse_dot_placement(std::string_view name);
std::string to_string(DotPlacement placement);

/// M for each saliency variant at the reference settings (ratio 0.25, 3 blurs, 640 px wide).
/// reference: 1500 (the reference implementation's value for its raw scale). paper, phase_only:
/// measured so that the dots on a representative clean floor map to the same fraction of M as
/// the reference's dots do of 1500 (see normalise/README.md, "How M was derived").
double default_max_response(SaliencyVariant variant);

struct ArtificialDirtParams {
  NormalisationMode mode = NormalisationMode::kReference;  ///< formula, see header comment
  double max_expected_response = 0.0;    ///< M (raw saliency units); 0 = default for the variant
  double dot_radius_px = 3.0;            ///< dot radius per 640 px of width (px); > 0
  bool scale_dots_with_width = true;     ///< scale the radius by W/640
  DotShape dot_shape = DotShape::kDisc;  ///< disc, square (paper's 7x7) or ellipse (reference)
  /// move dots that are off the restricted floor, or keep them and add them to the mask
  /// (reference)
  DotPlacement dot_placement = DotPlacement::kMoveOntoFloor;
  /// local mode: side of the square around each pixel whose ring holds its background
  /// (px per 640 px of width; odd after scaling)
  double local_window_px = 81.0;
  /// local mode: side of the centred square left out of that ring, so the item itself does not
  /// raise its own background (px per 640 px of width; < local_window_px)
  double local_guard_px = 35.0;
  /// local mode: output per standard deviation: D_s = local_sigma_scale * z, so T_d = 0.15
  /// with 0.04 means "3.75 sigma above the floor around it" (1/sigma)
  double local_sigma_scale = 0.04;
  /// local mode: the ring statistics are taken at this fraction of the size (area-averaged)
  /// and interpolated back; 1 = at full size (exact); 0.25 = the saliency's own resolution
  double local_stats_ratio = 0.25;
  /// Dot centres as fractions of (W, H); [0] and [3] white, [1] and [2] black.
  std::array<cv::Point2d, 4> dot_positions = {
      cv::Point2d(0.4375, 0.4167), cv::Point2d(0.5625, 0.4167), cv::Point2d(0.4375, 0.5833),
      cv::Point2d(0.5625, 0.5833)};

  /// Empty string when valid, else a sentence naming the bad field.
  std::string validate() const;
};

struct ArtificialDot {
  cv::Point centre;    ///< where it was drawn (px)
  bool white = true;   ///< white (255) or black (0)
  bool moved = false;  ///< true when the default position was not on floor
};

struct NormaliseInfo {
  std::array<ArtificialDot, 4> dots{};
  int dot_radius = 0;                  ///< radius actually drawn (px)
  double max_expected_response = 0.0;  ///< M used
  double max_artificial = 0.0;         ///< max D_a over the restricted floor
  double min_artificial = 0.0;         ///< min D_a over the restricted floor
  double min_saliency = 0.0;           ///< min D over the restricted floor (paper mode)
  /// reference mode: D_s = (D - min_artificial) / divisor, divisor =
  /// (max D_a - min D_a) / min(1, max D_a / M)
  double divisor = 0.0;
  double scale = 0.0;  ///< paper mode: s
  double cap = 1.0;    ///< paper mode: r (reference: 1)
  std::string reason;  ///< non-empty when the output is all zero, and why
};

struct NormaliseWorkspace {
  SaliencyWorkspace saliency;      // second saliency pass
  cv::Mat restriction;             // CV_8U restriction mask
  cv::Mat fit;                     // CV_8U where a whole dot fits
  cv::Mat mask_with_dots;          // CV_8U the floor mask with the dots drawn in (fixed_in_mask)
  cv::Mat artificial_restriction;  // CV_8U the restriction of D_a
  cv::Mat with_dots;               // CV_8UC3 image with the dots
  cv::Mat artificial;              // CV_32F D_a
  cv::Mat floor_weight;            // CV_32F 0/1 restriction (local mode)
  cv::Mat ring_count;              // CV_32F floor pixels in each ring
  cv::Mat ring_mean;               // CV_32F mean of D over each ring
  cv::Mat ring_sigma;              // CV_32F standard deviation of D over each ring
  cv::Mat unit_saliency;           // CV_32F D / mean(D) on the floor, 0 off it
  cv::Mat squared;                 // CV_32F its square
  cv::Mat small_weight, small_d, small_d2;  // CV_32F the three at local_stats_ratio
  cv::Mat scratch, scratch2;                // CV_32F
};

/// Raw (unrestricted) saliency of an image, written into the second argument (CV_32F, same
/// size); used to plug another saliency implementation into the normalisation.
using RawSaliencyFunction = std::function<void(const cv::Mat& bgr, cv::Mat& raw)>;
/// The saliency stage's restriction mask (CV_8U, where it keeps the map) for another floor
/// mask of the same size; needed by dot_placement fixed_in_mask.
using RestrictionFunction = std::function<void(const cv::Mat& valid_mask, cv::Mat& restriction)>;

/// Where the four dots go for this image (see header comment); radius in px as drawn.
/// `restriction` is the CV_8U mask where the saliency is kept. Returns nullopt when there is
/// no valid floor pixel at all.
std::optional<std::array<ArtificialDot, 4>> place_artificial_dirt(
    const cv::Mat& valid_mask, const cv::Mat& restriction, int radius,
    const ArtificialDirtParams& params, cv::Mat& fit_buffer);

/// The dots at their positions as given (dot_placement fixed_in_mask), never moved.
std::array<ArtificialDot, 4> fixed_artificial_dirt(const cv::Size& size,
                                                   const ArtificialDirtParams& params);

/// Draw the dots into `image` (CV_8UC3: white 255 / black 0; CV_8U masks: every dot 255).
void draw_artificial_dirt(cv::Mat& image, const std::array<ArtificialDot, 4>& dots, int radius,
                          DotShape shape);

/// The stage: D_s from D, re-running compute_raw_saliency with `saliency_params` on the image
/// with dots. Throws std::invalid_argument on bad input (empty image, wrong types, size
/// mismatch, invalid params; the message says which).
cv::Mat normalise_saliency(const cv::Mat& bgr, const cv::Mat& valid_mask, const cv::Mat& saliency,
                           const SpectralResidualParams& saliency_params,
                           const ArtificialDirtParams& params, NormaliseWorkspace& workspace,
                           NormaliseInfo* info = nullptr);

/// The local mode on its own: D (CV_32F, zero outside `restriction`, CV_8U same size) -> D_s in
/// units of local_sigma_scale per standard deviation of the ring around each pixel, in [0, 1].
cv::Mat normalise_locally(const cv::Mat& saliency, const cv::Mat& restriction,
                          const ArtificialDirtParams& params, NormaliseWorkspace& workspace);

/// The same with any raw saliency implementation (e.g. the OpenCV wrapper): `restriction` is
/// the CV_8U mask the saliency D was restricted with, `restriction_of` recomputes it for the
/// mask with the dots (required by dot_placement fixed_in_mask, else unused and may be empty),
/// `max_expected_response` must be > 0 (params.max_expected_response is ignored).
cv::Mat normalise_saliency_with(const cv::Mat& bgr, const cv::Mat& valid_mask,
                                const cv::Mat& saliency, const cv::Mat& restriction,
                                const RawSaliencyFunction& raw_saliency,
                                const RestrictionFunction& restriction_of,
                                double max_expected_response, const ArtificialDirtParams& params,
                                NormaliseWorkspace& workspace, NormaliseInfo* info = nullptr);

}  // namespace dirtflow::stages
