#include "kinect3d_capture/depth_sensor_model.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_capture/rgbd_frame.h"

namespace {

using kinect3d::DepthSensorModel;
using kinect3d::DepthSensorParams;
using kinect3d::DepthSensorType;
using kinect3d::RenderedImage;

/// A fronto-parallel wall at depth z, facing the camera, mid-grey.
RenderedImage wall(const kinect3d::CameraIntrinsics& k, float z) {
  RenderedImage r;
  r.depth = cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(z));
  r.rgb = cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(128, 128, 128));
  r.mesh_index = cv::Mat(k.height, k.width, CV_8UC1, cv::Scalar(0));
  r.cos_incidence = cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(1.0f));
  r.albedo = cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(0.5f));
  return r;
}

double nanFraction(const cv::Mat& depth, const cv::Rect& roi) {
  int n = 0;
  for (int v = roi.y; v < roi.y + roi.height; ++v) {
    for (int u = roi.x; u < roi.x + roi.width; ++u) n += std::isnan(depth.at<float>(v, u));
  }
  return static_cast<double>(n) / roi.area();
}

TEST(DepthSensorModel, Kinect1_ErrorStdFollowsSigmaOfZIncludingQuantisation) {
  const auto k = kinect3d::sensorIntrinsics(DepthSensorType::kKinect1);
  const DepthSensorModel model(DepthSensorType::kKinect1, k);
  for (const float z : {0.6f, 0.8f, 1.2f, 2.0f, 3.0f}) {
    cv::Mat depth, rgb;
    model.measure(wall(k, z), 11, &depth, &rgb);
    double sum = 0, sum_sq = 0;
    int n = 0;
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 0; u < depth.cols; ++u) {
        const float d = depth.at<float>(v, u);
        if (std::isnan(d)) continue;
        sum += d - z;
        sum_sq += (d - z) * (d - z);
        ++n;
      }
    }
    ASSERT_GT(n, depth.total() * 0.90) << "a plain wall has holes only in the registration border";
    const double mean = sum / n, std_dev = std::sqrt(sum_sq / n - mean * mean);
    EXPECT_NEAR(std_dev / kinect3d::kinect1AxialSigma(z), 1.0, 0.1) << "z = " << z;
    EXPECT_LT(std::abs(mean), 0.1 * kinect3d::kinect1AxialSigma(z)) << "z = " << z;
  }
}

TEST(DepthSensorModel, Kinect1_DepthLiesOnTheDisparityGrid) {
  const auto k = kinect3d::sensorIntrinsics(DepthSensorType::kKinect1);
  const DepthSensorParams p;
  const DepthSensorModel model(DepthSensorType::kKinect1, k, p);
  cv::Mat depth, rgb;
  model.measure(wall(k, 1.1f), 3, &depth, &rgb);
  std::set<long> levels;
  for (int v = 0; v < depth.rows; v += 7) {
    for (int u = 0; u < depth.cols; u += 7) {
      const float d = depth.at<float>(v, u);
      if (std::isnan(d)) continue;
      const double steps = 1.0 / (d * p.disparity_step);
      EXPECT_NEAR(steps, std::round(steps), 1e-3);
      levels.insert(std::lround(steps));
    }
  }
  EXPECT_GE(levels.size(), 3u) << "noise spans a few disparity levels";
  // Step between levels at 1.1 m is 2.85e-3 * 1.1^2 = 3.4 mm.
  EXPECT_NEAR(kinect3d::kinect1DepthStep(1.1), 3.45e-3, 1e-4);
}

TEST(DepthSensorModel, Kinect1_ShadowWidthFollowsTheProjectorBaseline) {
  const auto k = kinect3d::sensorIntrinsics(DepthSensorType::kKinect1);
  DepthSensorParams p;
  p.lateral_sigma_px = 0.0;  // measure the geometry alone
  p.edge_dropout_probability = 0.0;
  const DepthSensorModel model(DepthSensorType::kKinect1, k, p);
  RenderedImage scene = wall(k, 1.2f);
  const int left = 300, right = 400;
  scene.depth(cv::Rect(left, 0, right - left, k.height)).setTo(0.7f);  // a foreground slab
  cv::Mat depth, rgb;
  model.measure(scene, 5, &depth, &rgb);
  const double expected = k.fx * p.baseline * (1.0 / 0.7 - 1.0 / 1.2);  // ~23 px
  for (int v = 100; v < 400; v += 50) {
    int width = 0;
    for (int u = left - 1; u >= 0 && std::isnan(depth.at<float>(v, u)); --u) ++width;
    EXPECT_NEAR(width, expected, 1.5) << "row " << v;
    EXPECT_FALSE(std::isnan(depth.at<float>(v, right + 1))) << "no shadow on the projector's side";
  }
}

