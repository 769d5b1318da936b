#include "kinect3d_modeling/view_color_blender.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

using ColourOf = std::function<cv::Vec3b(const Eigen::Vector3f& object_point)>;

/// View -> object pose of a camera `distance` from the origin, looking at it, `angle_deg` away from the
/// plane's normal (+z) about the y axis.
Eigen::Matrix4d lookAtOrigin(double angle_deg, double distance) {
  const double a = angle_deg * M_PI / 180.0;
  const Eigen::Vector3d c(distance * std::sin(a), 0.0, distance * std::cos(a));
  const Eigen::Vector3d z = -c.normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.block<3, 1>(0, 0) = x, pose.block<3, 1>(0, 1) = y, pose.block<3, 1>(0, 2) = z;
  pose.block<3, 1>(0, 3) = c;
  return pose;
}

/// A 160x120 view of the plane z = 0 (object frame) seen from `pose`, coloured by `colour`.
std::shared_ptr<RGBDFrame> planeView(const Eigen::Matrix4d& pose, const ColourOf& colour) {
  auto f = std::make_shared<RGBDFrame>();
  f->intrinsics.width = 160, f->intrinsics.height = 120;
  f->intrinsics.fx = f->intrinsics.fy = 400.0;
  f->intrinsics.cx = 79.5, f->intrinsics.cy = 59.5;
  f->depth = cv::Mat(120, 160, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  f->rgb = cv::Mat(120, 160, CV_8UC3, cv::Scalar(0, 0, 0));
  const Eigen::Matrix3f r = pose.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f c = pose.topRightCorner<3, 1>().cast<float>();
  for (int v = 0; v < 120; ++v) {
    for (int u = 0; u < 160; ++u) {
      const Eigen::Vector3f ray_c((u - 79.5f) / 400.f, (v - 59.5f) / 400.f, 1.f);
      const Eigen::Vector3f ray = r * ray_c;
      if (std::abs(ray.z()) < 1e-6f) continue;
      const float t = -c.z() / ray.z();
      if (t <= 0) continue;
      f->depth.at<float>(v, u) = t;  // ray_c.z = 1: t is the depth along the optical axis
      f->rgb.at<cv::Vec3b>(v, u) = colour(c + t * ray);
    }
  }
  return f;
}

ColourOf uniform(uint8_t r, uint8_t g, uint8_t b) {
  return [=](const Eigen::Vector3f&) { return cv::Vec3b(r, g, b); };
}

/// Vertices on the plane z = 0 around the origin, normals +z, coloured black.
ViewCloud planeVertices() {
  ViewCloud cloud;
  for (int i = -5; i <= 5; ++i) {
    for (int j = -5; j <= 5; ++j) {
      ViewPoint p;
      p.x = 0.004f * i, p.y = 0.004f * j, p.z = 0.f;
      p.normal_x = 0.f, p.normal_y = 0.f, p.normal_z = 1.f;
      p.r = p.g = p.b = 0;
      cloud.push_back(p);
    }
  }
  return cloud;
}

}  // namespace

TEST(ViewColorBlender, AnOccludedViewDoesNotColourTheVertex) {
  // View 0 looks straight at the red plane, but a blue card 30 cm in front of it covers the middle of its
  // image; view 1, 40 degrees off, sees the red plane itself.
  auto occluded = planeView(lookAtOrigin(0, 0.8), uniform(200, 20, 20));
  for (int v = 30; v < 90; ++v) {
    for (int u = 40; u < 120; ++u) {
      occluded->depth.at<float>(v, u) = 0.5f;
      occluded->rgb.at<cv::Vec3b>(v, u) = cv::Vec3b(20, 20, 220);
    }
  }
  std::vector<ColorView> views = {{occluded, lookAtOrigin(0, 0.8)},
                                  {planeView(lookAtOrigin(40, 0.8), uniform(200, 20, 20)), lookAtOrigin(40, 0.8)}};
  ViewCloud vertices = planeVertices();
  ColorBlendStats stats;
  ViewColorBlender().compute(views, vertices, &stats);
  EXPECT_EQ(stats.coloured, vertices.size());
  EXPECT_GT(stats.occluded_samples, 0u);
  for (const ViewPoint& p : vertices) {
    EXPECT_NEAR(p.r, 200, 2);
    EXPECT_LT(p.b, 30) << "the blue occluder coloured vertex (" << p.x << ", " << p.y << ")";
  }
}

