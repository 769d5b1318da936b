#include "kinect3d_denoise/noisy_depth_edge_detector.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kinect3d {
namespace {

TEST(NoisyDepthEdges, StepIsAnEdgeAndASpikeIsNot) {
  cv::Mat depth(40, 40, CV_32FC1, cv::Scalar(1.0f));
  depth.colRange(20, 40).setTo(1.5f);
  depth.at<float>(10, 8) = 3.0f;  // a single-pixel spike: the 5x5 median removes it
  cv::Mat edges;
  NoisyDepthEdgeDetector().compute(depth, edges);
  EXPECT_GE(cv::countNonZero(edges.colRange(19, 21).rowRange(3, 37)), 34);
  EXPECT_EQ(cv::countNonZero(edges(cv::Rect(4, 6, 9, 9))), 0);
}

TEST(NoisyDepthEdges, HolesAreZeroSoTheirRimIsAnEdge) {
  // 4.2.2: holes give "false edges around the perimeter of the hole" for 4.2.3 to remove.
  cv::Mat depth(40, 40, CV_32FC1, cv::Scalar(1.0f));
  depth(cv::Rect(15, 15, 10, 10)).setTo(std::nanf(""));
  cv::Mat edges;
  NoisyDepthEdgeDetector().compute(depth, edges);
  EXPECT_GT(cv::countNonZero(edges(cv::Rect(12, 12, 16, 16))), 20);
  EXPECT_EQ(cv::countNonZero(edges(cv::Rect(0, 0, 8, 40))), 0);
}

}  // namespace
}  // namespace kinect3d
