#include "kinect3d_modeling/mesh_repair.h"

#include <cmath>

#include <gtest/gtest.h>
#include <pcl/conversions.h>

namespace kinect3d {
namespace {

// An n x n grid of unit squares in z = 0 (two triangles each, facing +z), vertex normals +z, coloured.
void grid(int n, ViewCloud& v, std::vector<pcl::Vertices>& t) {
  v.clear();
  t.clear();
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      ViewPoint p;
      p.x = i, p.y = j, p.z = 0;
      p.normal_x = 0, p.normal_y = 0, p.normal_z = 1;
      p.r = 10, p.g = 20, p.b = 30;
      v.push_back(p);
    }
  }
  auto id = [n](int i, int j) { return static_cast<uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      pcl::Vertices a, b;
      a.vertices = {id(i, j), id(i + 1, j), id(i + 1, j + 1)};
      b.vertices = {id(i, j), id(i + 1, j + 1), id(i, j + 1)};
      t.push_back(a), t.push_back(b);
    }
  }
}

pcl::PolygonMesh toMesh(const ViewCloud& v, const std::vector<pcl::Vertices>& t) {
  pcl::PolygonMesh m;
  pcl::toPCLPointCloud2(v, m.cloud);
  m.polygons = t;
  return m;
}

TEST(MeshRepair, CheckCountsEachDefect) {
  ViewCloud v;
  std::vector<pcl::Vertices> t;
  grid(4, v, t);
  MeshQuality q = checkMesh(toMesh(v, t));
  EXPECT_TRUE(q.valid());
  EXPECT_EQ(q.boundary_edges, 16u);
  EXPECT_FALSE(q.watertight());
  t.push_back(t[3]);  // duplicate
  pcl::Vertices d;
  d.vertices = {0, 0, 1};  // degenerate
  t.push_back(d);
  std::swap(t[5].vertices[1], t[5].vertices[2]);  // flipped
  v[24].x = std::nanf("");
  q = checkMesh(toMesh(v, t));
  EXPECT_EQ(q.duplicate, 1u);
  EXPECT_EQ(q.degenerate, 3u);  // the repeated vertex, and the two triangles of the NaN corner
  EXPECT_EQ(q.nan_vertices, 1u);
  EXPECT_EQ(q.inconsistent_edges, 3u);
}

TEST(MeshRepair, CleanAndOrientGiveAValidMeshFacingTheNormals) {
  ViewCloud v;
  std::vector<pcl::Vertices> t;
  grid(4, v, t);
  t.push_back(t[3]);
  pcl::Vertices d;
  d.vertices = {0, 0, 1};
  t.push_back(d);
  for (size_t k = 0; k < t.size(); k += 3) std::swap(t[k].vertices[1], t[k].vertices[2]);
  cleanMesh(v, t);
  EXPECT_EQ(t.size(), 32u);
  orientMesh(v, t);
  const MeshQuality q = checkMesh(toMesh(v, t));
  EXPECT_TRUE(q.valid()) << q.inconsistent_edges;
  for (const auto& f : t) {
    const Eigen::Vector3f a = v[f.vertices[0]].getVector3fMap();
    const Eigen::Vector3f n = (v[f.vertices[1]].getVector3fMap() - a).cross(v[f.vertices[2]].getVector3fMap() - a);
    ASSERT_GT(n.z(), 0.f);
  }
}

TEST(MeshRepair, ClosesASmallHoleAndKeepsALargeOne) {
  ViewCloud v;
  std::vector<pcl::Vertices> t;
  grid(8, v, t);
  // Remove the 2 x 2 squares around vertex (2, 2) (8 triangles: a hole of 8 edges) and a 3 x 3 block (12 edges).
  std::vector<pcl::Vertices> kept;
  for (const auto& f : t) {
    Eigen::Vector3f c =
        (v[f.vertices[0]].getVector3fMap() + v[f.vertices[1]].getVector3fMap() + v[f.vertices[2]].getVector3fMap()) / 3;
    const int i = static_cast<int>(std::floor(c.x())), j = static_cast<int>(std::floor(c.y()));
    const bool small = i >= 1 && i <= 2 && j >= 1 && j <= 2;
    const bool large = i >= 4 && i <= 6 && j >= 4 && j <= 6;
    if (!small && !large) kept.push_back(f);
  }
  t = kept;
  const size_t before = checkMesh(toMesh(v, t)).boundary_edges;
  EXPECT_EQ(before, 32u + 8u + 12u);
  EXPECT_EQ(closeHoles(v, t, 10), 1u);
  const MeshQuality q = checkMesh(toMesh(v, t));
  EXPECT_EQ(q.boundary_edges, 32u + 12u);
  EXPECT_TRUE(q.valid()) << q.inconsistent_edges << " inconsistent, " << q.degenerate << " degenerate";
  EXPECT_EQ(q.non_manifold_edges, 0u);
  EXPECT_EQ(q.uncoloured, 0u);
}

}  // namespace
}  // namespace kinect3d
