#pragma once
// From registered views to the model (thesis 3.3). Each view's processed frame is read through the sensor
// model (view_samples.h: depth-edge / flying-pixel removal, per-reading weights 1 / sigma(p)^2 of
// DepthNoiseModel, sampling-aware for super-resolved frames), then fused with the final poses, one of:
//  - points: a weighted average per voxel (position, normal, colour), statistical outlier removal and Moving
//    Least Squares de-noising (3.3.1, eq. 3.5; Gaussian weight theta, polynomial g), each fused point weighted
//    by its summed reading weight (weighted_mls.h; pcl::MovingLeastSquares, unweighted, as an option);
//  - tsdf: a truncated signed distance volume with Curless-Levoy weights from the noise model and marching
//    cubes (tsdf_volume.h); its surface is closed (watertight).
// and meshed (3.3.2), one of:
//  - gp3: PCL's GreedyProjectionTriangulation, the surface-local Delaunay triangulation (each neighbourhood
//    projected on its tangent plane and triangulated there: the thesis' Delaunay criterion [19] without a
//    globally planar parameterisation), its small holes then closed (mesh_repair.h);
//  - poisson: pcl::Poisson (Kazhdan 2006), watertight; components away from the data are dropped;
//  - tsdf: the marching-cubes surface of the TSDF (needs fusion tsdf).
// Voxel, MLS and mesh radii default to multiples of the sensor's pixel footprint z / f at the views' median
// depth (f of the sensor grid, not of a super-resolved one), so they follow the data's sampling.
// Every mesh is cleaned (no NaN vertex, no degenerate or duplicate triangle), consistently oriented and
// every vertex coloured.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <pcl/PolygonMesh.h>
#include <Eigen/Core>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_modeling/mesh_repair.h"
#include "kinect3d_modeling/view_color_blender.h"
#include "kinect3d_modeling/view_samples.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

enum class FusionMethod { kPoints, kTsdf };
enum class MesherMethod { kGp3, kPoisson, kTsdf };
/// "points", "tsdf" / "gp3", "poisson", "tsdf"; throw InputError naming the value.
FusionMethod parseFusionMethod(const std::string& name);
MesherMethod parseMesherMethod(const std::string& name);
std::string toString(FusionMethod method);
std::string toString(MesherMethod method);

