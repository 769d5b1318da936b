#pragma once
// The KinectFusion-style baseline of `kinect3d experiment` (Tables 3-2 / 3-3): frame-to-frame RGB-D
// odometry (Open3D's hybrid photometric + geometric term, Park et al. ICCV 2017 / Steinbruecker et al. 2011,
// the camera tracking KinectFusion-style pipelines use) and TSDF fusion (Curless & Levoy 1996; Open3D's
// ScalableTSDFVolume, marching cubes) of the same masked frames ours gets. Like KinectFusion it tracks
// each frame from the previous one and loses track when the motion between frames is too large; a lost
// frame is counted (the thesis' "Failed") and integrated with the constant-velocity guess. In the same
// small Open3D library as the registration benchmark's baseline.
#include <vector>

#include <Eigen/Core>

#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d::cli {

struct KinfuBaselineParameters {
  double voxel = 0.001;          ///< TSDF voxel (m)
  double truncation = 0.005;     ///< TSDF truncation (m)
  double depth_diff_max = 0.02;  ///< odometry correspondence gate (m)
  double depth_max = 2.0;        ///< m
  /// Mesh clean-up a user of a TSDF mesh does: connected components with fewer triangles than this fraction
  /// of the largest one (floating fragments marching cubes makes from noisy silhouette pixels) are dropped.
  /// 0 keeps the raw marching-cubes mesh.
  double min_component_fraction = 0.01;
};

struct KinfuBaselineResult {
  std::vector<Eigen::Matrix4d> poses;     ///< view -> first view
  int lost = 0;                           ///< frames whose odometry failed
  std::vector<Eigen::Vector3f> vertices;  ///< TSDF mesh vertices (first view's frame)
  size_t triangles = 0;
  size_t dropped_vertices = 0;  ///< in the components `min_component_fraction` dropped
  double milliseconds = 0;
};

/// `frames` carry masks (pixels outside are not used). Throws InputError on frames without colour.
KinfuBaselineResult open3dKinfuBaseline(const std::vector<RGBDFrame>& frames, const KinfuBaselineParameters& p = {});

/// The baseline's fusion alone: the same TSDF integration and marching cubes of `frames` at the given
/// `poses` (view -> first view, e.g. the ground truth) instead of tracked ones, so an experiment can tell the
/// baseline's tracking error from its fusion error. `lost` is 0. Throws InputError when the counts differ or
/// a frame has no colour.
KinfuBaselineResult open3dTsdfFusion(const std::vector<RGBDFrame>& frames, const std::vector<Eigen::Matrix4d>& poses,
                                     const KinfuBaselineParameters& p = {});

}  // namespace kinect3d::cli
