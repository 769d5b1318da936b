#include "kinect3d_denoise/homogeneous_region_denoiser.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kinect3d {
namespace {

TEST(HomogeneousRegionDenoiser, ReducesNoiseWithoutMovingTheBoundary) {
  cv::Mat clean(60, 60, CV_32FC1, cv::Scalar(1.f));
  clean.colRange(30, 60).setTo(1.5f);
  cv::Mat noisy = clean.clone();
  cv::RNG rng(7);
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 60; ++u) noisy.at<float>(v, u) += static_cast<float>(rng.gaussian(0.01));
  noisy.at<float>(10, 10) = std::nanf("");
  cv::Mat edges = cv::Mat::zeros(clean.size(), CV_8UC1);
  edges.col(29).setTo(255);
  cv::Mat out;
  HomogeneousRegionDenoiser().compute(cv::Mat(), noisy, edges, out);
  double before = 0, after = 0;
  int n = 0;
  for (int v = 2; v < 58; ++v)
    for (int u = 2; u < 58; ++u) {
      if (u == 29 || std::isnan(noisy.at<float>(v, u))) continue;
      before += std::pow(noisy.at<float>(v, u) - clean.at<float>(v, u), 2);
      after += std::pow(out.at<float>(v, u) - clean.at<float>(v, u), 2);
      ++n;
      // The boundary does not move: no pixel takes a value from the other side (> 5 sigma).
      ASSERT_LT(std::abs(out.at<float>(v, u) - clean.at<float>(v, u)), 0.05f) << u << ", " << v;
    }
  EXPECT_LT(std::sqrt(after / n), 0.5 * std::sqrt(before / n));
  EXPECT_TRUE(std::isnan(out.at<float>(10, 10)));  // holes are not this step's business
}

}  // namespace
}  // namespace kinect3d
