#include "kinect3d_capture/triangle_mesh.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/obj_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

bool hasField(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  return std::any_of(cloud.fields.begin(), cloud.fields.end(), [&](const auto& f) { return f.name == name; });
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

void TriangleMesh::bounds(Eigen::Vector3f* min, Eigen::Vector3f* max) const {
  if (vertices.empty()) {
    *min = *max = Eigen::Vector3f::Zero();
    return;
  }
  *min = *max = vertices.front();
  for (const auto& v : vertices) {
    *min = min->cwiseMin(v);
    *max = max->cwiseMax(v);
  }
}

float TriangleMesh::maxEdgeLength() const {
  float longest = 0.0f;
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      longest = std::max(longest, (vertices[t[k]] - vertices[t[(k + 1) % 3]]).norm());
    }
  }
  return longest;
}

TriangleMesh TriangleMesh::transformed(const Eigen::Isometry3f& t) const {
  TriangleMesh out = *this;
  for (auto& v : out.vertices) v = t * v;
  return out;
}

TriangleMesh loadMesh(const std::string& path, double scale) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": mesh file not found");
  const std::string ext = lowerExtension(path);
  pcl::PolygonMesh polygon_mesh;
  int status = -1;
  if (ext == ".ply") {
    status = pcl::io::loadPLYFile(path, polygon_mesh);
  } else if (ext == ".obj") {
    status = pcl::io::loadOBJFile(path, polygon_mesh);
  } else {
    throw InputError(path + ": unknown mesh type '" + ext + "' (expected .ply or .obj)");
  }
  if (status < 0) throw InputError(path + ": cannot be read as a " + ext.substr(1) + " mesh");
  if (!hasField(polygon_mesh.cloud, "x") || !hasField(polygon_mesh.cloud, "y") || !hasField(polygon_mesh.cloud, "z")) {
    throw InputError(path + ": mesh vertices have no x, y, z");
  }

  TriangleMesh mesh;
  const bool has_color = hasField(polygon_mesh.cloud, "rgb") || hasField(polygon_mesh.cloud, "rgba");
  if (has_color) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    pcl::fromPCLPointCloud2(polygon_mesh.cloud, cloud);
    mesh.vertices.reserve(cloud.size());
    mesh.vertex_colors.reserve(cloud.size());
    for (const auto& p : cloud) {
      mesh.vertices.emplace_back(p.getVector3fMap() * static_cast<float>(scale));
      mesh.vertex_colors.emplace_back(p.r / 255.0f, p.g / 255.0f, p.b / 255.0f);
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    pcl::fromPCLPointCloud2(polygon_mesh.cloud, cloud);
    mesh.vertices.reserve(cloud.size());
    for (const auto& p : cloud) mesh.vertices.emplace_back(p.getVector3fMap() * static_cast<float>(scale));
  }

  const int n = static_cast<int>(mesh.vertices.size());
  for (const auto& polygon : polygon_mesh.polygons) {
    const auto& idx = polygon.vertices;
    for (size_t k = 2; k < idx.size(); ++k) {  // fan: (0, k-1, k)
      const Eigen::Vector3i t(static_cast<int>(idx[0]), static_cast<int>(idx[k - 1]), static_cast<int>(idx[k]));
      if ((t.array() < 0).any() || (t.array() >= n).any()) {
        throw InputError(path + ": a face refers to vertex " + std::to_string(t.maxCoeff()) + " of " +
                         std::to_string(n));
      }
      mesh.triangles.push_back(t);
    }
  }
  if (mesh.triangles.empty()) throw InputError(path + ": mesh has no faces (a point cloud is not a mesh)");
  return mesh;
}

void saveMeshPly(const std::string& path, const TriangleMesh& mesh) {
  pcl::PolygonMesh polygon_mesh;
  if (mesh.hasVertexColors()) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    cloud.reserve(mesh.vertices.size());
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      pcl::PointXYZRGB p;
      p.getVector3fMap() = mesh.vertices[i];
      const Eigen::Vector3f c = (mesh.vertex_colors[i] * 255.0f).cwiseMax(0.0f).cwiseMin(255.0f);
      p.r = static_cast<uint8_t>(c.x() + 0.5f);
      p.g = static_cast<uint8_t>(c.y() + 0.5f);
      p.b = static_cast<uint8_t>(c.z() + 0.5f);
      cloud.push_back(p);
    }
    pcl::toPCLPointCloud2(cloud, polygon_mesh.cloud);
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    cloud.reserve(mesh.vertices.size());
    for (const auto& v : mesh.vertices) cloud.emplace_back(v.x(), v.y(), v.z());
    pcl::toPCLPointCloud2(cloud, polygon_mesh.cloud);
  }
  polygon_mesh.polygons.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    pcl::Vertices face;
    using Index = decltype(face.vertices)::value_type;
    face.vertices = {static_cast<Index>(t[0]), static_cast<Index>(t[1]), static_cast<Index>(t[2])};
    polygon_mesh.polygons.push_back(face);
  }
  // Binary keeps full float precision (the ASCII writer rounds to a few digits).
  if (pcl::io::savePLYFileBinary(path, polygon_mesh) < 0) throw InputError(path + ": cannot write PLY mesh");
}

}  // namespace kinect3d
