#include "kinect3d_denoise/bicubic_hole_filler.h"

#include <cmath>

#include <gtest/gtest.h>

#include "nan_mask.h"

namespace kinect3d {
namespace {

TEST(BicubicHoleFiller, HoleInASmoothRampIsFilledCloseToTheRamp) {
  cv::Mat depth(64, 64, CV_32FC1);
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 64; ++u) depth.at<float>(v, u) = 1.0f + 0.01f * u;
  const cv::Mat truth = depth.clone();
  depth(cv::Rect(24, 24, 12, 12)).setTo(std::nanf(""));
  cv::Mat filled;
  BicubicHoleFiller().compute(depth, filled);
  EXPECT_EQ(kinect3d_test::nanCount(filled), 0);
  double worst = 0;
  for (int v = 24; v < 36; ++v)
    for (int u = 24; u < 36; ++u)
      worst = std::max(worst, double(std::abs(filled.at<float>(v, u) - truth.at<float>(v, u))));
  EXPECT_LT(worst, 0.05);  // pull-push is smooth, not exact: within 5 pixels' slope
  EXPECT_FLOAT_EQ(filled.at<float>(2, 2), truth.at<float>(2, 2));  // valid pixels unchanged
}

}  // namespace
}  // namespace kinect3d
