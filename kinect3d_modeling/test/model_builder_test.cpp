#include "kinect3d_modeling/model_builder.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <pcl/conversions.h>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

// A noisy view of the plane z = 0.8 m (in the view's frame), 6 x 6 cm, 1 mm grid, with colour.
ViewCloud::Ptr noisyPlaneView(float sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, sigma);
  auto c = pcl::make_shared<ViewCloud>();
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) {
      ViewPoint p;
      p.x = -0.03f + 0.001f * i;
      p.y = -0.03f + 0.001f * j;
      p.z = 0.8f + noise(rng);
      p.normal_x = 0, p.normal_y = 0, p.normal_z = -1;
      p.r = 200, p.g = 50, p.b = 10;
      c->push_back(p);
    }
  }
  return c;
}

double rmsFromPlane(const ViewCloud& c, float z) {
  double s = 0;
  for (const auto& p : c) s += (p.z - z) * (p.z - z);
  return std::sqrt(s / c.size());
}

}  // namespace

TEST(ModelBuilder, MlsReducesNoiseAndTheMeshKeepsVertexColours) {
  // Two views of the same plane; the second view's cloud is expressed in a frame shifted 5 cm in x.
  std::vector<ModelViewInput> views(2);
  views[0].cloud = noisyPlaneView(0.0015f, 1);
  auto shifted = noisyPlaneView(0.0015f, 2);
  for (auto& p : *shifted) p.x -= 0.05f;
  views[1].cloud = shifted;
  views[1].pose(0, 3) = 0.05;  // view 1 -> object undoes the shift
  BuiltModel model;
  ModelBuilderParameters p;
  p.fusion_voxel = 0.001f;
  p.mls_radius = 0.006f;
  ModelBuilder(p).compute(views, model);
  ASSERT_GT(model.fused->size(), 3000u);
  const double before = rmsFromPlane(*model.fused, 0.8f);
  const double after = rmsFromPlane(*model.smoothed, 0.8f);
  EXPECT_LT(after, 0.6 * before) << "fused " << before << " m, MLS " << after << " m";
  // Both views moved into one frame: the fused extent is the original 6 cm, not 11 cm.
  float min_x = 1, max_x = -1;
  for (const auto& p : *model.fused) min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
  EXPECT_LT(max_x - min_x, 0.065f);
  EXPECT_GT(model.triangles(), 2000u);
  pcl::PointCloud<pcl::PointXYZRGB> vertices;
  pcl::fromPCLPointCloud2(model.mesh.cloud, vertices);
  ASSERT_GT(vertices.size(), model.smoothed->size() * 9 / 10);
  EXPECT_EQ(vertices[vertices.size() / 2].r, 200);
  EXPECT_EQ(vertices[vertices.size() / 2].b, 10);
}

TEST(ModelBuilder, NoPointsIsAClearError) {
  std::vector<ModelViewInput> views(1);
  views[0].cloud = pcl::make_shared<ViewCloud>();
  BuiltModel model;
  EXPECT_THROW(ModelBuilder().compute(views, model), InputError);
}

}  // namespace kinect3d
