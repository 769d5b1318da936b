#pragma once
// The outside baseline of `kinect3d bench registration`: Open3D's RANSAC on FPFH feature matches
// followed by coloured ICP (Park, Zhou & Koltun, ICCV 2017), as in Open3D's own pipelines. Kept in its
// own small library so that only the benchmark links Open3D; the interface speaks our cloud type.
#include <Eigen/Core>

#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d::cli {

struct Open3dRegistrationResult {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  ///< source -> target
  double fitness = 0.0;                                     ///< Open3D's fitness (inlier fraction)
  double rmse = 0.0;                                        ///< Open3D's inlier RMSE, metres
};

/// Voxel of the RANSAC / FPFH stage (the coloured ICP runs on the clouds as given, which carry normals
/// and colours); distances follow Open3D's examples (features 5 voxels, RANSAC 1.5 voxels).
Open3dRegistrationResult open3dRansacColoredIcp(const ViewCloud& source, const ViewCloud& target, double voxel);

}  // namespace kinect3d::cli
