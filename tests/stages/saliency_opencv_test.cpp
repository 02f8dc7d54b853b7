// Tests of the OpenCV contrib spectral residual wrapper (same contract as compute_saliency).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <stdexcept>

#include "saliency/opencv_spectral_residual.h"

namespace dirtflow::stages {
namespace {

cv::Mat mottled_floor(cv::Size size) {
  cv::Mat noise(size, CV_32FC3);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 6.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  noise += cv::Scalar(130, 140, 150);
  cv::Mat img;
  noise.convertTo(img, CV_8UC3);
  return img;
}

TEST(OpenCvSpectralResidual, ContractAndBlob) {
  cv::Mat img = mottled_floor({640, 480});
  // OpenCV works at 64x64 (10x smaller than 640 wide): the blob must be a few px there.
  const cv::Point blob(420, 300);
  cv::circle(img, blob, 12, cv::Scalar(30, 30, 30), cv::FILLED);
  OpenCvSpectralResidualParams params;
  OpenCvSaliencyWorkspace ws;
  const cv::Mat sal = compute_opencv_saliency(img, cv::Mat(), params, ws);
  ASSERT_EQ(sal.type(), CV_32F);
  ASSERT_EQ(sal.size(), img.size());
  double lo = 0.0, hi = 0.0;
  cv::Point max_at;
  cv::minMaxLoc(sal, &lo, &hi, nullptr, &max_at);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0 + 1e-6);  // OpenCV divides by its own maximum
  // OpenCV smooths with sigma 8 at 64x64 (~80 px here), so allow a wider tolerance.
  EXPECT_LE(cv::norm(max_at - blob), 30.0) << "max at " << max_at;
  // Same restriction as compute_saliency: the W/20, H/20 border band is zero.
  EXPECT_EQ(cv::norm(sal.rowRange(0, 24), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(sal.colRange(608, 640), cv::NORM_INF), 0.0);
}

TEST(OpenCvSpectralResidual, MaskedLikeTheOwnImplementation) {
  const cv::Mat img = mottled_floor({640, 480});
  cv::Mat valid(img.size(), CV_8U, cv::Scalar(0));
  valid(cv::Rect(cv::Point(100, 80), cv::Point(540, 400))).setTo(255);
  OpenCvSaliencyWorkspace ws;
  const cv::Mat sal = compute_opencv_saliency(img, valid, OpenCvSpectralResidualParams{}, ws);
  cv::Mat expected(img.size(), CV_8U, cv::Scalar(0));
  expected(cv::Rect(cv::Point(123, 118), cv::Point(517, 362))).setTo(255);
  EXPECT_EQ(cv::norm(ws.restriction, expected, cv::NORM_INF), 0.0);
  cv::Mat outside;
  sal.copyTo(outside, expected == 0);
  EXPECT_EQ(cv::norm(outside, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(sal), 0);
}

TEST(OpenCvSpectralResidual, BadInputThrows) {
  OpenCvSaliencyWorkspace ws;
  OpenCvSpectralResidualParams params;
  EXPECT_THROW(compute_opencv_saliency(cv::Mat(), cv::Mat(), params, ws), std::invalid_argument);
  const cv::Mat img(48, 64, CV_8UC3, cv::Scalar::all(100));
  EXPECT_THROW(compute_opencv_saliency(img, cv::Mat(10, 10, CV_8U), params, ws),
               std::invalid_argument);
  params.resized_width = 0;
  EXPECT_NE(params.validate().find("resized_width"), std::string::npos);
  EXPECT_THROW(compute_opencv_saliency(img, cv::Mat(), params, ws), std::invalid_argument);
}

}  // namespace
}  // namespace dirtflow::stages
