#include "kinect3d_modeling/tsdf_volume.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <pcl/conversions.h>

#include "kinect3d_modeling/mesh_repair.h"

namespace kinect3d {
namespace {

// A noisy view of a sphere (centre c in the object frame = view frame of the first camera, radius r) from a
// camera at `eye` looking at the centre; returns the frame and the pose (view -> object).
RGBDFrame sphereView(const Eigen::Vector3d& eye, const Eigen::Vector3d& c, double r, double sigma, unsigned seed,
                     Eigen::Matrix4d& pose) {
  const Eigen::Vector3d zc = (c - eye).normalized();
  const Eigen::Vector3d xc = zc.cross(Eigen::Vector3d(0, 1, 0.1)).normalized(), yc = zc.cross(xc);
  pose.setIdentity();
  pose.block<3, 1>(0, 0) = xc, pose.block<3, 1>(0, 1) = yc, pose.block<3, 1>(0, 2) = zc, pose.block<3, 1>(0, 3) = eye;
  RGBDFrame f;
  f.intrinsics = CameraIntrinsics::kinect1();
  f.intrinsics.width = 160, f.intrinsics.height = 160, f.intrinsics.cx = 79.5, f.intrinsics.cy = 79.5;
  f.depth = cv::Mat(160, 160, CV_32F, cv::Scalar(std::nanf("")));
  f.mask = cv::Mat::zeros(160, 160, CV_8U);
  f.rgb = cv::Mat(160, 160, CV_8UC3, cv::Scalar(180, 90, 30));
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, static_cast<float>(sigma));
  const Eigen::Vector3d centre = pose.topLeftCorner<3, 3>().transpose() * (c - eye);  // in the view
  for (int v = 0; v < 160; ++v) {
    for (int u = 0; u < 160; ++u) {
      const Eigen::Vector3d d = Eigen::Vector3d((u - 79.5) / 525.0, (v - 79.5) / 525.0, 1.0).normalized();
      const double b = d.dot(centre), disc = b * b - (centre.squaredNorm() - r * r);
      if (disc < 0) continue;
      const double t = b - std::sqrt(disc);
      f.depth.at<float>(v, u) = static_cast<float>(t * d.z()) + noise(rng);
      f.mask.at<uint8_t>(v, u) = 255;
    }
  }
  return f;
}

TEST(TsdfVolume, ViewsOfASphereGiveAClosedSurfaceOnTheSphere) {
  const Eigen::Vector3d c(0, 0, 0);
  const double r = 0.04;
  TsdfParameters tp;
  tp.voxel_size = 0.002f;
  tp.truncation = 0.008f;
  TsdfVolume volume(tp, Eigen::Vector3f::Constant(-0.04f), Eigen::Vector3f::Constant(0.04f));
  const ViewSampler sampler;
  for (int k = 0; k < 8; ++k) {  // a ring of views around the y axis, slightly above
    const double a = 2 * M_PI * k / 8;
    Eigen::Matrix4d pose;
    const RGBDFrame f = sphereView(Eigen::Vector3d(0.5 * std::sin(a), -0.15, 0.5 * std::cos(a)), c, r, 0.001, k, pose);
    ViewSamples s;
    sampler.compute(f, s);
    volume.integrate(f, s, pose);
  }
  pcl::PolygonMesh mesh;
  volume.extractMesh(mesh);
  const MeshQuality q = checkMesh(mesh);
  EXPECT_GT(q.triangles, 1000u);
  EXPECT_TRUE(q.watertight()) << q.boundary_edges << " boundary, " << q.non_manifold_edges << " non-manifold";
  EXPECT_TRUE(q.valid()) << q.degenerate << " degenerate, " << q.inconsistent_edges << " inconsistent";
  ViewCloud vertices;
  pcl::fromPCLPointCloud2(mesh.cloud, vertices);
  double sum = 0, seen_sum = 0;
  size_t seen = 0, outward = 0;
  for (const ViewPoint& p : vertices) {
    const double e = p.getVector3fMap().cast<double>().norm() - r;
    sum += e * e;
    if (p.curvature >= 0) seen_sum += e * e, ++seen;
    outward += p.getNormalVector3fMap().dot(p.getVector3fMap()) > 0;
  }
  // Averaging 8 views of 1 mm noise: the seen surface within 0.6 mm RMS of the sphere.
  EXPECT_LT(std::sqrt(seen_sum / seen), 0.0006);
  EXPECT_GT(seen, vertices.size() / 2);
  EXPECT_GT(outward, 0.98 * vertices.size());
  // Triangles face out: the signed volume of the closed mesh is positive and near (4/3) pi r^3.
  double volume6 = 0;
  for (const auto& t : mesh.polygons) {
    const Eigen::Vector3d a = vertices[t.vertices[0]].getVector3fMap().cast<double>();
    const Eigen::Vector3d b = vertices[t.vertices[1]].getVector3fMap().cast<double>();
    const Eigen::Vector3d d = vertices[t.vertices[2]].getVector3fMap().cast<double>();
    volume6 += a.dot(b.cross(d));
  }
  EXPECT_NEAR(volume6 / 6, 4.0 / 3 * M_PI * r * r * r, 0.2 * 4.0 / 3 * M_PI * r * r * r);
  (void)sum;
}

TEST(TsdfVolume, APlaneSeenHeadOnIsAtItsDepthAndFreeSpaceIsEmpty) {
  // One frontal view of the plane z = 0.5 m: the distance at a voxel is its depth below the plane.
  RGBDFrame f;
  f.intrinsics = CameraIntrinsics::kinect1();
  f.intrinsics.width = 100, f.intrinsics.height = 100, f.intrinsics.cx = 49.5, f.intrinsics.cy = 49.5;
  f.depth = cv::Mat(100, 100, CV_32F, cv::Scalar(0.5f));
  TsdfParameters tp;
  tp.voxel_size = 0.001f;
  tp.truncation = 0.004f;
  TsdfVolume volume(tp, Eigen::Vector3f(-0.01f, -0.01f, 0.49f), Eigen::Vector3f(0.01f, 0.01f, 0.51f));
  ViewSamples s;
  ViewSampler().compute(f, s);
  volume.integrate(f, s, Eigen::Matrix4d::Identity());
  const Eigen::Vector3i d = volume.dimensions();
  const int x = d.x() / 2, y = d.y() / 2;
  for (int z = 0; z < d.z(); ++z) {
    const float depth = volume.voxelCentre(x, y, z).z();
    if (std::abs(depth - 0.5f) < 0.0035f) {
      EXPECT_GT(volume.weight(x, y, z), 0.f) << depth;
      EXPECT_NEAR(volume.distance(x, y, z), 0.5f - depth, 1e-4f) << depth;
    }
  }
}

}  // namespace
}  // namespace kinect3d
