#include "kinect3d_modeling/view_samples.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace kinect3d {
namespace {

// A 120 x 100 frame: a plane at `near` (left half) in front of a plane at `far` (right half), optionally with
// one column of flying pixels half-way between the two at the step.
RGBDFrame stepFrame(float near, float far, bool flying) {
  RGBDFrame f;
  f.intrinsics = CameraIntrinsics::kinect1();
  f.intrinsics.width = 120, f.intrinsics.height = 100, f.intrinsics.cx = 59.5, f.intrinsics.cy = 49.5;
  f.depth = cv::Mat(100, 120, CV_32F, cv::Scalar(far));
  f.depth.colRange(0, 60).setTo(near);
  if (flying) f.depth.col(60).setTo(0.5f * (near + far));
  return f;
}

TEST(ViewSampler, RemovesAFlyingPixelBetweenTwoDepthsAndKeepsTheSurfaces) {
  const RGBDFrame f = stepFrame(0.7f, 0.9f, true);
  ViewSamples s;
  ViewSampler().compute(f, s);
  for (int v = 10; v < 90; ++v) {
    EXPECT_FALSE(s.depth.at<float>(v, 60) > 0) << "flying pixel kept at row " << v;
    EXPECT_TRUE(s.depth.at<float>(v, 30) > 0);
    EXPECT_TRUE(s.depth.at<float>(v, 90) > 0);
  }
  EXPECT_GE(s.removed_edges, 80u);
}

TEST(ViewSampler, ASmoothSlopeIsNotAnEdge) {
  RGBDFrame f = stepFrame(0.7f, 0.7f, false);
  for (int u = 0; u < 120; ++u) f.depth.col(u).setTo(0.7f + 0.002f * u);  // 60 degrees from the ray
  ViewSamples s;
  ViewSampler().compute(f, s);
  EXPECT_EQ(s.removed_edges, 0u);
  EXPECT_TRUE(s.depth.at<float>(50, 60) > 0);
}

TEST(ViewSampler, AFarOrGrazingReadingWeighsLessThanANearFrontalOne) {
  ViewSamples near, far, slanted;
  ViewSampler().compute(stepFrame(0.6f, 0.6f, false), near);
  ViewSampler().compute(stepFrame(1.2f, 1.2f, false), far);
  RGBDFrame s = stepFrame(0.6f, 0.6f, false);
  for (int u = 0; u < 120; ++u) s.depth.col(u).setTo(0.6f + 0.0025f * u);
  ViewSampler().compute(s, slanted);
  const float w_near = near.weight.at<float>(50, 60), w_far = far.weight.at<float>(50, 60);
  const float w_slanted = slanted.weight.at<float>(50, 60);
  EXPECT_GT(w_near, 0.f);
  EXPECT_GT(w_near, 1.5f * w_far);
  EXPECT_GT(w_near, 1.2f * w_slanted);
  // Normals face the camera: a frontal plane's is (0, 0, -1).
  EXPECT_NEAR(near.normals.at<cv::Vec3f>(50, 60)[2], -1.f, 1e-3f);
}

TEST(ViewSampler, ASuperResolvedViewCarriesTheInformationOfTheSensorsView) {
  // The same plane at x1 and x2: each x2 pixel weighs a quarter, edges are tested one sensor pixel apart.
  RGBDFrame f1 = stepFrame(0.7f, 0.9f, false), f2;
  f2.intrinsics = f1.intrinsics.scaled(2);
  cv::resize(f1.depth, f2.depth, cv::Size(240, 200), 0, 0, cv::INTER_LINEAR);  // interpolates across the step
  f2.steps = {"superres_x2_bicubic"};
  EXPECT_EQ(superResolutionFactor(f2), 2);
  ViewSamples s1, s2;
  ViewSampler().compute(f1, s1);
  ViewSampler().compute(f2, s2);
  EXPECT_EQ(s2.factor, 2);
  EXPECT_NEAR(s2.focal_native, f1.intrinsics.fx, 1e-9);
  EXPECT_NEAR(4 * s2.weight.at<float>(100, 60), s1.weight.at<float>(50, 30), 0.02 * s1.weight.at<float>(50, 30));
  // The interpolated pixels across the step are removed, on both sides, two x2 pixels each.
  for (int u = 117; u <= 122; ++u) EXPECT_FALSE(s2.depth.at<float>(100, u) > 0) << u;
}

TEST(ViewSampler, ToCloudGivesOnePointAndWeightPerKeptPixel) {
  const RGBDFrame f = stepFrame(0.7f, 0.9f, true);
  ViewSamples s;
  ViewSampler().compute(f, s);
  ViewCloud c;
  std::vector<float> w;
  ViewSampler::toCloud(f, s, c, w);
  EXPECT_EQ(c.size(), static_cast<size_t>(cv::countNonZero(s.depth > 0)));
  EXPECT_EQ(w.size(), c.size());
  for (float x : w) ASSERT_GT(x, 0.f);
}

}  // namespace
}  // namespace kinect3d
