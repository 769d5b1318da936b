#include "kinect3d_registration/sift_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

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
  for (size_t i = 0; i < m.size(); ++i) {
    // Millimetres at 0.8 m, more for keypoints of a coarser scale (PairSigmaGrowsWithTheKeypointScale).
    const double scale = std::max(matcher.localisationScale(fb, m.source_keypoint[i]),
                                  matcher.localisationScale(fa, m.target_keypoint[i]));
    EXPECT_GT(m.sigma[i], 0.001);
    EXPECT_LT(m.sigma[i], 0.005 * scale);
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

TEST(SiftFeatureMatcher, PairSigmaGrowsWithTheKeypointScale) {
  // A keypoint of a coarse octave is located on a coarse grid (and, on a curved shaded surface, off
  // its surface point): its pairs are given a larger sigma, and so less weight in the fine step.
  TurntableScene scene;
  const RGBDFrame a = kinect3d_test::renderTurntableView(scene, 0.0, 0);
  const RGBDFrame b = kinect3d_test::renderTurntableView(scene, 24.0, 1);
  const SiftFeatureMatcher matcher;
  SiftFeatures fa, fb;
  matcher.extract(a, fa);
  matcher.extract(b, fb);
  FeatureMatches m;
  matcher.match(fb, fa, m);
  ASSERT_GE(m.size(), 30u);
  const DepthNoiseModel& noise = matcher.parameters().noise;
  const double f = 0.5 * (fa.focal_px + fb.focal_px);
  int coarse = 0;
  for (size_t i = 0; i < m.size(); ++i) {
    const int s = m.source_keypoint[i], t = m.target_keypoint[i];
    const double scale_s = matcher.localisationScale(fb, s), scale_t = matcher.localisationScale(fa, t);
    EXPECT_NEAR(scale_s, std::max(1.0, fb.keypoints[s].size / (2.0 * matcher.parameters().sigma)), 1e-9);
    const double at_pixel = noise.pairSigma(m.source[i].z(), m.target[i].z(), f, fb.incidence[s], fa.incidence[t]);
    EXPECT_NEAR(
        m.sigma[i],
        noise.pairSigma(m.source[i].z(), m.target[i].z(), f, fb.incidence[s], fa.incidence[t], scale_s, scale_t),
        1e-12);
    if (std::max(scale_s, scale_t) > 2.0) {
      ++coarse;
      EXPECT_GT(m.sigma[i], 1.1 * at_pixel);
    }
  }
  EXPECT_GT(coarse, 0);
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

namespace {

/// A grey view of a flat face at 0.8 m with dark Gaussian blobs (sigma 2.5 px) whose centres sit at
/// known sub-pixel positions (pixel centres at integer coordinates, as CameraIntrinsics::backProject).
RGBDFrame blobView(const std::vector<cv::Point2d>& centres) {
  RGBDFrame frame;
  frame.intrinsics = CameraIntrinsics::kinect1();
  frame.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.8f));
  frame.mask = cv::Mat(480, 640, CV_8UC1, cv::Scalar(255));
  cv::Mat grey(480, 640, CV_64FC1, cv::Scalar(170.0));
  constexpr double sigma = 2.5;
  for (const cv::Point2d& c : centres)
    for (int v = std::max(0, static_cast<int>(c.y) - 12); v <= std::min(479, static_cast<int>(c.y) + 12); ++v)
      for (int u = std::max(0, static_cast<int>(c.x) - 12); u <= std::min(639, static_cast<int>(c.x) + 12); ++u)
        grey.at<double>(v, u) -=
            140.0 * std::exp(-((u - c.x) * (u - c.x) + (v - c.y) * (v - c.y)) / (2 * sigma * sigma));
  cv::Mat grey8;
  grey.convertTo(grey8, CV_8UC1);
  cv::cvtColor(grey8, frame.rgb, cv::COLOR_GRAY2RGB);
  return frame;
}

/// Mean offset (x, y) of the keypoint nearest to each blob centre, over the blobs found within 1 px.
cv::Point2d meanKeypointOffset(const SiftFeatures& f, const std::vector<cv::Point2d>& centres, int& found) {
  cv::Point2d sum(0, 0);
  found = 0;
  for (const cv::Point2d& c : centres) {
    double best = 1.0;
    cv::Point2d offset;
    for (const cv::KeyPoint& kp : f.keypoints) {
      const cv::Point2d d(kp.pt.x - c.x, kp.pt.y - c.y);
      if (std::hypot(d.x, d.y) < best) {
        best = std::hypot(d.x, d.y);
        offset = d;
      }
    }
    if (best < 1.0) {
      sum += offset;
      ++found;
    }
  }
  return found ? sum / found : sum;
}

}  // namespace

