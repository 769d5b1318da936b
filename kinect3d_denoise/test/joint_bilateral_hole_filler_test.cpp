#include "kinect3d_denoise/joint_bilateral_hole_filler.h"

#include <cmath>

#include <gtest/gtest.h>

#include "nan_mask.h"

namespace kinect3d {
namespace {

TEST(JointBilateralHoleFiller, FillsLargeHolesAndFollowsColour) {
  cv::Mat depth(60, 60, CV_32FC1, cv::Scalar(1.f));
  depth.colRange(30, 60).setTo(2.f);
  cv::Mat rgb(60, 60, CV_8UC3, cv::Scalar(200, 30, 30));
  rgb.colRange(30, 60).setTo(cv::Scalar(30, 30, 200));
  depth(cv::Rect(15, 15, 30, 30)).setTo(std::nanf(""));  // larger than the filter: needs iterations
  cv::Mat filled;
  JointBilateralHoleFiller().compute(rgb, depth, filled);
  EXPECT_EQ(kinect3d_test::nanCount(filled), 0);
  EXPECT_NEAR(filled.at<float>(30, 20), 1.f, 0.02f);  // the colour guide keeps the sides apart
  EXPECT_NEAR(filled.at<float>(30, 40), 2.f, 0.02f);
}

}  // namespace
}  // namespace kinect3d
