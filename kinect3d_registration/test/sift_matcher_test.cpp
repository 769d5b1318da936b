#include "kinect3d_registration/sift_matcher.h"

#include <gtest/gtest.h>

#include "synthetic_turntable.h"

using namespace kinect3d;
using kinect3d_test::TurntableScene;

namespace {

/// Fraction of matches whose source point, moved by the ground truth, lands within `tolerance` of its target.
double correctFraction(const FeatureMatches& m, const Eigen::Matrix4d& source_to_target, double tolerance) {
  int ok = 0;
  for (size_t i = 0; i < m.size(); ++i) {
    const Eigen::Vector3d p =
        source_to_target.topLeftCorner<3, 3>() * m.source[i].cast<double>() + source_to_target.topRightCorner<3, 1>();
    ok += (p - m.target[i].cast<double>()).norm() < tolerance;
  }
  return m.size() ? static_cast<double>(ok) / m.size() : 0.0;
}

}  // namespace

TEST(SiftFeatureMatcher, TexturedViews24DegreesApartGiveMostlyCorrectMatches) {
  TurntableScene scene;
  const RGBDFrame a = kinect3d_test::renderTurntableView(scene, 0.0, 0);
  const RGBDFrame b = kinect3d_test::renderTurntableView(scene, 24.0, 1);
  SiftFeatureMatcher matcher;
  SiftFeatures fa, fb;
  matcher.extract(a, fa);
  matcher.extract(b, fb);
  ASSERT_GT(fa.size(), 50u);
  FeatureMatches m;
  matcher.match(fb, fa, m);
  EXPECT_GE(m.size(), 30u);
  EXPECT_GT(correctFraction(m, scene.pose(24.0), 0.01), 0.8);
  for (double s : m.sigma) {
    EXPECT_GT(s, 0.001);
    EXPECT_LT(s, 0.005);
  }
}

TEST(SiftFeatureMatcher, KeypointsHaveDepthInsideTheMask) {
  TurntableScene scene;
  const RGBDFrame a = kinect3d_test::renderTurntableView(scene, 0.0);
  SiftFeatures f;
  SiftFeatureMatcher().extract(a, f);
  ASSERT_GT(f.size(), 0u);
  for (size_t i = 0; i < f.size(); ++i) {
    const int u = static_cast<int>(std::lround(f.keypoints[i].pt.x)),
              v = static_cast<int>(std::lround(f.keypoints[i].pt.y));
    EXPECT_EQ(a.mask.at<uint8_t>(v, u), 255);
    EXPECT_NEAR(f.points[i].z(), a.depth.at<float>(v, u), 0.01);
  }
}

TEST(SiftFeatureMatcher, MutualConsistencyOnlyRemovesMatches) {
  TurntableScene scene;
  const RGBDFrame a = kinect3d_test::renderTurntableView(scene, 0.0, 0);
  const RGBDFrame b = kinect3d_test::renderTurntableView(scene, 24.0, 1);
  SiftMatcherParameters one_way;
  one_way.mutual = false;
  SiftFeatures fa, fb;
  SiftFeatureMatcher().extract(a, fa);
  SiftFeatureMatcher().extract(b, fb);
  FeatureMatches mutual, forward;
  SiftFeatureMatcher().match(fb, fa, mutual);
  SiftFeatureMatcher(one_way).match(fb, fa, forward);
  EXPECT_LE(mutual.size(), forward.size());
  EXPECT_GE(correctFraction(mutual, scene.pose(24.0), 0.01), correctFraction(forward, scene.pose(24.0), 0.01));
}

TEST(SiftFeatureMatcher, NoColourOrNoTextureGivesNoUsableMatches) {
  TurntableScene scene;
  scene.textured = false;
  RGBDFrame a = kinect3d_test::renderTurntableView(scene, 0.0, 0);
  const RGBDFrame b = kinect3d_test::renderTurntableView(scene, 24.0, 1);
  SiftFeatures fa, fb;
  SiftFeatureMatcher().extract(a, fa);
  SiftFeatureMatcher().extract(b, fb);
  FeatureMatches m;
  SiftFeatureMatcher().match(fb, fa, m);
  EXPECT_LT(m.size(), 12u);  // below IncrementalRegistration's min_sift_inliers
  a.rgb.release();
  SiftFeatureMatcher().extract(a, fa);
  EXPECT_EQ(fa.size(), 0u);
}
