// Synthetic floor images shared by the normalise tests (not a test itself).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace dirtflow::stages::testing {

// A representative clean office floor at the warped resolution (300 px/m): linoleum-like
// mottled texture (band-limited noise, std 4 grey levels, blur sigma 1.5 px, plus a
// low-frequency mottling of std 3) in a grey-beige colour. Deterministic for a given seed.
inline cv::Mat representative_floor(cv::Size size, int seed = 1) {
  cv::RNG rng(seed);
  cv::Mat fine(size, CV_32FC3), coarse(size, CV_32FC3);
  rng.fill(fine, cv::RNG::NORMAL, 0.0, 1.0);
  rng.fill(coarse, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.5);
  cv::GaussianBlur(coarse, coarse, cv::Size(0, 0), 12.0);
  cv::Scalar mean, std_fine, std_coarse;
  cv::meanStdDev(fine.reshape(1), mean, std_fine);
  cv::meanStdDev(coarse.reshape(1), mean, std_coarse);
  cv::Mat img = fine * (4.0 / std_fine[0]) + coarse * (3.0 / std_coarse[0]);
  img += cv::Scalar(125.0, 135.0, 145.0);
  cv::Mat out;
  img.convertTo(out, CV_8UC3);
  return out;
}

// The same floor with a periodic pattern on top (vertical stripes, period 20 px).
inline cv::Mat periodic_floor(cv::Size size, int seed = 1) {
  cv::Mat img = representative_floor(size, seed);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double stripe = 12.0 * std::sin(2.0 * CV_PI * x / 20.0);
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(p[c] + stripe);
    }
  return img;
}

}  // namespace dirtflow::stages::testing
