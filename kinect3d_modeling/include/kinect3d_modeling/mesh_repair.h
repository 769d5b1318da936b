#pragma once
// Checking and repairing triangle meshes (every mesh the modeling stage writes goes through these):
// removing NaN vertices and degenerate / duplicate triangles, orienting triangles consistently (a
// breadth-first walk over shared edges, each component then turned to agree with its vertex normals), and
// closing small holes (a boundary loop of at most max_edges edges gets a fan around its centroid). No
// library here does these on pcl::PolygonMesh (PCL's surface/processing has no hole filling; VTK's
// vtkFillHolesFilter would add VTK data conversions for one call).
#include <cstddef>
#include <vector>

#include <pcl/PolygonMesh.h>
#include <Eigen/Core>

#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct MeshQuality {
  size_t vertices = 0, triangles = 0;
  size_t nan_vertices = 0;        ///< vertices with a non-finite coordinate
  size_t degenerate = 0;          ///< triangles with a repeated vertex, an out-of-range index or zero area
  size_t duplicate = 0;           ///< triangles with the same three vertices as an earlier one
  size_t boundary_edges = 0;      ///< edges of one triangle
  size_t non_manifold_edges = 0;  ///< edges of more than two triangles
  size_t inconsistent_edges = 0;  ///< edges whose two triangles traverse them the same way (flipped normals)
  size_t uncoloured = 0;          ///< vertices without an rgb field or with colour 0 0 0
  size_t edges = 0;
  size_t components = 0;  ///< connected components of the valid triangles (over shared edges)
  bool watertight() const { return triangles > 0 && boundary_edges == 0 && non_manifold_edges == 0; }
  bool valid() const { return nan_vertices == 0 && degenerate == 0 && duplicate == 0 && inconsistent_edges == 0; }
  double boundaryFraction() const { return edges ? static_cast<double>(boundary_edges) / edges : 0.0; }
};

/// Counts the defects of `mesh` (its cloud must have x y z; rgb is checked when present).
MeshQuality checkMesh(const pcl::PolygonMesh& mesh);

/// Drops triangles with a non-finite or out-of-range vertex, a repeated vertex or zero area, and duplicates
/// of an earlier triangle; then drops vertices no triangle uses. Returns the triangles dropped.
size_t cleanMesh(ViewCloud& vertices, std::vector<pcl::Vertices>& triangles);

/// Orients each connected component consistently, facing its vertex normals on the whole; the triangles of
/// an edge that stays inconsistent (a non-orientable fold) are dropped. Returns the triangles flipped.
size_t orientMesh(const ViewCloud& vertices, std::vector<pcl::Vertices>& triangles);

/// Drops the connected components (over shared vertices) with fewer than `min_fraction` of the largest
/// component's triangles (stray surfaces of outliers), then the vertices no triangle uses. Returns the
/// triangles dropped.
size_t removeSmallComponents(ViewCloud& vertices, std::vector<pcl::Vertices>& triangles, double min_fraction);

/// A hole closeHoles found: its boundary loop's edge count, the loop's largest vertex-to-vertex distance (m),
/// the centre of its fan (the vertex a closed hole gets; a 3-edge loop gets one triangle instead), the mean
/// cosine between the rim's vertex normals and the fan's normal, and whether it was closed.
struct ClosedHole {
  size_t edges = 0;
  float diameter = 0.f;
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  float normal_agreement = 1.f;
  bool closed = false;
};

/// Closes each hole bounded by a simple loop of at most `max_edges` boundary edges with a fan around a new
/// centroid vertex (colour and normal averaged from the loop), in the orientation of its neighbours. A loop of
/// more than `check_edges` edges is closed only when the surface continues across it: the mean cosine between
/// the loop's vertex normals and the fan's normal is at least `min_normal_agreement` (an opening such as a
/// mug's mouth, an unseen underside or the gap between two parts has its rim's normals along the fan, ~0).
/// Returns the holes closed; `holes` (if given) gets every simple loop of at most `max_edges` edges, closed or
/// not.
size_t closeHoles(ViewCloud& vertices, std::vector<pcl::Vertices>& triangles, size_t max_edges,
                  std::vector<ClosedHole>* holes = nullptr, double min_normal_agreement = 0.0, size_t check_edges = 0);

}  // namespace kinect3d
