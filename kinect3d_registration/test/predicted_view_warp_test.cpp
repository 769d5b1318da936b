#include "kinect3d_registration/predicted_view_warp.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "kinect3d_capture/error.h"
#include "kinect3d_registration/sift_matcher.h"
#include "synthetic_turntable.h"

using namespace kinect3d;
using kinect3d_test::TurntableScene;

namespace {

/// Mean absolute colour difference (0-255) of two RGB images over `mask`.
double meanDifference(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::mean(diff, mask)[0] / 3.0 + cv::mean(diff, mask)[1] / 3.0 + cv::mean(diff, mask)[2] / 3.0;
}

}  // namespace

TEST(PredictedViewWarp, WarpingTheReferenceWithTheTruePoseReproducesTheCurrentImage) {
  TurntableScene scene;
  scene.shape = kinect3d_test::Shape::kBox;
  const RGBDFrame reference = kinect3d_test::renderTurntableView(scene, 20.0, 0);
  const RGBDFrame current = kinect3d_test::renderTurntableView(scene, 44.0, 1);
  const Eigen::Matrix4d current_to_reference = scene.pose(20.0).inverse() * scene.pose(44.0);
  RGBDFrame warped;
  cv::Mat reference_pixel;
  PredictedViewWarp().compute(current, reference, current_to_reference, warped, reference_pixel);
  const int valid = cv::countNonZero(warped.mask);
  ASSERT_GT(valid, cv::countNonZero(current.mask) / 2);  // most of the surface was seen by both
  // The warped reference looks like the current view; the unwarped reference does not.
  EXPECT_LT(meanDifference(warped.rgb, current.rgb, warped.mask),
            0.5 * meanDifference(reference.rgb, current.rgb, warped.mask));
  // Valid pixels only inside the current mask; their reference pixels lie inside the reference mask.
  for (int v = 0; v < warped.height(); ++v) {
    for (int u = 0; u < warped.width(); ++u) {
      if (!warped.mask.at<uint8_t>(v, u)) {
        EXPECT_LT(reference_pixel.at<cv::Vec2f>(v, u)[0], 0.0f);
        continue;
      }
      EXPECT_EQ(current.mask.at<uint8_t>(v, u), 255);
      const cv::Vec2f p = reference_pixel.at<cv::Vec2f>(v, u);
      EXPECT_EQ(reference.mask.at<uint8_t>(static_cast<int>(std::lround(p[1])), static_cast<int>(std::lround(p[0]))),
                255);
    }
  }
}

TEST(PredictedViewWarp, SurfaceTheReferenceDidNotSeeIsInvalid) {
  // Turned by 90 degrees, a box shows a face the reference saw edge-on or not at all.
  TurntableScene scene;
  scene.shape = kinect3d_test::Shape::kBox;
  const RGBDFrame reference = kinect3d_test::renderTurntableView(scene, 0.0, 0);
  const RGBDFrame current = kinect3d_test::renderTurntableView(scene, 90.0, 1);
  RGBDFrame warped;
  cv::Mat reference_pixel;
  PredictedViewWarp().compute(current, reference, scene.pose(0.0).inverse() * scene.pose(90.0), warped,
                              reference_pixel);
  EXPECT_LT(cv::countNonZero(warped.mask), cv::countNonZero(current.mask) * 0.6);
}

TEST(PredictedViewWarp, WarpedFeaturesCarryTheReferencesOwnPoints) {
  TurntableScene scene;
  scene.shape = kinect3d_test::Shape::kBox;
  const RGBDFrame reference = kinect3d_test::renderTurntableView(scene, 20.0, 0);
  const RGBDFrame current = kinect3d_test::renderTurntableView(scene, 50.0, 1);
  const Eigen::Matrix4d truth = scene.pose(20.0).inverse() * scene.pose(50.0);
  // The prediction is off by 5 degrees (~5 mm at the box's faces): the pairs must measure the true
  // motion, not the predicted one.
  Eigen::Matrix4d predicted = truth;
  predicted.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(5.0 * M_PI / 180.0, scene.axis()).toRotationMatrix() * truth.topLeftCorner<3, 3>();
  predicted.topRightCorner<3, 1>() = scene.centre() - predicted.topLeftCorner<3, 3>() * scene.centre();
  RGBDFrame warped;
  cv::Mat reference_pixel;
  PredictedViewWarp().compute(current, reference, predicted, warped, reference_pixel);
  SiftFeatureMatcher matcher;
  SiftFeatures warped_features, current_features;
  matcher.extractWarped(warped, reference_pixel, reference, warped_features);
  matcher.extract(current, current_features);
  FeatureMatches m;
  matcher.match(current_features, warped_features, m);
  ASSERT_GE(m.size(), 6u);
  auto median_residual = [&](const Eigen::Matrix4d& T) {
    std::vector<double> r;
    for (size_t i = 0; i < m.size(); ++i)
      r.push_back(
          (T.topLeftCorner<3, 3>() * m.source[i].cast<double>() + T.topRightCorner<3, 1>() - m.target[i].cast<double>())
              .norm());
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    return r[r.size() / 2];
  };
  EXPECT_LT(median_residual(truth), 0.003);
  EXPECT_LT(median_residual(truth), 0.5 * median_residual(predicted));
}

TEST(PredictedViewWarp, ReferenceWithoutColourThrows) {
  TurntableScene scene;
  RGBDFrame reference = kinect3d_test::renderTurntableView(scene, 0.0, 0);
  const RGBDFrame current = kinect3d_test::renderTurntableView(scene, 24.0, 1);
  reference.rgb.release();
  RGBDFrame warped;
  cv::Mat reference_pixel;
  EXPECT_THROW(PredictedViewWarp().compute(current, reference, Eigen::Matrix4d::Identity(), warped, reference_pixel),
               InputError);
}
