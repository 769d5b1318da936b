#include "kinect3d_denoise/trilateral_hole_filler.h"

#include <cmath>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include "nan_mask.h"

namespace kinect3d {
namespace {

const float kNaN = std::nanf("");

TEST(TrilateralHoleFiller, HoleInAPlaneIsFilledWithThePlane) {
  cv::Mat depth(60, 60, CV_32FC1);
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 60; ++u) depth.at<float>(v, u) = 1.0f + 0.002f * u + 0.001f * v;
  const cv::Mat truth = depth.clone();
  depth(cv::Rect(20, 22, 15, 12)).setTo(kNaN);
  cv::Mat filled;
  TrilateralHoleFiller().compute(cv::Mat(), depth, cv::Mat(), filled);
  double max_error = 0;
  for (int v = 22; v < 34; ++v)
    for (int u = 20; u < 35; ++u)
      max_error = std::max(max_error, double(std::abs(filled.at<float>(v, u) - truth.at<float>(v, u))));
  // A weighted mean of a plane is exact on the plane's symmetric parts and off by at most a few
  // pixels' slope where the known pixels lie on one side only (0.003 m per pixel here).
  EXPECT_LT(max_error, 0.012);
  EXPECT_EQ(kinect3d_test::nanCount(filled), 0);  // no NaN left
}

TEST(TrilateralHoleFiller, EdgeAcrossAHoleStaysSharp) {
  // Depth 1 left of column 30, 2 right of it; a hole straddles the boundary; the clean edge E
  // (from the colour image in the pipeline) runs down column 30 through the hole.
  cv::Mat depth(60, 60, CV_32FC1, cv::Scalar(1.f));
  depth.colRange(30, 60).setTo(2.f);
  cv::Mat rgb(60, 60, CV_8UC3, cv::Scalar(200, 40, 40));
  rgb.colRange(30, 60).setTo(cv::Scalar(40, 40, 200));
  depth(cv::Rect(18, 15, 24, 30)).setTo(kNaN);
  cv::Mat edges = cv::Mat::zeros(depth.size(), CV_8UC1);
  edges.col(30).setTo(255);
  cv::Mat filled;
  TrilateralHoleFiller().compute(rgb, depth, edges, filled);
  for (int v = 15; v < 45; ++v) {
    for (int u = 18; u < 42; ++u) {
      ASSERT_FLOAT_EQ(filled.at<float>(v, u), u < 30 ? 1.f : 2.f) << "at (" << u << ", " << v << ")";
    }
  }
  // Without the edge the same hole is blurred across the boundary only where colour cannot tell.
  cv::Mat blurred;
  TrilateralHoleFiller().compute(cv::Mat(), depth, cv::Mat(), blurred);
  int mixed = 0;
  for (int v = 15; v < 45; ++v)
    for (int u = 18; u < 42; ++u) mixed += std::abs(blurred.at<float>(v, u) - (u < 30 ? 1.f : 2.f)) > 0.01f;
  EXPECT_GT(mixed, 20);
}

TEST(TrilateralHoleFiller, FillsFromThePerimeterInward) {
  // A hole whose left rim is known at depth 1 and whose right rim is known at depth 3, with no
  // edge: pixels near each rim take that rim's depth, the middle lies between.
  cv::Mat depth(40, 80, CV_32FC1, cv::Scalar(1.f));
  depth.colRange(40, 80).setTo(3.f);
  depth(cv::Rect(10, 5, 60, 30)).setTo(kNaN);
  cv::Mat filled;
  TrilateralHoleFiller().compute(cv::Mat(), depth, cv::Mat(), filled);
  EXPECT_NEAR(filled.at<float>(20, 11), 1.f, 0.05f);
  EXPECT_NEAR(filled.at<float>(20, 68), 3.f, 0.05f);
  EXPECT_GT(filled.at<float>(20, 40), 1.f);
  EXPECT_LT(filled.at<float>(20, 40), 3.f);
}

TEST(TrilateralHoleFiller, OnlyFillsInsideTheRegion) {
  cv::Mat depth(30, 30, CV_32FC1, cv::Scalar(1.5f));
  depth(cv::Rect(5, 5, 20, 20)).setTo(kNaN);
  cv::Mat region = cv::Mat::zeros(depth.size(), CV_8UC1);
  region(cv::Rect(0, 0, 15, 30)).setTo(255);
  cv::Mat filled;
  TrilateralHoleFiller().compute(cv::Mat(), depth, cv::Mat(), filled, region);
  EXPECT_FLOAT_EQ(filled.at<float>(15, 10), 1.5f);
  EXPECT_TRUE(std::isnan(filled.at<float>(15, 20)));
}

TEST(TrilateralHoleFiller, AnEnclosedRegionWithoutDepthIsStillFilled) {
  // A closed edge contour inside a hole: nothing known on its inside, so the second phase fills
  // it from the nearest pixels of similar colour.
  cv::Mat depth(40, 40, CV_32FC1, cv::Scalar(2.f));
  cv::Mat rgb(40, 40, CV_8UC3, cv::Scalar(100, 100, 100));
  depth(cv::Rect(10, 10, 20, 20)).setTo(kNaN);
  cv::Mat edges = cv::Mat::zeros(depth.size(), CV_8UC1);
  cv::rectangle(edges, cv::Rect(14, 14, 12, 12), cv::Scalar(255));
  cv::Mat filled;
  TrilateralHoleFiller().compute(rgb, depth, edges, filled);
  EXPECT_EQ(kinect3d_test::nanCount(filled), 0);
  EXPECT_FLOAT_EQ(filled.at<float>(20, 20), 2.f);
}

}  // namespace
}  // namespace kinect3d
