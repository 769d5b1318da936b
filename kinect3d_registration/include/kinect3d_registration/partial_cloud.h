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
};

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