TEST(DepthSensorModel, Kinect1_RegistrationBorderHasNoDepth) {
  const auto k = kinect3d::sensorIntrinsics(DepthSensorType::kKinect1);
  const DepthSensorParams p;
  const DepthSensorModel model(DepthSensorType::kKinect1, k, p);
  cv::Mat depth, rgb;
  model.measure(wall(k, 1.0f), 4, &depth, &rgb);
  const int W = k.width, H = k.height;
  EXPECT_EQ(nanFraction(depth, cv::Rect(W - p.registration_border_right, 0, p.registration_border_right, H)), 1.0);
  EXPECT_EQ(nanFraction(depth, cv::Rect(0, 0, W, p.registration_border_top)), 1.0);
  EXPECT_EQ(nanFraction(depth, cv::Rect(0, H - p.registration_border_bottom, W, p.registration_border_bottom)), 1.0);
  const cv::Rect inside(p.registration_border_left, p.registration_border_top,
                        W - p.registration_border_left - p.registration_border_right,
                        H - p.registration_border_top - p.registration_border_bottom);
  EXPECT_LT(nanFraction(depth, inside), 0.001);
  EXPECT_NEAR(kinect3d::holeFraction(depth), 1.0 - inside.area() / static_cast<double>(W * H), 0.001);
}

TEST(DepthSensorModel, DropOutsOnDarkAndGrazingSurfacesOnly) {
  for (const auto type : {DepthSensorType::kKinect1, DepthSensorType::kKinect2}) {
    const auto k = kinect3d::sensorIntrinsics(type);
    const DepthSensorModel model(type, k);
    RenderedImage scene = wall(k, 1.0f);
    const cv::Rect dark(20, 20, 100, 100), grazing(200, 20, 100, 100), plain(20, 200, 100, 100);
    scene.albedo(dark).setTo(0.03f);
    scene.cos_incidence(grazing).setTo(std::cos(88.0 * M_PI / 180.0));
    cv::Mat depth, rgb;
    model.measure(scene, 9, &depth, &rgb);
    EXPECT_GT(nanFraction(depth, dark), 0.99) << kinect3d::toString(type);
    EXPECT_GT(nanFraction(depth, grazing), 0.99) << kinect3d::toString(type);
    EXPECT_LT(nanFraction(depth, plain), 0.01) << kinect3d::toString(type);
  }
}

TEST(DepthSensorModel, Kinect2_FlyingPixelsAtDepthEdgesNoShadows) {
  const auto k = kinect3d::sensorIntrinsics(DepthSensorType::kKinect2);
  const DepthSensorModel model(DepthSensorType::kKinect2, k);
  RenderedImage scene = wall(k, 1.5f);
  scene.depth(cv::Rect(200, 0, 100, k.height)).setTo(0.8f);
  cv::Mat depth, rgb;
  model.measure(scene, 2, &depth, &rgb);
  int flying = 0, holes_left = 0;
  for (int v = 0; v < k.height; ++v) {
    for (const int u : {199, 200, 299, 300}) {
      const float d = depth.at<float>(v, u);
      flying += !std::isnan(d) && d > 0.85f && d < 1.45f;
    }
    for (int u = 180; u < 198; ++u) holes_left += std::isnan(depth.at<float>(v, u));
  }
  EXPECT_GT(flying, k.height / 2) << "edge pixels mix the two surfaces";
  EXPECT_EQ(holes_left, 0) << "time of flight casts no projector shadow";
  EXPECT_NEAR(kinect3d::kinect2AxialSigma(1.0), 1.3e-3, 1e-9);
}

TEST(DepthSensorModel, IdealPassesThroughAndNamesParse) {
  const auto k = kinect3d::sensorIntrinsics(DepthSensorType::kIdeal);
  const DepthSensorModel model(DepthSensorType::kIdeal, k);
  RenderedImage scene = wall(k, 0.9f);
  scene.depth.at<float>(5, 5) = std::numeric_limits<float>::quiet_NaN();
  cv::Mat depth, rgb;
  model.measure(scene, 1, &depth, &rgb);
  EXPECT_TRUE(std::isnan(depth.at<float>(5, 5)));
  depth.at<float>(5, 5) = 0.9f;
  EXPECT_EQ(cv::norm(depth, cv::Mat(depth.size(), CV_32FC1, cv::Scalar(0.9f)), cv::NORM_INF), 0.0);
  EXPECT_EQ(kinect3d::parseDepthSensorType("kinect2"), DepthSensorType::kKinect2);
  EXPECT_EQ(kinect3d::sensorIntrinsics(DepthSensorType::kKinect2).width, 512);
  EXPECT_THROW(kinect3d::parseDepthSensorType("kinect3"), kinect3d::InputError);
}

}  // namespace
