#include "kinect3d_denoise/normalized_canny.h"

#include <gtest/gtest.h>

namespace kinect3d {
namespace {

// A vertical step of `height` at column 20 of a 40 x 30 image.
cv::Mat step(float height, float base = 0.f) {
  cv::Mat m(30, 40, CV_32FC1, cv::Scalar(base));
  m.colRange(20, 40).setTo(base + height);
  return m;
}

int edgeColumnsNear(const cv::Mat& edges, int col) {
  return cv::countNonZero(edges.colRange(col - 1, col + 1).rowRange(2, 28));
}

TEST(NormalizedCanny, FindsStepOnTheStepColumn) {
  cv::Mat edges;
  normalizedCanny(step(1.f), NormalizedCannyParams(), edges);
  EXPECT_GE(edgeColumnsNear(edges, 20), 26);              // one continuous line along the step
  EXPECT_EQ(cv::countNonZero(edges.colRange(0, 17)), 0);  // nothing elsewhere
  EXPECT_EQ(cv::countNonZero(edges.colRange(23, 40)), 0);
}

TEST(NormalizedCanny, ThresholdsAreFractionsOfTheStrongestEdge) {
  // A step of 1 next to one of 100: at 1% of the maximum the small one is found; scaling the whole
  // image by 1000 changes nothing (MATLAB's normalisation).
  cv::Mat image = step(1.f);
  image.colRange(30, 40) += 100.f;
  NormalizedCannyParams params;
  params.low_threshold = 0.002;
  params.high_threshold = 0.005;
  cv::Mat a, b;
  normalizedCanny(image, params, a);
  normalizedCanny(image * 1000.f, params, b);
  EXPECT_GE(edgeColumnsNear(a, 20), 26);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  params.high_threshold = 0.1;  // 1% step below 10% of the maximum: gone
  params.low_threshold = 0.05;
  normalizedCanny(image, params, a);
  EXPECT_EQ(edgeColumnsNear(a, 20), 0);
  EXPECT_GE(edgeColumnsNear(a, 30), 26);
}

TEST(NormalizedCanny, GainLowersTheThresholdsLocally) {
  cv::Mat image = step(1.f);
  image.colRange(30, 40) += 100.f;
  NormalizedCannyParams params;  // 0.01 / 0.1: the 1% step is not an edge ...
  cv::Mat edges;
  normalizedCanny(image, params, edges);
  EXPECT_EQ(edgeColumnsNear(edges, 20), 0);
  cv::Mat gain(image.size(), CV_32FC1, cv::Scalar(1.f));
  gain.colRange(15, 25).setTo(20.f);  // ... until its neighbourhood's thresholds are 20x lower
  normalizedCanny(image, params, edges, gain);
  EXPECT_GE(edgeColumnsNear(edges, 20), 26);
  EXPECT_GE(edgeColumnsNear(edges, 30), 26);  // the strong edge is unaffected
}

}  // namespace
}  // namespace kinect3d
