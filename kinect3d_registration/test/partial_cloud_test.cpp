#include "kinect3d_registration/partial_cloud.h"

#include <gtest/gtest.h>

#include "synthetic_turntable.h"

using namespace kinect3d;
using kinect3d_test::Shape;
using kinect3d_test::TurntableScene;

TEST(PartialCloud, KeepsOnlyMaskedPixelsWithNormalsFacingTheCamera) {
  TurntableScene scene;
  scene.shape = Shape::kBox;
  scene.textured = false;
  RGBDFrame frame = kinect3d_test::renderTurntableView(scene, 30.0);
  // Depth outside the mask (a background the segmentation removed) must not appear in the cloud.
  frame.depth.setTo(0.5f, frame.mask == 0);
  PartialCloudParameters p;
  p.voxel_size = 0.0f;
  ViewCloud cloud;
  PartialCloudBuilder(p).compute(frame, cloud);
  ASSERT_GT(cloud.size(), 1000u);
  EXPECT_LE(cloud.size(), static_cast<size_t>(cv::countNonZero(frame.mask)));
  for (const auto& pt : cloud) {
    ASSERT_GT(pt.z, 0.6f);  // no background point at 0.5 m
    const Eigen::Vector3f n = pt.getNormalVector3fMap();
    EXPECT_NEAR(n.norm(), 1.0f, 1e-3f);
    EXPECT_LT(n.dot(pt.getVector3fMap()), 0.0f);  // faces the camera at the origin
  }
}

TEST(PartialCloud, NormalsOfAPlaneFaceAreThePlaneNormal) {
  TurntableScene scene;
  scene.shape = Shape::kBox;
  scene.tilt_deg = 0.0;
  scene.noise = false;
  const RGBDFrame frame = kinect3d_test::renderTurntableView(scene, 0.0);  // front face square on
  ViewCloud cloud;
  PartialCloudBuilder().compute(frame, cloud);
  int checked = 0;
  for (const auto& pt : cloud) {
    if (std::abs(pt.x) > 0.05f || std::abs(pt.y) > 0.05f) continue;  // away from the face's edges
    EXPECT_GT(-pt.normal_z, 0.999f);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(PartialCloud, VoxelDownsamplingThinsTheCloudAndKeepsColour) {
  TurntableScene scene;
  scene.shape = Shape::kBox;
  scene.textured = false;
  const RGBDFrame frame = kinect3d_test::renderTurntableView(scene, 20.0);
  PartialCloudParameters dense, sparse;
  dense.voxel_size = 0.0f;
  sparse.voxel_size = 0.006f;
  ViewCloud a, b;
  PartialCloudBuilder(dense).compute(frame, a);
  PartialCloudBuilder(sparse).compute(frame, b);
  ASSERT_GT(b.size(), 50u);
  EXPECT_LT(b.size() * 4, a.size());
  // Plain-coloured object: the voxels' mean colours have the hue of the object colour (shading only
  // scales it); only silhouette pixels, whose colour mixes in the background, may differ.
  size_t red = 0;
  for (const auto& pt : b) red += pt.r > pt.g && pt.r > pt.b;
  EXPECT_GT(red, 0.9 * b.size());
}

TEST(PartialCloud, VoxelDownsampleRenormalisesNormals) {
  ViewCloud cloud;
  for (int i = 0; i < 10; ++i) {
    ViewPoint p;
    p.x = 0.0001f * i;
    p.y = p.z = 0.0f;
    const Eigen::Vector3f n = Eigen::Vector3f(0.1f * (i % 2), 0.0f, -1.0f).normalized();
    p.normal_x = n.x();
    p.normal_y = n.y();
    p.normal_z = n.z();
    cloud.push_back(p);
  }
  ViewCloud out;
  voxelDownsample(cloud, 0.01f, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].getNormalVector3fMap().norm(), 1.0f, 1e-5f);
}
