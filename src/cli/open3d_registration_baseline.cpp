#include "cli/open3d_registration_baseline.h"

#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/ColoredICP.h>
#include <open3d/pipelines/registration/CorrespondenceChecker.h>
#include <open3d/pipelines/registration/Feature.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/utility/Logging.h>
#include <open3d/utility/Random.h>

namespace kinect3d::cli {
namespace {

namespace o3r = open3d::pipelines::registration;

open3d::geometry::PointCloud toOpen3d(const ViewCloud& cloud) {
  open3d::geometry::PointCloud out;
  out.points_.reserve(cloud.size());
  out.colors_.reserve(cloud.size());
  out.normals_.reserve(cloud.size());
  for (const auto& p : cloud) {
    out.points_.emplace_back(p.x, p.y, p.z);
    out.colors_.emplace_back(p.r / 255.0, p.g / 255.0, p.b / 255.0);
    out.normals_.emplace_back(p.normal_x, p.normal_y, p.normal_z);
  }
  return out;
}

}  // namespace

Open3dRegistrationResult open3dRansacColoredIcp(const ViewCloud& source, const ViewCloud& target, double voxel) {
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  open3d::utility::random::Seed(1);
  const open3d::geometry::PointCloud src = toOpen3d(source), tgt = toOpen3d(target);
  const auto src_down = src.VoxelDownSample(voxel), tgt_down = tgt.VoxelDownSample(voxel);
  const open3d::geometry::KDTreeSearchParamHybrid feature_param(5 * voxel, 100);
  const auto src_fpfh = o3r::ComputeFPFHFeature(*src_down, feature_param);
  const auto tgt_fpfh = o3r::ComputeFPFHFeature(*tgt_down, feature_param);
  const double distance = 1.5 * voxel;
  const o3r::CorrespondenceCheckerBasedOnEdgeLength edge(0.9);
  const o3r::CorrespondenceCheckerBasedOnDistance dist(distance);
  const auto coarse = o3r::RegistrationRANSACBasedOnFeatureMatching(
      *src_down, *tgt_down, *src_fpfh, *tgt_fpfh, true, distance, o3r::TransformationEstimationPointToPoint(false), 3,
      {std::cref(edge), std::cref(dist)}, o3r::RANSACConvergenceCriteria(100000, 0.999));
  Open3dRegistrationResult r;
  r.transform = coarse.transformation_;
  try {
    const auto fine = o3r::RegistrationColoredICP(src, tgt, 2 * voxel, coarse.transformation_,
                                                  o3r::TransformationEstimationForColoredICP(),
                                                  o3r::ICPConvergenceCriteria(1e-6, 1e-6, 30));
    r.transform = fine.transformation_;
    r.fitness = fine.fitness_;
    r.rmse = fine.inlier_rmse_;
  } catch (const std::exception&) {
    // Coloured ICP throws when the RANSAC pose leaves no correspondences: keep the RANSAC pose.
  }
  return r;
}

}  // namespace kinect3d::cli
