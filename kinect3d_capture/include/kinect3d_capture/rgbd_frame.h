#pragma once
// The RGB-D frame every stage library works on, independent of ROS.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "kinect3d_capture/camera_intrinsics.h"

namespace kinect3d {

/// One registered RGB-D frame. `rgb`, `depth` and `mask` share one pixel grid described by
/// `intrinsics`. Depth is always float metres with NaN for "no measurement" inside the stages;
/// conversions to and from the REP 118 encodings live in depth_conversion.h and nowhere else.
struct RGBDFrame {
  cv::Mat rgb;    ///< CV_8UC3 in R, G, B channel order (as sensor_msgs rgb8); may be empty.
  cv::Mat depth;  ///< CV_32FC1 metres, NaN = invalid.
  cv::Mat mask;   ///< CV_8UC1, 255 = object, 0 = background; empty when not segmented.
  CameraIntrinsics intrinsics;
  double stamp = 0.0;     ///< Seconds (ROS time of the frame, or dataset timestamp).
  uint32_t view_id = 0;   ///< Index of the view in the scan.
  std::vector<std::string> steps;  ///< Processing steps applied, in order.

  int width() const { return depth.cols; }
  int height() const { return depth.rows; }
  bool hasColor() const { return !rgb.empty(); }
  bool hasMask() const { return !mask.empty(); }

  /// Throws InputError naming `what` when images are missing, of the wrong type or of
  /// mismatched sizes, or when the intrinsics do not match the image size.
  void validate(const std::string& what) const;
};

/// Fraction of pixels of a metric depth image that are invalid (NaN or <= 0).
double holeFraction(const cv::Mat& depth_m);

/// Minimum and maximum of the valid depths (metres); both NaN when there is none.
void depthRange(const cv::Mat& depth_m, double* min_m, double* max_m);

}  // namespace kinect3d
