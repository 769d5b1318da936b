#include "kinect3d_denoise/depth_edge_extractor.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kinect3d {
namespace {

const float kNaN = std::nanf("");

// A fronto-parallel scene, 80 x 80: background at 2 m, a foreground block at 1 m in columns
// 40..79 with its own colour; the colour image carries a texture edge (row 20, background only).
struct Scene {
  cv::Mat rgb, depth;
  Scene() : rgb(80, 80, CV_8UC3, cv::Scalar(40, 90, 160)), depth(80, 80, CV_32FC1, cv::Scalar(2.0f)) {
    rgb.colRange(40, 80).setTo(cv::Scalar(200, 170, 60));
    depth.colRange(40, 80).setTo(1.0f);
    rgb(cv::Rect(0, 20, 40, 3)).setTo(cv::Scalar(90, 40, 160));  // texture, no depth change
  }
};

DepthEdgeResult extract(const Scene& s) {
  DepthEdgeResult r;
  DepthEdgeExtractor().compute(s.rgb, s.depth, r);
  return r;
}

TEST(DepthEdgeExtractor, BoundaryAwayFromHolesIsKeptTextureIsNot) {
  const DepthEdgeResult r = extract(Scene());
  EXPECT_GE(cv::countNonZero(r.edges.colRange(39, 41).rowRange(2, 78)), 74);  // E1 (Eq. 4.1)
  EXPECT_EQ(cv::countNonZero(r.edges(cv::Rect(0, 15, 30, 15))), 0);           // texture: colour only
  EXPECT_EQ(cv::countNonZero(r.boundary_holes), 0);
}

TEST(DepthEdgeExtractor, HoleInAPlaneGivesNoEdges) {
  // A hole inside the background (random drop-out): its rim edges are false (Eq. 4.1 removes
  // them), the plane fits perfectly (J = 0, Eq. 4.5), so no colour edge inside it is used either.
  Scene s;
  s.depth(cv::Rect(6, 17, 8, 8)).setTo(kNaN);  // covers the texture edge at row 20
  const DepthEdgeResult r = extract(s);
  EXPECT_GT(cv::countNonZero(r.noisy_depth_edges(cv::Rect(3, 14, 14, 14))), 10);
  EXPECT_GT(cv::countNonZero(r.color_edges(cv::Rect(6, 17, 8, 8))), 4);
  EXPECT_EQ(cv::countNonZero(r.edges(cv::Rect(0, 10, 30, 22))), 0);
  EXPECT_EQ(cv::countNonZero(r.boundary_holes), 0);
}

TEST(DepthEdgeExtractor, BoundaryInsideAHoleComesFromTheColourImage) {
  // A shadow-like hole across the boundary (columns 34..45, rows 30..49): the depth image has no
  // edge there, only the hole's rim; the plane fit around the rim is poor (two depths), so the
  // hole is a boundary hole (J) and the colour edge at column 40 inside it becomes a depth edge.
  Scene s;
  s.depth(cv::Rect(34, 30, 12, 20)).setTo(kNaN);
  const DepthEdgeResult r = extract(s);
  EXPECT_GT(cv::countNonZero(r.boundary_holes(cv::Rect(34, 30, 12, 20))), 200);  // J covers the hole
  EXPECT_GE(cv::countNonZero(r.hole_color_edges(cv::Rect(39, 31, 2, 18))), 17);  // E2 (Eq. 4.6)
  EXPECT_GE(cv::countNonZero(r.edges(cv::Rect(39, 31, 2, 18))), 17);             // E = E1 + E2
  // The hole's rim (columns 34 and 45) is not an edge of E.
  EXPECT_EQ(cv::countNonZero(r.edges(cv::Rect(33, 32, 3, 16))), 0);
  EXPECT_EQ(cv::countNonZero(r.edges(cv::Rect(44, 32, 3, 16))), 0);
}

TEST(DepthEdgeExtractor, PlaneTestUsesQuantisationStepsForMetricDepth) {
  // A tilted plane at 1 m with Kinect quantisation (1 step = 2.85 mm) around a hole: flat within
  // quantisation, so not a boundary hole, although the raw variance in m^2 is tiny anyway; the
  // same plane with noise of several steps is flagged.
  Scene s;
  s.rgb.setTo(cv::Scalar(100, 100, 100));
  const double step = 2.85e-3;
  for (int v = 0; v < 80; ++v)
    for (int u = 0; u < 80; ++u)
      s.depth.at<float>(v, u) = static_cast<float>(std::round((1.0 + 0.002 * u) / step) * step);
  s.depth(cv::Rect(30, 30, 12, 12)).setTo(kNaN);
  EXPECT_EQ(cv::countNonZero(extract(s).boundary_holes), 0);
  cv::RNG rng(3);
  for (int v = 0; v < 80; ++v)
    for (int u = 0; u < 80; ++u)
      if (!std::isnan(s.depth.at<float>(v, u))) s.depth.at<float>(v, u) += static_cast<float>(rng.gaussian(3 * step));
  EXPECT_GT(cv::countNonZero(extract(s).boundary_holes), 0);
}

TEST(DepthEdgeExtractor, RejectsMismatchedImages) {
  cv::Mat edges;
  EXPECT_THROW(DepthEdgeExtractor().compute(cv::Mat(10, 10, CV_8UC3), cv::Mat(12, 10, CV_32FC1), edges),
               std::exception);
  EXPECT_THROW(DepthEdgeExtractor().compute(cv::Mat(), cv::Mat(10, 10, CV_16UC1), edges), std::exception);
}

}  // namespace
}  // namespace kinect3d
