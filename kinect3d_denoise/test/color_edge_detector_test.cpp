#include "kinect3d_denoise/color_edge_detector.h"

#include <gtest/gtest.h>

namespace kinect3d {
namespace {

// Two colours side by side at column 40 that differ by 4 grey levels (a faint edge), plus a strong
// black/white edge at column 60 so the faint one is below the global thresholds.
cv::Mat faintAndStrong() {
  cv::Mat rgb(60, 80, CV_8UC3, cv::Scalar(120, 120, 120));
  rgb.colRange(40, 80).setTo(cv::Scalar(124, 124, 124));
  rgb.colRange(60, 80).setTo(cv::Scalar(255, 255, 255));
  rgb.colRange(0, 10).setTo(cv::Scalar(0, 0, 0));
  return rgb;
}

TEST(ColorEdges, FaintEdgeIsFoundInsideAHoleOnly) {
  const cv::Mat rgb = faintAndStrong();
  cv::Mat no_holes, edges;
  ColorEdgeDetector().compute(rgb, cv::Mat(), no_holes);
  EXPECT_EQ(cv::countNonZero(no_holes.colRange(38, 42)), 0);  // 4/255 is under 1% of the strongest edge
  EXPECT_GT(cv::countNonZero(no_holes.colRange(58, 62)), 50);

  // A depth hole over the upper half of the faint edge: its low colour variance lowers the
  // thresholds there (4.2.1), so the faint edge is found inside the hole (and, by hysteresis, its
  // continuation above the low threshold), while no new edge appears elsewhere.
  cv::Mat holes = cv::Mat::zeros(rgb.size(), CV_8UC1);
  holes(cv::Rect(30, 5, 20, 20)).setTo(255);
  ColorEdgeDetector().compute(rgb, holes, edges);
  EXPECT_GE(cv::countNonZero(edges(cv::Rect(38, 7, 4, 16))), 14);
  EXPECT_EQ(cv::countNonZero(edges(cv::Rect(12, 0, 24, 60))), cv::countNonZero(no_holes(cv::Rect(12, 0, 24, 60))));

  ColorEdgeParams fixed;
  fixed.adaptive_in_holes = false;
  ColorEdgeDetector(fixed).compute(rgb, holes, edges);
  EXPECT_EQ(cv::countNonZero(edges.colRange(38, 42)), 0);
}

TEST(ColorEdges, HoleMaskIsLeftAsItWas) {
  // The hole regions are dilated for the variance (hole_region_dilation); that must not write into
  // the caller's mask, which the clean-edge step uses afterwards as I of Eq. 4.1 and for J.
  const cv::Mat rgb = faintAndStrong();
  cv::Mat holes = cv::Mat::zeros(rgb.size(), CV_8UC1);
  holes(cv::Rect(30, 5, 20, 20)).setTo(255);
  const cv::Mat before = holes.clone();
  cv::Mat edges;
  ColorEdgeDetector().compute(rgb, holes, edges);
  EXPECT_EQ(cv::countNonZero(holes != before), 0);
}

}  // namespace
}  // namespace kinect3d