struct ModelBuilderParameters {
  FusionMethod fusion = FusionMethod::kPoints;
  MesherMethod mesher = MesherMethod::kGp3;
  /// Sensor model, edge removal, incidence limit (the noise model should be the scan's sensor).
  ViewSamplingParameters sampling;
  /// Fusion voxel, metres; 0 = voxel_footprints sensor-pixel footprints at the views' median depth.
  float fusion_voxel = 0.f;
  float voxel_footprints = 0.75f;
  /// MLS (eq. 3.5): radius (metres; 0 = mls_footprints footprints) and the polynomial order of g; a
  /// negative radius skips MLS.
  float mls_radius = 0.f;
  float mls_footprints = 4.5f;
  int mls_polynomial_order = 2;
  /// MLS weighs each fused point by its confidence (the summed 1 / sigma^2 of its readings; weighted_mls.h),
  /// so the fit is that of the readings and improves with the views; false = pcl::MovingLeastSquares, every
  /// fused point alike (the model then stops improving past ~15 views: the noise's tails fill the voxels
  /// around the surface with weak points that count as much as the strong ones).
  bool mls_weighted = true;
  /// Weighted MLS leaves out neighbours whose normal is more than acos(this) from the query's (the other
  /// side of a thin wall; WeightedMlsParameters::min_normal_agreement); <= -1 keeps all.
  double mls_normal_agreement = 0.5;
  /// MLS fits (and so the model's points) at about one fused point per cell of this many fusion voxels; each
  /// fit still uses every fused point within the radius. Fused points lie in a shell about two voxels thick
  /// (the readings' noise), so fitting every one of them gives about twice the points a surface sampled once per
  /// voxel has, and MLS, GP3, colour and evaluation pay for all of them. Stratified: each cell keeps its share
  /// (cells / points) of its points, its most confident ones, the fraction drawn at random per cell, so stray
  /// points are thinned like the surface. 0 fits at every fused point.
  float mls_sample_voxels = 1.5f;
  /// Greedy projection triangulation: the largest edge (metres; 0 = 6 voxels) and mu (an edge may be mu
  /// times the local point spacing).
  float mesh_max_edge = 0.f;
  double mesh_mu = 2.8;
  int mesh_max_neighbours = 120;
  /// Holes of the GP3 mesh bounded by at most max_hole_edges edges are closed (0 keeps them); those of more
  /// than hole_check_edges edges only when the surface continues across them: the rim's vertex normals agree
  /// with the fan's normal, mean cosine at least hole_normal_agreement (closeHoles in mesh_repair.h). Measured
  /// on 32 simulated scans (README): nearly every hole of more than 60 edges is an opening (an unseen underside,
  /// a mug's mouth, a gap between parts; agreement < 0.7) whose fan would lie 4-35 mm off the true surface.
  size_t max_hole_edges = 250;
  size_t hole_check_edges = 60;
  double hole_normal_agreement = 0.7;
  /// Confidence: fused voxels whose summed weight (sum of 1 / sigma^2 of their readings) is below this
  /// fraction of the median voxel's are dropped (seen by few views, or only at grazing angles); 0 keeps all.
  float min_confidence = 0.1f;
  /// Statistical outlier removal before MLS (PCL StatisticalOutlierRemoval); 0 neighbours skips it.
  int outlier_neighbours = 16;
  double outlier_stddev = 2.5;
  /// TSDF truncation in voxels.
  float tsdf_truncation_voxels = 4.f;
  /// Poisson octree depth.
  int poisson_depth = 9;
  /// Threads of the parallel steps (sampling, TSDF integration, MLS).
  int threads = 2;
  /// Used only for views given as clouds (no frame): the focal length (px) of their sensor.
  double cloud_focal_px = 525.0;
  /// The mesh's vertex colours from the views' images, after meshing (view_color_blender.h); needs
  /// ModelViewInput::frame, else (or with mode kFused) the colours of the fused points stay.
  ViewColorBlenderParameters color;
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
  ViewCloud::Ptr fused;           ///< Fused points in `object` (voxel averages, or the TSDF surface's vertices).
  ViewCloud::Ptr smoothed;        ///< The model's points: after outlier removal and MLS (points), or = fused (tsdf).
  pcl::PolygonMesh mesh;          ///< Triangles with vertex colours and normals.
  MeshQuality quality;            ///< checkMesh(mesh)
  std::vector<ClosedHole> holes;  ///< The holes closeHoles found in the mesh, closed or not (object frame).
  float voxel = 0, mls_radius = 0, footprint = 0;  ///< The radii used (metres).
  size_t removed_edge_pixels = 0;                  ///< Depth-edge / flying / silhouette pixels removed.
  std::map<std::string, double> milliseconds;      ///< sampling, fusion, mls, meshing, color
  ColorBlendStats color;                           ///< How the mesh's vertex colours were made.
  size_t triangles() const { return mesh.polygons.size(); }
};

class ModelBuilder {
 public:
  ModelBuilder() = default;
  explicit ModelBuilder(const ModelBuilderParameters& parameters) : parameters_(parameters) {}
  const ModelBuilderParameters& parameters() const { return parameters_; }

  /// Fuses the views, smooths and meshes. Throws InputError when no view has points, or the tsdf fusion or
  /// mesher is asked for views without frames.
  /// `points_ready`, when given, is called on this thread as soon as the model's points are final
  /// (BuiltModel::smoothed, before meshing and colour, which only read them): a caller may hand the pointer
  /// to another thread and measure or write the points while the mesh is being made (meshing is GP3's
  /// sequential greedy growth, one core; `kinect3d reconstruct` evaluates the points on the other). Nothing
  /// compute() does depends on what the callback does.
  void compute(const std::vector<ModelViewInput>& views, BuiltModel& model,
               const std::function<void(ViewCloud::ConstPtr)>& points_ready = nullptr) const;

 private:
  ModelBuilderParameters parameters_;
};

}  // namespace kinect3d
