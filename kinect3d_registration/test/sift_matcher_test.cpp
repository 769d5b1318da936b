#include "kinect3d_registration/sift_matcher.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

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

TEST(SiftFeatureMatcher, KeypointDepthFitsASlantedPlaneWithItsIncidenceButRejectsADepthStep) {
  RGBDFrame frame;
  frame.intrinsics = CameraIntrinsics::kinect1();
  frame.depth = cv::Mat(480, 640, CV_32FC1);
  // A face slanted 70 degrees off the line of sight: ~4 mm of depth per pixel at 0.8 m.
  const float slope = 0.8f / 525.0f * std::tan(70.0f * static_cast<float>(M_PI) / 180.0f);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) frame.depth.at<float>(v, u) = 0.8f + slope * (u - 320);
  double depth = 0.0, incidence = 0.0;
  ASSERT_TRUE(keypointDepth(frame, 320.3f, 240.0f, 0.003f, depth, &incidence));
  EXPECT_NEAR(depth, 0.8 + slope * 0.3, 1e-4);
  EXPECT_NEAR(incidence, std::cos(70.0 * M_PI / 180.0), 0.01);
  frame.depth.setTo(0.8f);  // facing the camera
  ASSERT_TRUE(keypointDepth(frame, 320.0f, 240.0f, 0.003f, depth, &incidence));
  EXPECT_NEAR(incidence, 1.0, 1e-6);
  // A 2 cm step through the window (an occluding edge) is no surface.
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) frame.depth.at<float>(v, u) = u < 320 ? 0.8f : 0.82f;
  EXPECT_FALSE(keypointDepth(frame, 320.0f, 240.0f, 0.003f, depth));
  frame.depth.at<float>(240, 321) = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u)
      if (!(u == 321 && v == 240)) frame.depth.at<float>(v, u) = 0.8f;
  EXPECT_FALSE(keypointDepth(frame, 320.0f, 240.0f, 0.003f, depth));
}

TEST(SiftFeatureMatcher, GuidedMatchingFindsMoreCorrectMatchesAtAGrazingTurnAndNoneWithAWrongPrediction) {
  // A box turned so that a face goes from 60 to 30 degrees off the line of sight.
  TurntableScene scene;
  scene.shape = kinect3d_test::Shape::kBox;
  const RGBDFrame a = kinect3d_test::renderTurntableView(scene, 20.0, 0);
  const RGBDFrame b = kinect3d_test::renderTurntableView(scene, 50.0, 1);
  const Eigen::Matrix4d b_to_a = scene.pose(20.0).inverse() * scene.pose(50.0);
  SiftFeatureMatcher matcher;
  SiftFeatures fa, fb;
  matcher.extract(a, fa);
  matcher.extract(b, fb);
  FeatureMatches global, guided;
  matcher.match(fb, fa, global);
  // The prediction of a turntable: the true motion off by 1 degree.
  Eigen::Matrix4d predicted = b_to_a;
  predicted.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(M_PI / 180.0, scene.axis()).toRotationMatrix() * b_to_a.topLeftCorner<3, 3>();
  matcher.matchGuided(fb, fa, predicted, guided);
  const double correct_global = correctFraction(global, b_to_a, 0.01) * global.size();
  const double correct_guided = correctFraction(guided, b_to_a, 0.01) * guided.size();
  EXPECT_GT(correct_guided, correct_global);
  EXPECT_GT(correctFraction(guided, b_to_a, 0.01), 0.8);
  // The measured points are kept: pairs are those of the two views, not the prediction's.
  for (size_t i = 0; i < guided.size(); ++i) {
    EXPECT_EQ(guided.source[i], fb.points[guided.source_keypoint[i]]);
    EXPECT_EQ(guided.target[i], fa.points[guided.target_keypoint[i]]);
  }
  // A prediction 10 cm away offers only wrong candidates: a few chance matches, far fewer than the
  // minimum of inliers the coarse step needs, and none correct.
  Eigen::Matrix4d far = b_to_a;
  far(0, 3) += 0.1;
  matcher.matchGuided(fb, fa, far, guided);
  EXPECT_LT(guided.size(), 12u);
  EXPECT_EQ(correctFraction(guided, b_to_a, 0.01), 0.0);
}

TEST(SiftFeatureMatcher, SmallObjectImageIsEnlargedForDetectionAndKeypointsMapBack) {
  // At 1.3 m the cylinder covers ~50 pixels across: enlarged detection finds more correct matches, and
  // the keypoints come back in the frame's own pixels (inside the mask, at the depth there).
  TurntableScene scene;
  scene.distance = 1.3;
  const RGBDFrame a = kinect3d_test::renderTurntableView(scene, 0.0, 0);
  const RGBDFrame b = kinect3d_test::renderTurntableView(scene, 24.0, 1);
  SiftMatcherParameters plain;
  plain.min_object_size_px = 0.0;
  auto correct_matches = [&](const SiftMatcherParameters& p, SiftFeatures& fa) {
    SiftFeatureMatcher matcher(p);
    SiftFeatures fb;
    matcher.extract(a, fa);
    matcher.extract(b, fb);
    FeatureMatches m;
    matcher.match(fb, fa, m);
    return correctFraction(m, scene.pose(24.0), 0.01) * m.size();
  };
  SiftFeatures plain_features, enlarged_features;
  const double plain_correct = correct_matches(plain, plain_features);
  const double enlarged_correct = correct_matches(SiftMatcherParameters{}, enlarged_features);
  EXPECT_GT(enlarged_features.size(), plain_features.size());
  EXPECT_GT(enlarged_correct, plain_correct);
  for (size_t i = 0; i < enlarged_features.size(); ++i) {
    const int u = static_cast<int>(std::lround(enlarged_features.keypoints[i].pt.x)),
              v = static_cast<int>(std::lround(enlarged_features.keypoints[i].pt.y));
    EXPECT_EQ(a.mask.at<uint8_t>(v, u), 255);
    EXPECT_NEAR(enlarged_features.points[i].z(), a.depth.at<float>(v, u), 0.02);
  }
}
