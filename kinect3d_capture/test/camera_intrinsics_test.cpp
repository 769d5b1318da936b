#include "kinect3d_capture/camera_intrinsics.h"

#include <gtest/gtest.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_capture/point_cloud.h"

namespace kinect3d {

TEST(CameraIntrinsics, BackProjectThenProjectRoundTrips) {
  const CameraIntrinsics k = CameraIntrinsics::kinect1();
  for (float u : {0.f, 100.5f, 319.5f, 639.f}) {
    for (float v : {0.f, 239.5f, 479.f}) {
      const Eigen::Vector3f p = k.backProject(u, v, 0.8f);
      const Eigen::Vector2f uv = k.project(p);
      EXPECT_NEAR(uv.x(), u, 1e-3);
      EXPECT_NEAR(uv.y(), v, 1e-3);
      EXPECT_FLOAT_EQ(p.z(), 0.8f);
    }
  }
  // The principal point lies on the optical axis.
  EXPECT_NEAR(k.backProject(319.5f, 239.5f, 1.f).head<2>().norm(), 0.f, 1e-6);
}

TEST(CameraIntrinsics, ScalingKeepsProjectionsAtTheSamePixelCentre) {
  const CameraIntrinsics k = CameraIntrinsics::kinect1();
  const CameraIntrinsics k2 = k.scaled(2.0);
  EXPECT_EQ(k2.width, 1280);
  EXPECT_EQ(k2.height, 960);
  EXPECT_DOUBLE_EQ(k2.fx, 1050.0);
  EXPECT_DOUBLE_EQ(k2.cx, 639.5);  // (319.5 + 0.5) * 2 - 0.5: still the image centre
  const Eigen::Vector3f p(0.05f, -0.03f, 0.9f);
  const Eigen::Vector2f low = k.project(p), high = k2.project(p);
  // Pixel-centre convention: high = (low + 0.5) * 2 - 0.5.
  EXPECT_NEAR(high.x(), (low.x() + 0.5f) * 2.f - 0.5f, 1e-3);
  EXPECT_NEAR(high.y(), (low.y() + 0.5f) * 2.f - 0.5f, 1e-3);
  const CameraIntrinsics back = k2.scaled(0.5);
  EXPECT_NEAR(back.cx, k.cx, 1e-12);
  EXPECT_NEAR(back.fy, k.fy, 1e-12);
}

TEST(PointCloud, MaskedCloudHasOnlyMaskedValidPixelsWithTheirColour) {
  RGBDFrame f;
  f.intrinsics = CameraIntrinsics::kinect1().scaled(0.0125);  // 8x6
  ASSERT_EQ(f.intrinsics.width, 8);
  f.depth = cv::Mat(6, 8, CV_32FC1, cv::Scalar(1.0f));
  f.depth.at<float>(0, 0) = NAN;
  f.rgb = cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30));
  f.mask = cv::Mat::zeros(6, 8, CV_8UC1);
  f.mask(cv::Rect(0, 0, 4, 6)).setTo(255);
  const auto cloud = frameToCloud(f);
  EXPECT_EQ(cloud->size(), 23u);  // 24 masked pixels minus one hole
  EXPECT_EQ(cloud->points[0].r, 10);
  EXPECT_EQ(cloud->points[0].b, 30);
  CloudOptions organized;
  organized.organized = true;
  const auto org = frameToCloud(f, organized);
  EXPECT_EQ(org->width, 8u);
  EXPECT_EQ(org->height, 6u);
  EXPECT_FALSE(org->is_dense);
}

TEST(PointCloud, RejectsMismatchedSizes) {
  RGBDFrame f;
  f.intrinsics = CameraIntrinsics::kinect1();
  f.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(1.0f));
  f.rgb = cv::Mat(240, 320, CV_8UC3);
  try {
    frameToCloud(f);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
  }
}

}  // namespace kinect3d
