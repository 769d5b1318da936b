#include "kinect3d_denoise/depth_metrics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kinect3d {
namespace {

TEST(DepthMetrics, MaeCountsOnlySyntheticHolesWithGroundTruth) {
  cv::Mat truth(4, 4, CV_32FC1, cv::Scalar(10.f));
  truth.at<float>(0, 0) = std::nanf("");  // no ground truth: never counted
  cv::Mat degraded = truth.clone();
  degraded.at<float>(0, 0) = std::nanf("");
  degraded.at<float>(1, 1) = std::nanf("");
  degraded.at<float>(2, 2) = std::nanf("");
  cv::Mat recovered(4, 4, CV_32FC1, cv::Scalar(10.f));
  recovered.at<float>(1, 1) = 12.f;           // |12 - 10| = 2
  recovered.at<float>(2, 2) = std::nanf("");  // left unfilled: counts as 0 -> 10
  recovered.at<float>(3, 3) = 50.f;           // not a hole in the degraded input: ignored
  int n = 0;
  EXPECT_DOUBLE_EQ(holeMeanAbsoluteError(recovered, truth, degraded, cv::Mat(), &n), 6.0);  // Eq. 4.12
  EXPECT_EQ(n, 2);
  cv::Mat region = cv::Mat::zeros(4, 4, CV_8UC1);
  region.at<uint8_t>(1, 1) = 255;
  EXPECT_DOUBLE_EQ(holeMeanAbsoluteError(recovered, truth, degraded, region, &n), 2.0);  // Eq. 4.13
  EXPECT_EQ(n, 1);
}

TEST(DepthMetrics, SsimIsOneForIdenticalImagesAndDropsWithNoise) {
  cv::Mat a(64, 64, CV_32FC1);
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 64; ++u) a.at<float>(v, u) = 50.f + u + (v > 32 ? 60.f : 0.f);
  EXPECT_NEAR(structuralSimilarity(a, a, 255.0), 1.0, 1e-9);
  cv::Mat b = a.clone();
  cv::RNG rng(1);
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 64; ++u) b.at<float>(v, u) += static_cast<float>(rng.gaussian(8.0));
  const double s = structuralSimilarity(a, b, 255.0);
  EXPECT_LT(s, 0.95);
  EXPECT_GT(s, 0.2);
}

}  // namespace
}  // namespace kinect3d
