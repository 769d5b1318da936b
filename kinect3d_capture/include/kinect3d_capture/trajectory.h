#pragma once
// TUM trajectory files: one pose per line, "t tx ty tz qx qy qz qw" (camera -> world), '#' comments.
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace kinect3d {

struct StampedPose {
  double stamp = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< camera (view) -> world (object)
};

/// Reads a TUM trajectory; throws InputError naming the file and line on a malformed line.
std::vector<StampedPose> readTumTrajectory(const std::string& path);
/// Writes a TUM trajectory (full double precision); throws InputError when the file cannot be written.
void writeTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses,
                        const std::string& comment = "");

}  // namespace kinect3d
