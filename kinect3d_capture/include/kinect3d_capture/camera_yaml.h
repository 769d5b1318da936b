#pragma once
// ROS camera_info YAML (the format of camera_calibration_parsers / camera_info_manager), read and
// written with yaml-cpp so the stage stays ROS-free.
#include <string>

#include "kinect3d_capture/camera_intrinsics.h"

namespace kinect3d {

/// Throws InputError naming the file when it is missing, unparsable or lacks image size or K.
CameraIntrinsics readCameraYaml(const std::string& path);
void writeCameraYaml(const std::string& path, const CameraIntrinsics& intrinsics);

}  // namespace kinect3d
