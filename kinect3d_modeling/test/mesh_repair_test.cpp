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
  std::vector<ClosedHole> closed;
  EXPECT_EQ(closeHoles(v, t, 10, &closed), 1u);
  ASSERT_EQ(closed.size(), 1u);
  EXPECT_EQ(closed[0].edges, 8u);
  EXPECT_NEAR(closed[0].diameter, std::sqrt(8.f), 1e-5f);  // corner (1, 1) to corner (3, 3)
  EXPECT_NEAR((closed[0].centre - Eigen::Vector3f(2, 2, 0)).norm(), 0.f, 1e-5f);
  const MeshQuality q = checkMesh(toMesh(v, t));
  EXPECT_EQ(q.boundary_edges, 32u + 12u);
  EXPECT_TRUE(q.valid()) << q.inconsistent_edges << " inconsistent, " << q.degenerate << " degenerate";
  EXPECT_EQ(q.non_manifold_edges, 0u);
  EXPECT_EQ(q.uncoloured, 0u);
  EXPECT_EQ(q.components, 1u);
}

// An open tube (radius 1, height 2, n sides; normals facing out): its two rims are openings, their normals
// radial, across the fans a lid would make.
void tube(int n, ViewCloud& v, std::vector<pcl::Vertices>& t) {
  v.clear();
  t.clear();
  for (int z = 0; z <= 2; ++z) {
    for (int i = 0; i < n; ++i) {
      ViewPoint p;
      const double a = 2 * M_PI * i / n;
      p.x = std::cos(a), p.y = std::sin(a), p.z = z;
      p.normal_x = p.x, p.normal_y = p.y, p.normal_z = 0;
      p.r = p.g = p.b = 100;
      v.push_back(p);
    }
  }
  for (int z = 0; z < 2; ++z) {
    for (int i = 0; i < n; ++i) {
      const uint32_t a = z * n + i, b = z * n + (i + 1) % n, c = a + n, d = b + n;
      pcl::Vertices f, g;
      f.vertices = {a, b, d}, g.vertices = {a, d, c};
      t.push_back(f), t.push_back(g);
    }
  }
}

TEST(MeshRepair, AnOpeningWhoseRimFacesAlongTheFanStaysOpen) {
  ViewCloud v;
  std::vector<pcl::Vertices> t;
  tube(12, v, t);
  std::vector<ClosedHole> holes;
  EXPECT_EQ(closeHoles(v, t, 60, &holes, 0.5), 0u);
  ASSERT_EQ(holes.size(), 2u);
  for (const ClosedHole& h : holes) {
    EXPECT_FALSE(h.closed);
    EXPECT_NEAR(h.normal_agreement, 0.f, 1e-4f);
    EXPECT_EQ(h.edges, 12u);
  }
  EXPECT_EQ(checkMesh(toMesh(v, t)).boundary_edges, 24u);
  // Holes of at most check_edges edges skip the test; without the test the two rims get lids.
  const std::vector<pcl::Vertices> open = t;
  EXPECT_EQ(closeHoles(v, t, 60, nullptr, 0.5, 12), 2u);
  EXPECT_EQ(checkMesh(toMesh(v, t)).boundary_edges, 0u);
  t = open;
  EXPECT_EQ(closeHoles(v, t, 60, &holes, 0.5, 11), 0u);
  EXPECT_EQ(closeHoles(v, t, 60, &holes, 0.0), 2u);
  EXPECT_EQ(checkMesh(toMesh(v, t)).boundary_edges, 0u);
  // A hole in a flat grid has its rim's normals along the fan's normal: closed at any agreement up to 1.
  grid(6, v, t);
  std::vector<pcl::Vertices> kept;
  for (const auto& f : t) {
    const Eigen::Vector3f c =
        (v[f.vertices[0]].getVector3fMap() + v[f.vertices[1]].getVector3fMap() + v[f.vertices[2]].getVector3fMap()) / 3;
    if (!(c.x() > 2 && c.x() < 4 && c.y() > 2 && c.y() < 4)) kept.push_back(f);
  }
  holes.clear();
  EXPECT_EQ(closeHoles(v, kept, 20, &holes, 0.99), 1u);  // (20: not the grid's own 24-edge border)
  ASSERT_EQ(holes.size(), 1u);
  EXPECT_NEAR(holes[0].normal_agreement, 1.f, 1e-5f);
  EXPECT_TRUE(holes[0].closed);
}

TEST(MeshRepair, ComponentsAreJoinedByEdgesNotByASharedVertex) {
  ViewCloud v;
  std::vector<pcl::Vertices> t;
  grid(2, v, t);
  EXPECT_EQ(checkMesh(toMesh(v, t)).components, 1u);
  // A second grid beside the first: two components.
  ViewCloud w;
  std::vector<pcl::Vertices> u;
  grid(2, w, u);
  const uint32_t offset = static_cast<uint32_t>(v.size());
  for (auto p : w) p.x += 5, v.push_back(p);
  for (auto f : u) {
    for (auto& i : f.vertices) i += offset;
    t.push_back(f);
  }
  EXPECT_EQ(checkMesh(toMesh(v, t)).components, 2u);
  // A triangle touching the first grid's corner (2, 2) only at that vertex is a third.
  ViewPoint a = v[0], b = v[0];
  a.x = 3, a.y = 2, b.x = 3, b.y = 3;
  v.push_back(a), v.push_back(b);
  pcl::Vertices f;
  const auto n = static_cast<pcl::index_t>(v.size());
  f.vertices = {8, n - 2, n - 1};
  t.push_back(f);
  EXPECT_EQ(checkMesh(toMesh(v, t)).components, 3u);
}

}  // namespace
}  // namespace kinect3d
