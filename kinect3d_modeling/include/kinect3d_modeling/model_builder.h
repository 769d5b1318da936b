#pragma once
// From registered views to the model (thesis 3.3): the partial clouds moved into the `object` frame and
// fused on a voxel grid, Moving Least Squares de-noising (3.3.1, eq. 3.5; PCL's MovingLeastSquares with a
// Gaussian weight theta and a polynomial g), and a triangulation of the smoothed points with vertex
// colours (3.3.2). PCL's GreedyProjectionTriangulation is the surface-local Delaunay triangulation:
// each neighbourhood is projected on its tangent plane and triangulated there, the same criterion as
// the thesis' Delaunay meshing [19] without needing a globally planar parameterisation.
#include <memory>
#include <vector>

#include <pcl/PolygonMesh.h>
#include <Eigen/Core>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct ModelBuilderParameters {
  /// Fusion voxel, metres: points of overlapping views within one voxel are averaged (position,
  /// colour, normal). 1 mm keeps the detail of views at 0.8 m (pixel footprint ~1.5 mm).
  float fusion_voxel = 0.001f;
  /// MLS (eq. 3.5): neighbourhood radius (metres) and the order of the polynomial g; 0 skips MLS.
  float mls_radius = 0.006f;
  int mls_polynomial_order = 2;
  /// Greedy projection triangulation: the largest edge length (metres) and the neighbour factor mu
  /// (an edge may be mu times the local point spacing).
  float mesh_max_edge = 0.008f;
  double mesh_mu = 2.8;
  int mesh_max_neighbours = 120;
  /// Statistical outlier removal before MLS (PCL StatisticalOutlierRemoval): neighbours and the
  /// standard-deviation multiplier; 0 neighbours skips it.
  int outlier_neighbours = 16;
  double outlier_stddev = 2.5;
};

struct ModelViewInput {
  ViewCloud::ConstPtr cloud;                           ///< In the view's optical frame, with normals.
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();  ///< view -> object
  /// The processed view (segmented, denoised, possibly super-resolved; cropped to the object with the
  /// principal point shifted, see ReconstructionPipelineParameters::kept_frame) whose depth, mask and
  /// colour fusion and colour blending read. Null when only the cloud is known (the modeling node).
  std::shared_ptr<const RGBDFrame> frame;
};

struct BuiltModel {
  ViewCloud::Ptr fused;     ///< Fused points in `object`.
  ViewCloud::Ptr smoothed;  ///< After outlier removal and MLS.
  pcl::PolygonMesh mesh;    ///< Triangles over `smoothed`, vertex colours.
  size_t triangles() const { return mesh.polygons.size(); }
};

class ModelBuilder {
 public:
  ModelBuilder() = default;
  explicit ModelBuilder(const ModelBuilderParameters& parameters) : parameters_(parameters) {}
  const ModelBuilderParameters& parameters() const { return parameters_; }

  /// Fuses the views, smooths and meshes. Throws InputError when no view has points.
  void compute(const std::vector<ModelViewInput>& views, BuiltModel& model) const;

 private:
  ModelBuilderParameters parameters_;
};

}  // namespace kinect3d
