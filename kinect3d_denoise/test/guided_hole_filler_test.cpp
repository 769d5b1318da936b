#include "kinect3d_denoise/guided_hole_filler.h"

#include <cmath>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include "nan_mask.h"

namespace kinect3d {
namespace {

TEST(GuidedHoleFiller, FillsHolesAndKeepsAConstantConstant) {
  cv::Mat depth(50, 50, CV_32FC1, cv::Scalar(1.25f));
  cv::Mat rgb(50, 50, CV_8UC3, cv::Scalar(90, 120, 150));
  cv::circle(rgb, cv::Point(25, 25), 8, cv::Scalar(10, 200, 30), cv::FILLED);  // texture: no effect on a constant
  depth(cv::Rect(10, 10, 20, 20)).setTo(std::nanf(""));
  cv::Mat filled;
  GuidedHoleFiller().compute(rgb, depth, filled);
  EXPECT_EQ(kinect3d_test::nanCount(filled), 0);
  for (int v = 0; v < 50; v += 7)
    for (int u = 0; u < 50; u += 7) EXPECT_NEAR(filled.at<float>(v, u), 1.25f, 1e-3f);
}

}  // namespace
}  // namespace kinect3d
