#include "kinect3d_registration/partial_cloud.h"

#include <algorithm>
#include <cmath>
#include <string>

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

namespace {

/// A face square on at 0.7 m (sensor columns 240-319), a steep ramp away from the camera (columns 320-329,
/// 5 cm deeper per sensor pixel) and a face at 1.2 m (330-399), rows 180-299, sampled k times finer per axis
/// (k = 2: the grid of a x2 super-resolved frame, its step recorded when `super_resolved`).
RGBDFrame faceAndRamp(int k, bool super_resolved) {
  RGBDFrame frame;
  frame.intrinsics = CameraIntrinsics::kinect1().scaled(k);
  frame.depth = cv::Mat(frame.intrinsics.height, frame.intrinsics.width, CV_32F, cv::Scalar(NAN));
  for (int v = 180 * k; v < 300 * k; ++v) {
    for (int u = 240 * k; u < 400 * k; ++u) {
      const double sensor_u = (u + 0.5) / k - 0.5;  // the pixel-centre convention of CameraIntrinsics::scaled
      frame.depth.at<float>(v, u) = static_cast<float>(0.7 + 0.05 * std::clamp(sensor_u - 319.0, 0.0, 10.0));
    }
  }
  if (super_resolved) frame.steps = {"superres_x" + std::to_string(k) + "_bicubic"};
  return frame;
}

size_t rampPoints(const RGBDFrame& frame) {
  PartialCloudParameters p;
  p.voxel_size = 0.0f;
  ViewCloud cloud;
  PartialCloudBuilder(p).compute(frame, cloud);
  size_t n = 0;
  for (const auto& pt : cloud) n += pt.z > 0.71f && pt.z < 1.19f ? 1 : 0;  // on the ramp
  return n;
}

}  // namespace

TEST(PartialCloud, ASuperResolvedFrameKeepsTheDepthBordersOfTheSensorPixels) {
  EXPECT_EQ(superResolutionFactor(faceAndRamp(2, true)), 2);
  EXPECT_EQ(superResolutionFactor(faceAndRamp(2, false)), 1);
  // The sensor's own pixels: 5 cm per pixel is a depth border (2 (z + 1) 0.01 = 3.4-4.4 cm), the ramp dropped.
  EXPECT_EQ(rampPoints(faceAndRamp(1, false)), 0u);
  // A sensor with twice the resolution sees 2.5 cm per pixel, below its border: the ramp kept.
  EXPECT_GT(rampPoints(faceAndRamp(2, false)), 1000u);
  // The same grid super-resolved from the first holds no more than the sensor saw: dropped as there.
  EXPECT_EQ(rampPoints(faceAndRamp(2, true)), 0u);
}