TEST(ViewColorBlender, AHighlightInOneOfFiveViewsDoesNotShow) {
  // Five views of a grey plane; the most frontal one (the heaviest weight) has a white specular spot on it.
  const double angles[] = {0, -30, 30, -50, 50};
  std::vector<ColorView> views;
  for (double a : angles) {
    auto f = planeView(lookAtOrigin(a, 0.8), uniform(110, 110, 110));
    if (a == 0) cv::circle(f->rgb, cv::Point(80, 60), 25, cv::Scalar(255, 255, 255), cv::FILLED);
    views.push_back({f, lookAtOrigin(a, 0.8)});
  }
  ViewCloud blended = planeVertices(), nearest = planeVertices();
  ColorBlendStats stats;
  ViewColorBlender().compute(views, blended, &stats);
  EXPECT_GT(stats.rejected_samples, 0u);
  EXPECT_NEAR(stats.mean_views, 5.0, 1e-9);
  for (const ViewPoint& p : blended) {
    EXPECT_NEAR(p.r, 110, 2) << "highlight leaked into (" << p.x << ", " << p.y << ")";
    EXPECT_NEAR(p.g, 110, 2);
  }
  // The test can fail: the best single view is the one with the highlight.
  ViewColorBlenderParameters params;
  params.mode = ColorBlendMode::kNearestView;
  ViewColorBlender(params).compute(views, nearest);
  EXPECT_GT(nearest[nearest.size() / 2].r, 250);
}

TEST(ViewColorBlender, AMisSegmentedGreenPixelInOneViewIsRejected) {
  // Three views agree on orange; one shows green screen at the vertices (a mask or registration error).
  std::vector<ColorView> views;
  for (double a : {-20.0, 10.0, 35.0})
    views.push_back({planeView(lookAtOrigin(a, 0.8), uniform(230, 140, 30)), lookAtOrigin(a, 0.8)});
  views.push_back({planeView(lookAtOrigin(0, 0.8), uniform(30, 200, 40)), lookAtOrigin(0, 0.8)});
  ViewCloud vertices = planeVertices();
  ViewColorBlender().compute(views, vertices);
  for (const ViewPoint& p : vertices) {
    EXPECT_NEAR(p.r, 230, 2);
    EXPECT_NEAR(p.g, 140, 2);
  }
}

TEST(ViewColorBlender, GrazingViewsWeighLess) {
  // A frontal view sees 100, a 70-degree view 110 (a small difference, not an outlier): the blend stays
  // near the frontal view (cos^2 weights: 1 against 0.12, 101), an unweighted mean would give 105.
  std::vector<ColorView> views = {{planeView(lookAtOrigin(0, 0.8), uniform(100, 100, 100)), lookAtOrigin(0, 0.8)},
                                  {planeView(lookAtOrigin(70, 0.8), uniform(110, 110, 110)), lookAtOrigin(70, 0.8)}};
  ViewCloud vertices = planeVertices();
  ViewColorBlender().compute(views, vertices);
  const ViewPoint& centre = vertices[vertices.size() / 2];
  EXPECT_GE(centre.r, 100);
  EXPECT_LE(centre.r, 102);
  // Past min_cos (here 85 degrees, cos 0.087 < 0.2) a view is not used at all.
  views[1] = {planeView(lookAtOrigin(85, 0.8), uniform(116, 116, 116)), lookAtOrigin(85, 0.8)};
  vertices = planeVertices();
  ColorBlendStats stats;
  ViewColorBlender().compute(views, vertices, &stats);
  EXPECT_NEAR(stats.mean_views, 1.0, 1e-9);
  EXPECT_EQ(vertices[vertices.size() / 2].r, 100);
}

TEST(ViewColorBlender, AVertexNoViewSeesKeepsItsColourAndTheFusedModeChangesNothing) {
  std::vector<ColorView> views = {{planeView(lookAtOrigin(0, 0.8), uniform(10, 20, 30)), lookAtOrigin(0, 0.8)}};
  ViewCloud vertices = planeVertices();
  ViewPoint behind = vertices[0];
  behind.normal_z = -1.f;  // faces away from the camera
  behind.r = 77;
  vertices.push_back(behind);
  ColorBlendStats stats;
  ViewColorBlender().compute(views, vertices, &stats);
  EXPECT_EQ(stats.unseen, 1u);
  EXPECT_EQ(vertices.back().r, 77);
  EXPECT_EQ(vertices[0].b, 30);

  ViewColorBlenderParameters params;
  params.mode = ColorBlendMode::kFused;
  vertices = planeVertices();
  ViewColorBlender(params).compute(views, vertices);
  EXPECT_EQ(vertices[0].b, 0);
  EXPECT_THROW(parseColorBlendMode("median"), InputError);
}

}  // namespace kinect3d
