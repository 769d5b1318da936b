#pragma once
// The one pose error the CLI scores estimated camera poses by against the ground truth (`experiment`'s
// Tables 3-2 / 3-3, `bench registration`, `bench alignment`).
#include <cmath>

#include <Eigen/Geometry>

namespace kinect3d::cli {

struct PoseError {
  double rotation_deg = NAN;    ///< The angle of the rotation between the two poses.
  double translation_mm = NAN;  ///< How far apart the two poses put the point.
};

/// `estimated` against `truth` (two view -> object poses, or two relative poses): the angle of
/// R_truth^T R_estimated and the distance between the estimated and the true position of `point` (in the
/// view's frame: the origin is the camera centre, a view's cloud centroid weighs the rotation error at the
/// object as well).
inline PoseError poseError(const Eigen::Matrix4d& estimated, const Eigen::Matrix4d& truth,
                           const Eigen::Vector3d& point = Eigen::Vector3d::Zero()) {
  const Eigen::Matrix3d r = truth.topLeftCorner<3, 3>().transpose() * estimated.topLeftCorner<3, 3>();
  PoseError e;
  e.rotation_deg = Eigen::AngleAxisd(r).angle() * 180.0 / M_PI;
  e.translation_mm = ((estimated - truth) * point.homogeneous()).head<3>().norm() * 1e3;
  return e;
}

}  // namespace kinect3d::cli
