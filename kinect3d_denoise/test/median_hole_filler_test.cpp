#include "kinect3d_denoise/median_hole_filler.h"

#include <cmath>

#include <gtest/gtest.h>

#include "nan_mask.h"

namespace kinect3d {
namespace {

TEST(MedianHoleFiller, FillsEveryHoleAndKeepsValidPixels) {
  cv::Mat depth(40, 40, CV_32FC1, cv::Scalar(1.f));
  depth.colRange(20, 40).setTo(2.f);
  depth.at<float>(5, 5) = 7.f;  // an outlier next to the hole does not win the median
  depth(cv::Rect(4, 6, 10, 10)).setTo(std::nanf(""));
  depth(cv::Rect(25, 25, 8, 8)).setTo(std::nanf(""));
  cv::Mat filled;
  MedianHoleFiller().compute(depth, filled);
  EXPECT_EQ(kinect3d_test::nanCount(filled), 0);
  EXPECT_FLOAT_EQ(filled.at<float>(10, 8), 1.f);
  EXPECT_FLOAT_EQ(filled.at<float>(28, 28), 2.f);
  EXPECT_FLOAT_EQ(filled.at<float>(5, 5), 7.f);
}

TEST(MedianHoleFiller, RespectsTheRegion) {
  cv::Mat depth(20, 20, CV_32FC1, cv::Scalar(1.f));
  depth(cv::Rect(2, 2, 16, 16)).setTo(std::nanf(""));
  cv::Mat region = cv::Mat::zeros(depth.size(), CV_8UC1);
  region.rowRange(0, 10).setTo(255);
  cv::Mat filled;
  MedianHoleFiller().compute(depth, filled, region);
  EXPECT_FLOAT_EQ(filled.at<float>(5, 5), 1.f);
  EXPECT_TRUE(std::isnan(filled.at<float>(15, 5)));
}

}  // namespace
}  // namespace kinect3d
