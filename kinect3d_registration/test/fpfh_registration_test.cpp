#include "kinect3d_registration/fpfh_registration.h"

#include <gtest/gtest.h>
#include <pcl/common/transforms.h>

#include "synthetic_turntable.h"

using namespace kinect3d;
using kinect3d_test::Shape;
using kinect3d_test::TurntableScene;

TEST(FpfhRegistration, CoarselyAlignsBoxViews12DegreesApartWithoutColour) {
  TurntableScene scene;
  scene.shape = Shape::kBox;
  scene.textured = false;
  ViewCloud source, target;
  PartialCloudBuilder().compute(kinect3d_test::renderTurntableView(scene, 42.0, 1), source);
  PartialCloudBuilder().compute(kinect3d_test::renderTurntableView(scene, 30.0, 0), target);
  FpfhRegistrationResult r;
  FpfhRegistration().compute(source, target, r);
  ASSERT_TRUE(r.success) << r.status;
  double deg, m;
  kinect3d_test::poseError(r.transform, scene.pose(30.0).inverse() * scene.pose(42.0), scene.centre(), deg, m);
  EXPECT_LT(deg, 5.0);
  EXPECT_LT(m, 0.01);
  EXPECT_GT(r.inlier_fraction, 0.5);
}

TEST(FpfhRegistration, RecoversALargeRotationOfTheSameCloud) {
  TurntableScene scene;
  scene.shape = Shape::kBox;
  ViewCloud target;
  PartialCloudBuilder().compute(kinect3d_test::renderTurntableView(scene, 40.0), target);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(1.2, Eigen::Vector3d(0.2, 1, 0.3).normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(0.1, 0.0, -0.05);
  ViewCloud source;
  pcl::transformPointCloudWithNormals(target, source, Eigen::Matrix4f(T.inverse().cast<float>()));
  FpfhRegistrationResult r;
  FpfhRegistration().compute(source, target, r);
  ASSERT_TRUE(r.success) << r.status;
  double deg, m;
  kinect3d_test::poseError(r.transform, T, Eigen::Vector3d(0, 0, 0.8), deg, m);
  // Coarse: well inside the basin of the fine step.
  EXPECT_LT(deg, 5.0);
  EXPECT_LT(m, 0.03);
}

TEST(FpfhRegistration, ReportsFailureForUnrelatedClouds) {
  TurntableScene box_scene;
  box_scene.shape = Shape::kBox;
  ViewCloud box, few;
  PartialCloudBuilder().compute(kinect3d_test::renderTurntableView(box_scene, 0.0), box);
  for (int i = 0; i < 5; ++i) few.push_back(box[i]);
  FpfhRegistrationResult r;
  FpfhRegistration().compute(few, box, r);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.status.find("too few points"), std::string::npos);
}
