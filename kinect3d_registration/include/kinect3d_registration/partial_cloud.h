#pragma once
// Partial clouds of single views (thesis 3.2.1 end / 3.2.2): the masked, registered depth and colour
// of one view back-projected to a coloured cloud with normals, optionally voxel-downsampled.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d {

/// The point type of registration: position (metres, the view's optical frame unless said
/// otherwise), colour and a unit normal pointing towards the camera that saw it.
using ViewPoint = pcl::PointXYZRGBNormal;
using ViewCloud = pcl::PointCloud<ViewPoint>;

struct PartialCloudParameters {
  /// Keep only pixels inside the object mask (when the frame has one).
  bool use_mask = true;
  /// Depth limits, metres.
  float min_depth = 0.2f;
  float max_depth = 4.0f;
  /// Voxel edge for downsampling, metres; 0 keeps every pixel. The voxel centroid keeps the mean
  /// colour of its points. 2 mm is about the Kinect v1 quantisation step at 0.8 m.
  float voxel_size = 0.002f;
  /// Half-size of the surface patch whose covariance gives the normal, metres (PCL
  /// IntegralImageNormalEstimation on the pixel grid, window sized at the object's mean depth).
  float normal_radius = 0.008f;
  /// PCL's max_depth_change_factor of the normals (IntegralImageNormalEstimation): neighbouring pixels whose
  /// depths differ by more than 2 (z + 1) times this (metres) are a depth border, and the normal window
  /// stops there (a point on it gets no normal and is dropped). Per sensor pixel: on a frame super-resolved
  /// by k (superResolutionFactor) neighbours are k times closer on the surface and differ k times less, so
  /// the factor is divided by k. Unscaled, the x2 views kept the steep, grazing strips beside depth jumps and
  /// silhouettes that the sensor's own pixels drop, and the turntable axis refinement, which fits the surface
  /// seen 40-140 degrees apart, followed them (simulated dragon, Kinect v1, 15 / 45 views, reconstruct
  /// --superres-factor 2: model RMSE 0.551 / 0.469 mm against 0.383 / 0.377 without super-resolution).
  float max_depth_change_factor = 0.01f;
};

/// The super-resolution factor recorded in frame.steps ("superres_x<k>_<method>", appended by the denoise
/// stage's DepthSuperResolution), 1 when none: how many frame pixels span one sensor pixel.
int superResolutionFactor(const RGBDFrame& frame);

/// Builds the cloud of one view: frameToCloud (kinect3d_capture, organised) -> integral-image normals
/// facing the camera -> VoxelGrid averaging position, colour and normal.
class PartialCloudBuilder {
 public:
  PartialCloudBuilder() = default;
  explicit PartialCloudBuilder(const PartialCloudParameters& parameters) : parameters_(parameters) {}
  const PartialCloudParameters& parameters() const { return parameters_; }

  /// Throws InputError when the frame is invalid (RGBDFrame::validate).
  void compute(const RGBDFrame& frame, ViewCloud& cloud) const;

 private:
  PartialCloudParameters parameters_;
};

/// Voxel-grid downsampling of a cloud with normals: positions, colours and normals are averaged per
/// voxel and the normals renormalised. Used for the combined model too.
void voxelDownsample(const ViewCloud& input, float voxel_size, ViewCloud& output);

/// Estimates normals of `cloud` in place with a radius search (viewpoint `viewpoint`), dropping points
/// with fewer than `min_neighbours` neighbours. Used for clouds read from files without normals.
void estimateNormals(ViewCloud& cloud, float radius, int min_neighbours,
                     const Eigen::Vector3f& viewpoint = Eigen::Vector3f::Zero());

}  // namespace kinect3d
