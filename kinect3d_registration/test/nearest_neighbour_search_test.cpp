#include "kinect3d_registration/nearest_neighbour_search.h"

#include <algorithm>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <pcl/kdtree/kdtree_flann.h>

using namespace kinect3d;

namespace {

ViewCloud randomCloud(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  ViewCloud cloud;
  for (size_t i = 0; i < n; ++i) {
    ViewPoint p;
    p.x = u(rng);
    p.y = u(rng);
    p.z = 0.7f + 0.2f * u(rng);  // a thin slab, as a view's surface
    cloud.push_back(p);
  }
  return cloud;
}

}  // namespace

TEST(NearestNeighbourSearch, FindsTheNeighboursOfPclKdTreeFlann) {
  ViewCloud cloud = randomCloud(5000, 1);
  // Non-finite points are left out of the tree, and indices still refer to the cloud.
  cloud[10].x = std::numeric_limits<float>::quiet_NaN();
  cloud[4000].z = std::numeric_limits<float>::infinity();
  cloud.is_dense = false;
  const NearestNeighbourSearch search(cloud);
  EXPECT_EQ(search.size(), cloud.size() - 2);
  pcl::KdTreeFLANN<ViewPoint> reference;
  reference.setInputCloud(cloud.makeShared());
  const ViewCloud queries = randomCloud(3000, 2);
  std::vector<int> k_index(1);
  std::vector<float> k_d2(1);
  int differing = 0;
  for (const ViewPoint& q : queries) {
    int index;
    float d2;
    ASSERT_TRUE(search.nearest(q.getVector3fMap(), index, d2));
    ASSERT_EQ(reference.nearestKSearch(q, 1, k_index, k_d2), 1);
    EXPECT_NE(index, 10);
    EXPECT_NE(index, 4000);
    EXPECT_FLOAT_EQ(d2, (cloud[index].getVector3fMap() - q.getVector3fMap()).squaredNorm());
    EXPECT_FLOAT_EQ(d2, k_d2[0]);
    differing += index != k_index[0];
  }
  EXPECT_EQ(differing, 0);
  // Bounded: the same point when it is within the bound (inclusive), none otherwise.
  int found = 0;
  for (const ViewPoint& q : queries) {
    int unbounded, bounded;
    float d2u, d2b;
    ASSERT_TRUE(search.nearest(q.getVector3fMap(), unbounded, d2u));
    const float bound = 1.6e-5f;  // (4 mm)^2: about half the queries have a point that close
    const bool within = search.nearest(q.getVector3fMap(), bound, bounded, d2b);
    EXPECT_EQ(within, d2u <= bound);
    if (within) {
      EXPECT_EQ(bounded, unbounded);
      EXPECT_EQ(d2b, d2u);
      ++found;
    } else {
      EXPECT_EQ(bounded, -1);
    }
    // At exactly the nearest point's distance it is still found.
    ASSERT_TRUE(search.nearest(q.getVector3fMap(), d2u, bounded, d2b));
    EXPECT_EQ(bounded, unbounded);
  }
  EXPECT_GT(found, 300);
  EXPECT_LT(found, 2700);
  // A query far outside still finds the nearest point.
  int index;
  float d2;
  ViewPoint far;
  far.x = far.y = far.z = 5.f;
  ASSERT_TRUE(search.nearest(far.getVector3fMap(), index, d2));
  ASSERT_EQ(reference.nearestKSearch(far, 1, k_index, k_d2), 1);
  EXPECT_EQ(index, k_index[0]);
  EXPECT_GT(d2, 40.f);
}

TEST(NearestNeighbourSearch, KNearestAndRadiusAreThoseOfPclKdTreeFlann) {
  ViewCloud cloud = randomCloud(4000, 3);
  cloud[7].y = std::numeric_limits<float>::quiet_NaN();
  cloud[100] = cloud[101];  // a duplicate: two points at distance 0, ties included as PCL orders them
  cloud.is_dense = false;
  const NearestNeighbourSearch search(cloud);
  pcl::KdTreeFLANN<ViewPoint> reference;
  reference.setInputCloud(cloud.makeShared());
  ViewCloud queries = randomCloud(1000, 4);
  queries.push_back(cloud[100]);
  std::vector<int> index, pcl_index;
  std::vector<float> d2, pcl_d2;
  size_t neighbours = 0;
  for (const ViewPoint& q : queries) {
    for (size_t k : {1, 2, 5}) {
      ASSERT_EQ(search.nearestK(q.getVector3fMap(), k, index, d2), k);
      ASSERT_EQ(reference.nearestKSearch(q, static_cast<int>(k), pcl_index, pcl_d2), static_cast<int>(k));
      EXPECT_EQ(index, pcl_index);
      EXPECT_EQ(d2, pcl_d2);
      EXPECT_TRUE(std::is_sorted(d2.begin(), d2.end()));
      EXPECT_EQ(std::count(index.begin(), index.end(), 7), 0);
    }
    const float radius = 0.006f;  // a few points each in the 0.2 x 0.2 x 0.04 m slab
    search.withinRadius(q.getVector3fMap(), static_cast<float>(static_cast<double>(radius) * radius), index);
    reference.radiusSearch(q, radius, pcl_index, pcl_d2);
    std::vector<int> a = index, b = pcl_index;
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
    for (int i : index)
      EXPECT_LT((cloud[i].getVector3fMap() - q.getVector3fMap()).squaredNorm(), 1.01f * radius * radius);
    neighbours += index.size();
  }
  EXPECT_GT(neighbours, 1000u);  // the radius test saw points, not only empty answers
  // The duplicate: both copies at distance 0, then the next point.
  ASSERT_EQ(search.nearestK(cloud[100].getVector3fMap(), 3, index, d2), 3u);
  EXPECT_EQ(d2[0], 0.f);
  EXPECT_EQ(d2[1], 0.f);
  EXPECT_GT(d2[2], 0.f);
  // More than the tree holds: all of it; an empty tree: none.
  const NearestNeighbourSearch small(randomCloud(3, 5));
  EXPECT_EQ(small.nearestK(Eigen::Vector3f::Zero(), 10, index, d2), 3u);
  EXPECT_EQ(NearestNeighbourSearch(ViewCloud()).nearestK(Eigen::Vector3f::Zero(), 2, index, d2), 0u);
  EXPECT_EQ(NearestNeighbourSearch(ViewCloud()).withinRadius(Eigen::Vector3f::Zero(), 1.f, index), 0u);
}

TEST(NearestNeighbourSearch, EmptyCloudFindsNothing) {
  const NearestNeighbourSearch search{ViewCloud()};
  EXPECT_TRUE(search.empty());
  int index = 3;
  float d2 = 0.f;
  EXPECT_FALSE(search.nearest(Eigen::Vector3f::Zero(), index, d2));
  EXPECT_EQ(index, -1);
}
