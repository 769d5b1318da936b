#pragma once
// Triangle meshes for the turntable simulator: the object's surface in metres with its colour
// (vertex colours, a texture image with per-corner UVs, or one uniform colour), loaded from PLY/OBJ
// through PCL io or made by builtin_objects.h, and saved as PLY (reference.ply).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace kinect3d {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;       ///< Metres, in the mesh's own frame.
  std::vector<Eigen::Vector3i> triangles;      ///< Vertex indices, counter-clockwise seen from outside.
  std::vector<Eigen::Vector3f> vertex_colors;  ///< RGB in [0, 1], one per vertex, or empty.
  /// Texture image (CV_8UC3, RGB) addressed by `corner_uvs`; empty when the mesh is not textured.
  /// UVs are in texels of this image (not normalised) and wrap around (the image tiles).
  cv::Mat texture;
  std::vector<std::array<Eigen::Vector2f, 3>> corner_uvs;  ///< One UV triple per triangle, or empty.
  /// Colour used where a triangle has neither texture nor vertex colours, RGB in [0, 1].
  Eigen::Vector3f uniform_color{0.8f, 0.8f, 0.8f};
  /// A deliberately plain object: keep the uniform colour, never paint the procedural texture on it.
  bool plain = false;

  bool hasVertexColors() const { return !vertex_colors.empty() && vertex_colors.size() == vertices.size(); }
  bool hasTexture() const { return !texture.empty() && corner_uvs.size() == triangles.size(); }

  /// Axis-aligned bounds of the vertices; min = max = 0 for an empty mesh.
  void bounds(Eigen::Vector3f* min, Eigen::Vector3f* max) const;
  /// Largest triangle edge length (metres); tests use it to bound nearest-vertex searches.
  float maxEdgeLength() const;
  /// The same mesh with every vertex mapped by `t` (colours and UVs unchanged).
  TriangleMesh transformed(const Eigen::Isometry3f& t) const;
};

/// Loads a PLY or OBJ file (by extension, case-insensitive) with pcl::io into a mesh, multiplying
/// coordinates by `scale` (e.g. 0.001 for a model in millimetres). Vertex colours are kept when the
/// file has them (PLY red/green/blue or rgb fields). Polygons with more than 3 corners are fanned into
/// triangles. Throws InputError naming the file when it is missing, unreadable, of an unknown type, or
/// holds no triangles.
TriangleMesh loadMesh(const std::string& path, double scale = 1.0);

/// Writes the mesh (vertex positions, vertex colours when present, triangles) as a binary PLY with
/// pcl::io::savePLYFile. Throws InputError naming the file when it cannot be written.
void saveMeshPly(const std::string& path, const TriangleMesh& mesh);

}  // namespace kinect3d
