// Line removal for the dirt threshold (docs/algorithm.md section 5).
//
// Transitions between bright and dark floor surfaces (tile grooves, carpet borders, skirting)
// give strong spectral-residual responses along straight lines. This stage finds straight
// segments in the grey bird's-eye image (Canny edges + probabilistic Hough transform) and
// paints them as 0 into the normalised saliency D_s before it is thresholded.
//
// Inputs:  the warped (bird's-eye) colour image, CV_8UC3 BGR or CV_8UC1 grey;
//          the normalised saliency D_s, CV_32FC1, same size (for paint_out_lines).
// Outputs: line segments (x1, y1, x2, y2) in bird's-eye pixels; D_s with a band of
//          `thickness_px` painted as 0 along each segment; optionally a CV_8U line mask
//          (255 on the painted band) for debugging and for the frame slot `line_mask`.
//
// Parameters (LineMaskParams, defaults = reference implementation):
//   canny_low      90    Canny hysteresis low threshold (Sobel gradient magnitude, L1 norm)
//   canny_high     170   Canny hysteresis high threshold (same unit)
//                        (the paper-era code used 150 / 200: fewer, stronger edges)
//   canny_aperture 3     Sobel aperture (3, 5 or 7 px)
//   rho_px         1     Hough distance resolution (px)
//   theta_deg      1     Hough angle resolution (degrees)
//   votes          80    Hough accumulator threshold (edge pixels on a line)
//   min_length_px  30    shortest segment kept (px)
//   max_gap_px     10    largest gap bridged inside one segment (px)
//   thickness_px   13    width of the band painted as 0 (px)
//   min_alignment  0     keep a segment only if at least this fraction of its pixels has
//                        an edge (on it or 1 px beside it) whose gradient is perpendicular
//                        to it within alignment_tolerance_deg; 0 = keep every segment (the
//                        reference). A groove or seam has such edges all along; on busy
//                        texture (granite, roughcast, the sharp near field) the Hough
//                        transform also chains random edges into "lines", whose gradients
//                        point every way -- painting those out wipes whole areas of floor.
//   alignment_tolerance_deg 15  the angle allowed between an edge's gradient and the normal
//   detect_scale   1     look for the lines in the grey image downscaled by this factor (area
//                        averaging) and scale the segments back: 0.5 runs Canny, Hough and the
//                        alignment test on a quarter of the pixels. votes, min_length_px and
//                        max_gap_px stay in full-resolution pixels (scaled with the image);
//                        the band is painted at full resolution. 1 = the reference.
//
// Reentrant: all scratch lives in the LineMaskWorkspace the caller passes (one per thread).
//
// YAML example:
//   - name: lines
//     plugin: hough_line_mask
//     params: {canny_low: 90, canny_high: 170, canny_aperture: 3, rho_px: 1, theta_deg: 1,
//              votes: 80, min_length_px: 30, max_gap_px: 10, thickness_px: 13}
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace dirtflow::stages {

struct LineMaskParams {
  double canny_low = 90.0;      ///< Canny low hysteresis threshold (gradient magnitude, L1)
  double canny_high = 170.0;    ///< Canny high hysteresis threshold (gradient magnitude, L1)
  int canny_aperture = 3;       ///< Sobel aperture size (3, 5 or 7 px)
  double rho_px = 1.0;          ///< Hough distance resolution (px)
  double theta_deg = 1.0;       ///< Hough angle resolution (degrees)
  int votes = 80;               ///< Hough accumulator threshold (votes)
  double min_length_px = 30.0;  ///< minimum segment length (px)
  double max_gap_px = 10.0;     ///< maximum gap between collinear points of one segment (px)
  int thickness_px = 13;        ///< thickness of the painted band (px)
  /// fraction of a segment's pixels that must have a perpendicular-gradient edge (0 = off)
  double min_alignment = 0.0;
  double alignment_tolerance_deg = 15.0;  ///< gradient-to-normal angle counted as aligned
  double detect_scale = 1.0;              ///< image scale the lines are looked for at, (0, 1]

  /// Empty string when all values are in range, else a description of every problem.
  std::string validate() const;
};

/// Per-thread scratch buffers; reused across frames so nothing image-sized is reallocated.
struct LineMaskWorkspace {
  cv::Mat grey;
  cv::Mat grey_scaled;  // only with detect_scale < 1
  cv::Mat edges;
  cv::Mat gradient_x, gradient_y;  // CV_16S Sobel, only with min_alignment > 0
};

/// Fraction of the segment's pixels with an edge (in `edges`, on the pixel or 1 px across the
/// segment) whose gradient (gradient_x, gradient_y: CV_16S) lies within `tolerance_deg` of the
/// segment's normal. 0 for a zero-length segment.
double edge_alignment(const cv::Vec4i& segment, const cv::Mat& edges, const cv::Mat& gradient_x,
                      const cv::Mat& gradient_y, double tolerance_deg);

/// Canny on the grey image + cv::HoughLinesP. Accepts CV_8UC1, CV_8UC3 (BGR) or CV_8UC4 (BGRA).
/// Throws std::invalid_argument on an empty image, another type, or invalid params.
std::vector<cv::Vec4i> detect_lines(const cv::Mat& bgr_or_grey, const LineMaskParams& params,
                                    LineMaskWorkspace& workspace);

/// Paints every segment as 0 into `saliency` (CV_32FC1) with the given thickness (px, >= 1).
/// Segments partly outside the image are clipped. Throws std::invalid_argument on bad input.
void paint_out_lines(cv::Mat& saliency, const std::vector<cv::Vec4i>& lines, int thickness_px);

/// CV_8U mask of `size`, 255 on the painted bands, 0 elsewhere (written into `mask`, reused).
void line_mask(cv::Size size, const std::vector<cv::Vec4i>& lines, int thickness_px, cv::Mat& mask);
/// Convenience overload returning a new mask.
cv::Mat line_mask(cv::Size size, const std::vector<cv::Vec4i>& lines, int thickness_px);

/// detect_lines + paint_out_lines in one call; returns the segments found.
/// `saliency` must have the size of `bgr_or_grey`.
std::vector<cv::Vec4i> remove_lines(const cv::Mat& bgr_or_grey, cv::Mat& saliency,
                                    const LineMaskParams& params, LineMaskWorkspace& workspace);

}  // namespace dirtflow::stages