TEST(SiftFeatureMatcher, KeypointsSitAtTheBlobCentresToAFewHundredthsOfAPixel) {
  // OpenCV 4.6's SIFT reports keypoints +0.25 px off in x and y (opencv/opencv#23123); extract()
  // corrects that. 25 blobs at sub-pixel offsets 0, 0.2, ..., 0.8 in x and y, so that the quadratic
  // interpolation's own error averages out and the mean shows the bias (measured: -0.002 px corrected,
  // +0.248 px uncorrected; on the 1.7x enlarged small object -0.003 and +0.130 px).
  std::vector<cv::Point2d> centres;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) centres.emplace_back(160.0 + 70 * i + 0.2 * j, 100.0 + 60 * j + 0.2 * i);
  const RGBDFrame frame = blobView(centres);
  SiftMatcherParameters p;
  p.min_object_size_px = 0.0;
  SiftFeatures f;
  SiftFeatureMatcher(p).extract(frame, f);
  int found = 0;
  const cv::Point2d mean = meanKeypointOffset(f, centres, found);
  ASSERT_GE(found, 20);
  EXPECT_NEAR(mean.x, 0.0, 0.05);
  EXPECT_NEAR(mean.y, 0.0, 0.05);
  // The 3D points are back-projected from the corrected pixels.
  for (size_t i = 0; i < f.size(); ++i) {
    const Eigen::Vector3f expected = frame.intrinsics.backProject(f.keypoints[i].pt.x, f.keypoints[i].pt.y, 0.8f);
    EXPECT_LT((f.points[i] - expected).norm(), 1e-5f);
  }

  // A small object (mask 70x70 pixels) is detected on an enlarged image: the correction applies in that
  // image's pixels, before the keypoints are mapped back, and leaves no bias either.
  std::vector<cv::Point2d> small;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) small.emplace_back(300.0 + 20 * i + 0.3 * j, 220.0 + 20 * j + 0.3 * i);
  RGBDFrame small_frame = blobView(small);
  small_frame.mask.setTo(0);
  small_frame.mask(cv::Rect(285, 205, 70, 70)).setTo(255);
  SiftFeatureMatcher().extract(small_frame, f);  // default: min_object_size_px 120 > 70, enlarged 1.7x
  const cv::Point2d small_mean = meanKeypointOffset(f, small, found);
  ASSERT_GE(found, 7);
  EXPECT_NEAR(small_mean.x, 0.0, 0.05);
  EXPECT_NEAR(small_mean.y, 0.0, 0.05);
}

TEST(SiftFeatureMatcher, KeypointsOnTheObjectsOutlineAreDropped) {
  // A plain square face (its corners and sides are SIFT structure: the outline) with two dark marks near its
  // centre, on a darker background outside the mask.
  RGBDFrame frame = blobView({{300.0, 240.0}, {340.0, 240.0}});
  const cv::Rect face(250, 170, 140, 140);
  frame.mask.setTo(0);
  frame.mask(face).setTo(255);
  frame.rgb.setTo(cv::Scalar(60, 60, 60), frame.mask == 0);
  cv::Mat distance;
  cv::distanceTransform(frame.mask > 0, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  auto outlineSizes = [&](const cv::KeyPoint& kp) {
    return distance.at<float>(static_cast<int>(std::lround(kp.pt.y)), static_cast<int>(std::lround(kp.pt.x))) / kp.size;
  };
  SiftMatcherParameters keep;
  keep.min_object_size_px = 0.0;
  keep.min_outline_distance_sizes = 0.0;
  SiftFeatures all;
  SiftFeatureMatcher(keep).extract(frame, all);
  const auto on_outline = std::count_if(all.keypoints.begin(), all.keypoints.end(),
                                        [&](const cv::KeyPoint& kp) { return outlineSizes(kp) < 1.0; });
  ASSERT_GT(on_outline, 0) << "the scene has no outline keypoints to drop";

  SiftMatcherParameters p = keep;
  p.min_outline_distance_sizes = SiftMatcherParameters().min_outline_distance_sizes;
  ASSERT_EQ(p.min_outline_distance_sizes, 1.0);
  SiftFeatures f;
  SiftFeatureMatcher(p).extract(frame, f);
  for (const cv::KeyPoint& kp : f.keypoints) EXPECT_GE(outlineSizes(kp), 1.0) << kp.pt << " size " << kp.size;
  EXPECT_EQ(f.size() + on_outline, all.size());
  int found = 0;
  meanKeypointOffset(f, {{300.0, 240.0}, {340.0, 240.0}}, found);
  EXPECT_EQ(found, 2);  // the marks on the face stay
}
