#pragma once
// A rosbag of driver topics as a FrameSource: openni2_launch / our driver topics
// (camera/depth_registered/image_raw 16UC1 or mono16 mm, .../image or .../hw_registered/image_rect
// 32FC1 m, camera/rgb/image_raw or image_rect_color) or the TUM RGB-D bags
// (camera/depth/image 32FC1 m, camera/rgb/image_color). Topics are found by name suffix, so any
// camera namespace works.
#include <string>
#include <vector>

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "kinect3d_capture/frame_source.h"

namespace kinect3d {

class BagFrameSource : public FrameSource {
 public:
  /// Opens the bag and indexes rgb/depth pairs (nearest stamps within max_difference seconds).
  /// Throws InputError on an unreadable or corrupt bag, missing depth or colour topics, or no
  /// camera_info (unless `fallback` intrinsics are valid).
  explicit BagFrameSource(const std::string& path, double max_difference = 0.02,
                          const CameraIntrinsics& fallback = CameraIntrinsics());

  std::string kind() const override { return "rosbag"; }
  std::string path() const override { return path_; }
  size_t size() const override { return pairs_.size(); }
  CameraIntrinsics intrinsics() const override { return intrinsics_; }
  RGBDFrame read(size_t i) const override;

  const std::string& rgbTopic() const { return rgb_topic_; }
  const std::string& depthTopic() const { return depth_topic_; }

 private:
  std::string path_, rgb_topic_, depth_topic_;
  CameraIntrinsics intrinsics_;
  std::vector<std::pair<sensor_msgs::Image::ConstPtr, sensor_msgs::Image::ConstPtr>> pairs_;  // rgb, depth
};

/// True when the path looks like a bag (by its extension).
bool isBagPath(const std::string& path);

}  // namespace kinect3d
