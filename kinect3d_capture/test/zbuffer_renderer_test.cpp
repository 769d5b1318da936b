#include "kinect3d_capture/zbuffer_renderer.h"

#include <cmath>

#include <gtest/gtest.h>

namespace {

using kinect3d::CameraIntrinsics;
using kinect3d::RenderedImage;
using kinect3d::TriangleMesh;
using kinect3d::ZBufferRenderer;

TriangleMesh quad(const Eigen::Vector3f& o, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                  const Eigen::Vector3f& color) {
  TriangleMesh m;
  m.vertices = {o, o + a, o + a + b, o + b};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.uniform_color = color;
  return m;
}

TEST(ZBufferRenderer, SlantedPlaneDepthIsExactAtPixelCentres) {
  const CameraIntrinsics k = CameraIntrinsics::kinect1();
  // A plane through (0, 0, 1) tilted 40 degrees about the y axis, larger than the view.
  const Eigen::Vector3f n(std::sin(0.7f), 0.0f, -std::cos(0.7f));
  const Eigen::Vector3f a = Eigen::Vector3f::UnitY().cross(n).normalized(), b = Eigen::Vector3f::UnitY();
  const TriangleMesh plane =
      quad(Eigen::Vector3f(0, 0, 1) - 0.6f * a - 0.6f * b, 1.2f * a, 1.2f * b, {0.5f, 0.5f, 0.5f});
  RenderedImage r;
  ZBufferRenderer(k).render({&plane}, {Eigen::Isometry3f::Identity()}, &r);
  double worst = 0;
  int covered = 0;
  for (int v = 0; v < k.height; v += 3) {
    for (int u = 0; u < k.width; u += 3) {
      const float z = r.depth.at<float>(v, u);
      if (std::isnan(z)) continue;
      ++covered;
      // Ray-plane intersection: n . (t * ray - p0) = 0.
      const Eigen::Vector3d ray = k.backProject(u, v, 1.0f).cast<double>();
      const double t = n.cast<double>().dot(Eigen::Vector3d(0, 0, 1)) / n.cast<double>().dot(ray);
      worst = std::max(worst, std::abs(t - z));
      EXPECT_EQ(r.mesh_index.at<uint8_t>(v, u), 0);
    }
  }
  EXPECT_GT(covered, 5000);
  EXPECT_LT(worst, 1e-6) << "metres";
  // cos(incidence) at the centre pixel ray ~ (0, 0, 1): |n . z| = cos(0.7).
  EXPECT_NEAR(r.cos_incidence.at<float>(240, 320), std::cos(0.7f), 2e-3);
}

TEST(ZBufferRenderer, NearerSurfaceWinsWhateverTheOrder) {
  const CameraIntrinsics k = CameraIntrinsics::kinect1();
  const TriangleMesh far = quad({-2, -2, 2}, {4, 0, 0}, {0, 4, 0}, {0, 0, 1});
  const TriangleMesh near = quad({-0.05f, -0.05f, 1}, {0.1f, 0, 0}, {0, 0.1f, 0}, {1, 0, 0});
  for (const bool near_first : {true, false}) {
    RenderedImage r;
    const std::vector<const TriangleMesh*> meshes =
        near_first ? std::vector<const TriangleMesh*>{&near, &far} : std::vector<const TriangleMesh*>{&far, &near};
    ZBufferRenderer(k).render(meshes, {Eigen::Isometry3f::Identity(), Eigen::Isometry3f::Identity()}, &r);
    EXPECT_FLOAT_EQ(r.depth.at<float>(240, 320), 1.0f);
    EXPECT_EQ(r.mesh_index.at<uint8_t>(240, 320), near_first ? 0 : 1);
    EXPECT_GT(r.rgb.at<cv::Vec3b>(240, 320)[0], 100);  // red in RGB order
    EXPECT_EQ(r.rgb.at<cv::Vec3b>(240, 320)[2], 0);
    EXPECT_FLOAT_EQ(r.depth.at<float>(10, 10), 2.0f);
    // The near square spans x in [-0.05, 0.05] at z = 1: pixels 319.5 +- 26.25.
    EXPECT_FLOAT_EQ(r.depth.at<float>(240, 294), 1.0f);
    EXPECT_FLOAT_EQ(r.depth.at<float>(240, 292), 2.0f);
  }
}

TEST(ZBufferRenderer, ClipsSurfacesCrossingTheNearPlane) {
  // A floor under the camera reaching behind it, as the simulator's backdrop does.
  const CameraIntrinsics k = CameraIntrinsics::kinect1();
  const TriangleMesh floor = quad({-3, 0.3f, -3}, {6, 0, 0}, {0, 0, 6}, {0, 1, 0});
  RenderedImage r;
  ZBufferRenderer(k).render({&floor}, {Eigen::Isometry3f::Identity()}, &r);
  for (int v = 300; v < k.height; v += 10) {  // the floor ends 3 m ahead: rows below 292
    const float z = r.depth.at<float>(v, 320);
    ASSERT_FALSE(std::isnan(z)) << "row " << v;
    EXPECT_NEAR(z, 0.3 * k.fy / (v - k.cy), 1e-4) << "row " << v;  // y = 0.3 plane
  }
  EXPECT_TRUE(std::isnan(r.depth.at<float>(200, 320))) << "above the horizon: nothing";
}

TEST(ZBufferRenderer, TextureIsSampledUprightThroughCornerUvs) {
  const CameraIntrinsics k = CameraIntrinsics::kinect1();
  TriangleMesh m = quad({-0.5f, -0.5f, 1}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1});
  m.texture = cv::Mat(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));     // blue
  m.texture(cv::Rect(0, 0, 32, 64)).setTo(cv::Scalar(255, 0, 0));  // left half red
  // Corners o, o+a, o+a+b, o+b -> texels (0,0), (64,0), (64,64), (0,64).
  const Eigen::Vector2f t0(0, 0), t1(64, 0), t2(64, 64), t3(0, 64);
  m.corner_uvs = {{t0, t1, t2}, {t0, t2, t3}};
  kinect3d::RenderOptions options;
  options.ambient = 1.0f;  // unshaded, so the colours come out as stored
  options.diffuse = 0.0f;
  RenderedImage r;
  ZBufferRenderer(k, options).render({&m}, {Eigen::Isometry3f::Identity()}, &r);
  EXPECT_EQ(r.rgb.at<cv::Vec3b>(240, 200), cv::Vec3b(255, 0, 0));  // image left = texture left
  EXPECT_EQ(r.rgb.at<cv::Vec3b>(240, 440), cv::Vec3b(0, 0, 255));
  EXPECT_NEAR(r.albedo.at<float>(240, 200), 0.299f, 1e-3);
}

}  // namespace
