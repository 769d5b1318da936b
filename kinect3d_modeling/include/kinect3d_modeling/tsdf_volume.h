#pragma once
// Volumetric fusion of the views with their final poses: a truncated signed distance function on a dense
// voxel grid (Curless & Levoy, SIGGRAPH 1996), each reading weighted by its sensor noise 1 / sigma(p)^2
// (ViewSamples, DepthNoiseModel) instead of KinectFusion's constant weight, and the surface extracted by
// marching cubes (Lorensen & Cline 1987; PCL's edge and triangle tables, pcl/surface/marching_cubes.h).
//
// Hand-written rather than a library's: OpenCV's cv::kinfu volumes are not in Debian's OpenCV build, Open3D's
// ScalableTSDFVolume takes no per-reading weights, and pcl::MarchingCubes builds its grid from a point cloud's
// implicit function (Hoppe / RBF), not from depth images.
//
// The surface is closed: a voxel no view saw near a surface is outside when some view saw past it (free
// space, or outside the object's silhouette: the mask) and inside otherwise (the unseen underside of an
// object on a turntable), so the mesh is watertight and needs no trimming.
#include <vector>

#include <pcl/PolygonMesh.h>
#include <Eigen/Core>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_modeling/view_samples.h"

namespace kinect3d {

struct TsdfParameters {
  float voxel_size = 0.001f;  ///< metres
  /// Truncation distance mu, metres: readings update voxels within mu in front of and behind them.
  float truncation = 0.004f;
};

class TsdfVolume {
 public:
  /// A grid over [min, max] (object frame, metres) grown by the truncation distance.
  TsdfVolume(const TsdfParameters& parameters, const Eigen::Vector3f& min, const Eigen::Vector3f& max);

  /// Fuses one view (`samples` of `frame`; pose = view -> object). Voxels in front of a reading by more than
  /// the truncation, and voxels outside the frame's mask, are marked as seen empty.
  void integrate(const RGBDFrame& frame, const ViewSamples& samples, const Eigen::Matrix4d& pose);

  /// Marching cubes of the zero level: shared vertices (one per grid edge crossing) with colour and the
  /// gradient normal, triangles facing out. Empty mesh when nothing was integrated.
  void extractMesh(pcl::PolygonMesh& mesh) const;

  /// Signed distance (metres, > 0 outside) at a voxel centre and its weight; for tests.
  float distance(int x, int y, int z) const;
  float weight(int x, int y, int z) const { return weight_[index(x, y, z)]; }
  Eigen::Vector3i dimensions() const { return dims_; }
  Eigen::Vector3f voxelCentre(int x, int y, int z) const {
    return origin_ + parameters_.voxel_size * Eigen::Vector3f(x, y, z);
  }
  size_t memoryBytes() const;

 private:
  size_t index(int x, int y, int z) const { return (static_cast<size_t>(z) * dims_.y() + y) * dims_.x() + x; }
  /// Value used by marching cubes: tsdf where observed, else +1 (seen empty) or -1 (never seen: inside).
  float level(size_t i) const;

  TsdfParameters parameters_;
  Eigen::Vector3f origin_;
  Eigen::Vector3i dims_;
  std::vector<float> tsdf_, weight_;
  /// Weighted sums of r, g, b and of the weights of readings within the truncation band.
  std::vector<Eigen::Vector4f, Eigen::aligned_allocator<Eigen::Vector4f>> colour_;
  std::vector<uint8_t> empty_;  ///< seen empty by some view
};

}  // namespace kinect3d
