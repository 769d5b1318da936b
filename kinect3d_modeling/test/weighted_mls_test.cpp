#include "kinect3d_modeling/weighted_mls.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

ViewPoint point(double x, double y, double z, const Eigen::Vector3f& normal = Eigen::Vector3f(0, 0, 1)) {
  ViewPoint p;
  p.x = static_cast<float>(x), p.y = static_cast<float>(y), p.z = static_cast<float>(z);
  p.getNormalVector3fMap() = normal;
  p.r = 10, p.g = 20, p.b = 30, p.a = 255;
  return p;
}

// Two layers over a 20 x 20 mm square (0.5 mm grid): the surface z = 0 and, 0.8 mm above it, a layer of
// voxels holding only a stray reading each (what the noise's tail gives); weights `strong` and `weak`.
void twoLayers(float strong, float weak, ViewCloud& cloud, std::vector<float>& weights) {
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) {
      cloud.push_back(point(0.0005 * i, 0.0005 * j, 0.0));
      weights.push_back(strong);
      cloud.push_back(point(0.0005 * i + 0.00025, 0.0005 * j + 0.00025, 0.0008));
      weights.push_back(weak);
    }
  }
}

TEST(WeightedMovingLeastSquares, AConfidentLayerOutweighsAWeakOneWhereEqualWeightsSplitTheDifference) {
  auto cloud = pcl::make_shared<ViewCloud>();
  std::vector<float> weighted, equal;
  twoLayers(100.f, 1.f, *cloud, weighted);
  equal.assign(weighted.size(), 1.f);
  const pcl::Indices centre = {static_cast<pcl::index_t>(2 * (20 * 41 + 20))};  // the surface point at (0, 0)
  WeightedMlsParameters p;
  p.radius = 0.004;
  ViewCloud a, b;
  WeightedMovingLeastSquares(p).compute(cloud, weighted, centre, a);
  WeightedMovingLeastSquares(p).compute(cloud, equal, centre, b);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  // Weighted: the height is the weighted mean, 0.8 mm / 101; equal weights: half-way, 0.4 mm.
  // (The search sphere about the query and the Gaussian about its projection shift both by a few per cent.)
  EXPECT_NEAR(a[0].z, 0.0008 / 101, 3e-6);
  EXPECT_NEAR(b[0].z, 0.0004, 2e-5);
  EXPECT_NEAR(a[0].x, 0.f, 1e-6);
  EXPECT_NEAR(a[0].y, 0.f, 1e-6);
  EXPECT_NEAR(a[0].normal_z, 1.f, 1e-4);
  EXPECT_EQ(a[0].r, 10);  // the query's colour stays
}

TEST(WeightedMovingLeastSquares, PointsOfZeroWeightTakeNoPart) {
  auto cloud = pcl::make_shared<ViewCloud>();
  std::vector<float> weights;
  twoLayers(1.f, 0.f, *cloud, weights);
  ViewCloud out;
  WeightedMlsParameters p;
  p.radius = 0.004;
  WeightedMovingLeastSquares(p).compute(cloud, weights, {1}, out);  // a query in the weightless layer
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].z, 0.f, 1e-6);  // projected onto the surface layer
}

TEST(WeightedMovingLeastSquares, ProjectsNoisyPointsOntoASphereWithRadialNormals) {
  // A 30 mm sphere's cap (0.3 mm spacing), 0.2 mm noise along the radius; the quadric fit puts the points
  // back on the sphere (a plane fit would cut under it by ~0.1 mm, r^2 / 2R over the Gaussian) with outward
  // normals like the input's.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.0002);
  auto cloud = pcl::make_shared<ViewCloud>();
  const double R = 0.03;
  for (int i = -40; i <= 40; ++i) {
    for (int j = -40; j <= 40; ++j) {
      const double a = 0.4 * i / 40.0, b = 0.4 * j / 40.0;  // angles, up to 0.4 rad (12 mm)
      const Eigen::Vector3d d = Eigen::Vector3d(std::sin(a), std::sin(b), 1.0).normalized();
      const Eigen::Vector3d x = (R + noise(rng)) * d;
      cloud->push_back(point(x.x(), x.y(), x.z(), d.cast<float>()));
    }
  }
  const std::vector<float> weights(cloud->size(), 1.f);
  pcl::Indices queries;
  for (int i = -10; i <= 10; i += 5)
    for (int j = -10; j <= 10; j += 5) queries.push_back((i + 40) * 81 + (j + 40));
  WeightedMlsParameters p;
  p.radius = 0.005;
  ViewCloud out;
  std::vector<int> from;
  WeightedMovingLeastSquares(p).compute(cloud, weights, queries, out, &from);
  ASSERT_EQ(out.size(), queries.size());
  EXPECT_EQ(from, std::vector<int>(queries.begin(), queries.end()));
  double worst = 0, sum_in = 0, sum_out = 0;
  for (size_t k = 0; k < out.size(); ++k) {
    const Eigen::Vector3d x = out[k].getVector3fMap().cast<double>();
    worst = std::max(worst, std::abs(x.norm() - R));
    sum_in += std::pow((*cloud)[queries[k]].getVector3fMap().cast<double>().norm() - R, 2);
    sum_out += std::pow(x.norm() - R, 2);
    EXPECT_GT(out[k].getNormalVector3fMap().cast<double>().dot(x.normalized()), 0.999);
  }
  EXPECT_LT(worst, 8e-5);            // 0.08 mm, against 0.2 mm of noise
  EXPECT_LT(sum_out, 0.1 * sum_in);  // and far below the queries' own error
}

