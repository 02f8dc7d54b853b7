// Spectral residual saliency of the bird's-eye floor image (docs/algorithm.md section 3;
// Hou & Zhang, CVPR 2007, applied per colour channel as in Bormann et al., ICRA 2013).
//
// What it does
//   Per BGR channel: downscale by `image_size_ratio` to int(W * ratio) x int(H * ratio) (the
//   reference truncates), scale to [0, 1], DFT,
//   L = log(A + eps), residual R = L - mean3x3(L), inverse DFT of exp(R) e^{i Phi}; combine the
//   channels (variant-dependent), smooth with a 3x3 Gaussian `blur_iterations` times at the small
//   size, resize back to the input size. Then restrict the map to the (eroded) floor mask and
//   optionally zero a border band, which removes the strong response at the image edge.
//
// Variants (SaliencyVariant)
//   reference  : the reference implementation's arithmetic, whose constants (M = 1500 in the
//                normalise stage) depend on it: |Re d_i| of the UNSCALED inverse DFT (no
//                DFT_SCALE), not squared, averaged over the three channels.
//   paper      : the paper's D = sum_i |d_i|^2 (unscaled inverse DFT), then the Gaussian.
//   phase_only : PFT: no residual, amplitude set to 1, keep the phase; D = sum_i |d_i|^2.
//
// Inputs
//   bgr        CV_8UC3, the warped floor image (any size; reference 640x480).
//   valid_mask CV_8U, same size, non-zero = valid floor; or empty = everything is floor.
// Outputs
//   CV_32F saliency map of the input size, >= 0, zero outside the restricted floor.
//
// Parameters (SpectralResidualParams; reference values are the defaults)
//   variant                     reference | paper | phase_only
//   image_size_ratio     0.25   downscale factor before the DFT (1)
//   downscale            bilinear  bilinear (reference) | area (anti-aliased: averages the
//                               pixels each small pixel covers, so fine texture and sensor noise
//                               do not alias into blobs at the small size)
//   blur_iterations      3      3x3 Gaussian passes at the small size (count)
//   blur_sigma           0.8    sigma of that Gaussian (small-size px); 0 = OpenCV's fixed
//                               3-tap kernel [1/4 1/2 1/4] (sigma 0.8493), the reference's
//   log_epsilon          1e-9   guard in log(A + eps); 0 = reference (no guard: log 0 is
//                               OpenCV's finite -88, never -inf or NaN)
//   restrict_to_mask     true   apply the eroded floor mask
//   mask_dilate_iterations 2, mask_erode_iterations 25 (3x3), mask_vertical_erode_iterations 15
//                               (3x1 vertical kernel), all per 640 px of width (scaled by W/640
//                               unless scale_mask_with_width is false, as in the reference)
//   zero_border          true   zero a band of W*border_fraction, H*border_fraction; false =
//                               keep it, the reference's actual behaviour (its zero padding of a
//                               sub-matrix re-reads the band from the image itself)
//   border_fraction      0.05   (1/20)
//   edge_padding         0      mirror the small image by this fraction of its size on every
//                               side before the DFT and crop after the blur (0 = none, the
//                               reference)
//
// Border handling of the 3x3 mean filter on the log spectrum: cv::blur with OpenCV's default
// BORDER_REFLECT_101 on the unshifted spectrum (what a plain cv::blur call does, and therefore
// what the reference does). The spectrum is periodic, so BORDER_WRAP would be the principled
// choice, but OpenCV's box filter does not support it and the difference only touches the
// outermost spectral row/column.
//
// DFT size: the plain downscaled size is used (no cv::getOptimalDFTSize padding): padding
// changes the spectrum and so the result; the reference sizes (160x120 for 640x480, 225x225 for
// 900x900) are already fast DFT sizes. `edge_padding` changes it on purpose: 0.1 makes 160x120
// a 192x144 DFT whose edges are mirror images, so no edge jumps to the opposite one (the right
// and bottom margins grow to the next fast DFT size: 225x225 + 0.1 -> 288x288, not prime 271).
//
// Thread safety: compute_* are reentrant; all image-sized scratch lives in the
// SaliencyWorkspace the caller passes (keep one per thread; buffers are reused across frames).
//
// Graph node example:
//   - name: saliency
//     plugin: spectral_residual_saliency
//     params: {variant: reference, image_size_ratio: 0.25, blur_iterations: 3}
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dirtflow::stages {

enum class SaliencyVariant { kReference, kPaper, kPhaseOnly };

/// "reference" | "paper" | "phase_only" -> variant; nullopt for anything else.
std::optional<SaliencyVariant> parse_saliency_variant(std::string_view name);
/// Variant -> its name as accepted by parse_saliency_variant.
std::string to_string(SaliencyVariant variant);

enum class DownscaleMethod { kBilinear, kArea };
/// "bilinear" | "area" -> method; nullopt for anything else.
std::optional<DownscaleMethod> parse_downscale_method(std::string_view name);
std::string to_string(DownscaleMethod method);

/// What the transform runs on: each colour channel (the reference) or one grey channel (a third
/// of the DFTs; an item that differs from the floor in colour only is lost).
enum class SaliencyChannels { kBgr, kGrey };
/// "bgr" | "grey" -> channels; nullopt for anything else.
std::optional<SaliencyChannels> parse_saliency_channels(std::string_view name);
std::string to_string(SaliencyChannels channels);

struct SpectralResidualParams {
  SaliencyVariant variant = SaliencyVariant::kReference;  ///< combination of the channels
  double image_size_ratio = 0.25;  ///< downscale factor before the DFT (1); (0, 1]
  /// How step 1 downscales: bilinear (reference; samples 2x2 pixels, so detail finer than the
  /// small image's pixel aliases into it) or area (averages every input pixel: anti-aliased).
  DownscaleMethod downscale = DownscaleMethod::kBilinear;
  /// Each of B, G, R (the reference), or their grey (cv::COLOR_BGR2GRAY) alone.
  SaliencyChannels channels = SaliencyChannels::kBgr;
  int blur_iterations = 3;  ///< 3x3 Gaussian passes at the small size (count); >= 0
  /// sigma of the 3x3 Gaussian (small-size px); 0 = OpenCV's fixed [1/4 1/2 1/4] (reference)
  double blur_sigma = 0.8;
  /// log(A + eps) guard (amplitude units); 0 = reference (log 0 is OpenCV's finite -88), >= 0
  double log_epsilon = 1e-9;

  bool restrict_to_mask = true;             ///< zero the map outside the eroded floor mask
  int mask_dilate_iterations = 2;           ///< 3x3 dilations per 640 px of width (count)
  int mask_erode_iterations = 25;           ///< 3x3 erosions per 640 px of width (count)
  int mask_vertical_erode_iterations = 15;  ///< 3x1 (vertical) erosions per 640 px width (count)
  bool scale_mask_with_width = true;        ///< scale the three iteration counts by width/640
  /// zero a band at the image border; false keeps it, as the reference in effect does
  bool zero_border = true;
  double border_fraction = 0.05;  ///< band width: W*f left/right, H*f top/bottom (1)

  /// Mirror the small image by this fraction of its width and height on every side before the
  /// DFT (BORDER_REFLECT_101) and crop after the blur. The DFT treats the image as periodic: the
  /// jump from one edge to the opposite one makes saliency that reaches into the view beyond
  /// the border band. 0 = none (the reference); [0, 0.5].
  double edge_padding = 0.0;

  /// Empty string when every field is in range, else a sentence naming the bad field.
  std::string validate() const;
};

/// Size of the small image the DFT runs on: int(W * ratio) x int(H * ratio), truncated like the
/// reference's explicit size.
cv::Size downscaled_size(const cv::Size& size, double ratio);

/// Scratch buffers reused across frames (one per thread). Contents are unspecified between calls.
struct SaliencyWorkspace {
  cv::Mat small_bgr;                    // downscaled input, CV_8UC3
  cv::Mat padded;                       // one channel mirrored at its edges (edge_padding)
  std::vector<cv::Mat> small_channels;  // its channels, CV_8U
  cv::Mat channel;                      // one channel in [0, 1], CV_32F
  cv::Mat spectrum;                     // DFT, CV_32FC2 (phase_only: packed, CV_32F)
  cv::Mat amplitude;                    // |F|, CV_32F
  cv::Mat log_amplitude;                // L, CV_32F
  cv::Mat log_mean;                     // mean3x3(L), CV_32F
  cv::Mat gain;                         // exp(R) / A, CV_32F
  cv::Mat back;                         // inverse DFT, CV_32FC2 (phase_only: real, CV_32F)
  cv::Mat accumulator;                  // combined channels, CV_32F (small size)
  cv::Mat smoothed;                     // Gaussian ping-pong buffer, CV_32F (small size)
  cv::Mat mask_a, mask_b;               // mask morphology buffers, CV_8U (input size)
  cv::Mat restriction;                  // the restriction mask of the last call, CV_8U
};

/// The unrestricted map: steps 1-6 of section 3, resized back to bgr's size. CV_32F, written
/// into `out` (reallocated only when its size/type differ). Throws std::invalid_argument for
/// an empty or non-CV_8UC3 image or invalid params (the message says which).
void compute_raw_saliency(const cv::Mat& bgr, const SpectralResidualParams& params,
                          SaliencyWorkspace& workspace, cv::Mat& out);

/// The mask of pixels where the saliency is kept (CV_8U, 255 = keep), step 7: `valid_mask`
/// dilated, eroded 3x3, eroded 3x1 vertically (iterations scaled by width/640), minus the
/// border band. `valid_mask` empty = all floor. Throws std::invalid_argument on a size
/// mismatch or a mask that is not CV_8U.
void compute_restriction_mask(const cv::Size& size, const cv::Mat& valid_mask,
                              const SpectralResidualParams& params, SaliencyWorkspace& workspace,
                              cv::Mat& restriction);

/// Zero `saliency` (CV_32F) wherever `restriction` (CV_8U) is zero.
void apply_restriction_mask(cv::Mat& saliency, const cv::Mat& restriction);

/// The whole stage: raw map, restricted to the floor. A new CV_32F image of bgr's size.
/// Throws std::invalid_argument on bad input (empty image, wrong type, mask size mismatch,
/// invalid params).
cv::Mat compute_saliency(const cv::Mat& bgr, const cv::Mat& valid_mask,
                         const SpectralResidualParams& params, SaliencyWorkspace& workspace);

/// Throws std::invalid_argument unless bgr is non-empty CV_8UC3 and valid_mask is empty or a
/// CV_8U image of the same size. `who` prefixes the message.
void check_saliency_inputs(const cv::Mat& bgr, const cv::Mat& valid_mask, std::string_view who);

}  // namespace dirtflow::stages
