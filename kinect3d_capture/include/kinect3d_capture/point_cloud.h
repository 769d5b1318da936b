#pragma once
// Back-projection of RGB-D frames to coloured PCL clouds.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d {

struct CloudOptions {
  /// Keep only pixels inside the mask (when the frame has one).
  bool use_mask = true;
  /// Keep the W x H organisation with NaN points for invalid pixels (is_dense = false);
  /// otherwise only valid points are returned.
  bool organized = false;
  /// Take every `stride`-th pixel in each direction.
  int stride = 1;
  /// Depth limits, metres; pixels outside are dropped.
  float min_depth = 0.0f;
  float max_depth = 1e9f;
};

/// Coloured cloud of a frame in its optical frame (REP 103, metres). Pixels without colour are white.
pcl::PointCloud<pcl::PointXYZRGB>::Ptr frameToCloud(const RGBDFrame& frame, const CloudOptions& options = {});

}  // namespace kinect3d