TEST(WeightedMovingLeastSquares, TheOtherSideOfAThinWallTakesNoPart) {
  // A wall 3 mm thick (a mug's): its outer face z = 0 (normals +z) and inner face z = -3 mm (normals -z), both
  // weighted alike, under a 5 mm radius. The outer face's fit stays on it; fitted with the inner face's points
  // (every neighbour kept) it is pulled well into the wall.
  auto cloud = pcl::make_shared<ViewCloud>();
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) {
      cloud->push_back(point(0.0005 * i, 0.0005 * j, 0.0, Eigen::Vector3f(0, 0, 1)));
      cloud->push_back(point(0.0005 * i, 0.0005 * j, -0.003, Eigen::Vector3f(0, 0, -1)));
    }
  }
  const std::vector<float> weights(cloud->size(), 1.f);
  const pcl::Indices centre = {static_cast<pcl::index_t>(2 * (20 * 41 + 20))};  // outer face at (0, 0)
  WeightedMlsParameters p;
  p.radius = 0.005;
  ViewCloud kept, mixed;
  WeightedMovingLeastSquares(p).compute(cloud, weights, centre, kept);
  p.min_normal_agreement = -1;
  WeightedMovingLeastSquares(p).compute(cloud, weights, centre, mixed);
  ASSERT_EQ(kept.size(), 1u);
  ASSERT_EQ(mixed.size(), 1u);
  EXPECT_NEAR(kept[0].z, 0.f, 1e-6);
  EXPECT_NEAR(kept[0].normal_z, 1.f, 1e-4);
  EXPECT_LT(mixed[0].z, -0.001f);
}

TEST(WeightedMovingLeastSquares, OrdersZeroAndOneFitPlanesAndEveryPointIsAQueryByDefault) {
  auto cloud = pcl::make_shared<ViewCloud>();
  std::vector<float> weights;
  twoLayers(3.f, 1.f, *cloud, weights);  // heights: the weighted mean 0.2 mm
  for (int order : {0, 1}) {
    WeightedMlsParameters p;
    p.radius = 0.003;
    p.polynomial_order = order;
    ViewCloud out;
    WeightedMovingLeastSquares(p).compute(cloud, weights, {}, out);
    ASSERT_EQ(out.size(), cloud->size());
    const ViewPoint& c = out[2 * (20 * 41 + 20)];
    EXPECT_NEAR(c.z, 0.0002, 2e-5) << "order " << order;
  }
}

TEST(WeightedMovingLeastSquares, RejectsMismatchedWeightsBadQueriesAndRadius) {
  auto cloud = pcl::make_shared<ViewCloud>();
  std::vector<float> weights;
  twoLayers(1.f, 1.f, *cloud, weights);
  ViewCloud out;
  const std::vector<float> short_weights(3, 1.f);
  EXPECT_THROW(WeightedMovingLeastSquares().compute(cloud, short_weights, {}, out), InputError);
  EXPECT_THROW(WeightedMovingLeastSquares().compute(cloud, weights, {static_cast<pcl::index_t>(cloud->size())}, out),
               InputError);
  WeightedMlsParameters p;
  p.radius = 0;
  EXPECT_THROW(WeightedMovingLeastSquares(p).compute(cloud, weights, {}, out), InputError);
  EXPECT_THROW(WeightedMovingLeastSquares().compute(nullptr, weights, {}, out), InputError);
}

}  // namespace
}  // namespace kinect3d
