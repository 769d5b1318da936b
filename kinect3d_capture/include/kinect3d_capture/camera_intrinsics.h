#pragma once
// Pinhole camera model of a registered RGB-D frame (colour, depth and mask share one pixel grid).
#include <string>
#include <vector>

#include <Eigen/Core>

namespace kinect3d {

/// Pinhole intrinsics in pixels with the ROS / OpenCV convention: pixel (u, v) integer coordinates
/// address pixel centres, so the principal point of a W x H image is near ((W-1)/2, (H-1)/2).
struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  /// Distortion model name and coefficients as in sensor_msgs/CameraInfo; the pipeline assumes
  /// rectified images (all zero), they are carried through for the record.
  std::string distortion_model = "plumb_bob";
  std::vector<double> distortion;
  std::string camera_name = "camera";

  bool valid() const { return width > 0 && height > 0 && fx > 0 && fy > 0; }

  /// Intrinsics of the same camera after resizing the images by `factor` (2 = twice as many
  /// pixels per side). Pixel-centre convention: a point at pixel-centre coordinate u maps to
  /// (u + 0.5) * factor - 0.5, so cx' = (cx + 0.5) * factor - 0.5 and fx' = fx * factor.
  CameraIntrinsics scaled(double factor) const;

  /// Default Kinect v1 registered depth/colour intrinsics at 640x480 (f = 525 px, centre 319.5/239.5).
  static CameraIntrinsics kinect1();
  /// Default Kinect v2 depth intrinsics at 512x424.
  static CameraIntrinsics kinect2();

  /// 3D point (optical frame, metres) of pixel (u, v) at depth z (metres).
  Eigen::Vector3f backProject(float u, float v, float z) const {
    return {static_cast<float>((u - cx) * z / fx), static_cast<float>((v - cy) * z / fy), z};
  }
  /// Pixel coordinates of a 3D point in the optical frame; z must be > 0.
  Eigen::Vector2f project(const Eigen::Vector3f& p) const {
    return {static_cast<float>(fx * p.x() / p.z() + cx), static_cast<float>(fy * p.y() / p.z() + cy)};
  }
};

}  // namespace kinect3d
