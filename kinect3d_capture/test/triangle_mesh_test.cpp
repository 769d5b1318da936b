#include "kinect3d_capture/triangle_mesh.h"

#include <fstream>

#include <gtest/gtest.h>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_test/shared_data.h"

namespace {

using kinect3d::TriangleMesh;

TEST(TriangleMesh, PlyRoundTripKeepsVerticesTrianglesAndColours) {
  TriangleMesh mesh = kinect3d::makePlainCylinder();
  mesh.vertex_colors.assign(mesh.vertices.size(), Eigen::Vector3f(1.0f, 0.5f, 0.0f));
  const std::string path = kinect3d_test::scratchDir("mesh_round_trip") + "/mesh.ply";
  kinect3d::saveMeshPly(path, mesh);
  const TriangleMesh back = kinect3d::loadMesh(path);
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  ASSERT_EQ(back.triangles.size(), mesh.triangles.size());
  ASSERT_TRUE(back.hasVertexColors());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) EXPECT_EQ(back.vertices[i], mesh.vertices[i]) << i;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) EXPECT_EQ(back.triangles[t], mesh.triangles[t]) << t;
  EXPECT_NEAR(back.vertex_colors[0].y(), 128.0f / 255.0f, 1e-6);
}

TEST(TriangleMesh, ObjQuadsAreFannedAndScaled) {
  const std::string path = kinect3d_test::scratchDir("mesh_obj") + "/quad.obj";
  std::ofstream(path) << "v 0 0 0\nv 1000 0 0\nv 1000 1000 0\nv 0 1000 0\nf 1 2 3 4\n";
  const TriangleMesh mesh = kinect3d::loadMesh(path, 0.001);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_FALSE(mesh.hasVertexColors());
  Eigen::Vector3f lo, hi;
  mesh.bounds(&lo, &hi);
  EXPECT_TRUE(hi.isApprox(Eigen::Vector3f(1, 1, 0)));
  EXPECT_NEAR(mesh.maxEdgeLength(), std::sqrt(2.0f), 1e-6);
}

TEST(TriangleMesh, BadFilesAreRejectedByName) {
  const std::string dir = kinect3d_test::scratchDir("mesh_bad");
  std::ofstream(dir + "/cloud.ply") << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                       "property float z\nend_header\n0 0 0\n";
  std::ofstream(dir + "/mesh.stl") << "solid nothing\n";
  for (const std::string& bad : {dir + "/missing.ply", dir + "/cloud.ply", dir + "/mesh.stl"}) {
    try {
      kinect3d::loadMesh(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const kinect3d::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
