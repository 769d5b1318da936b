#pragma once
// Writes RGB-D frames to a rosbag with the driver topics of DESIGN.md section 2, as openni2_launch
// would record them in registered mode, so simulated scans replay into the node graph and into
// other ROS tools: <ns>/rgb/image_raw (rgb8), <ns>/rgb/camera_info, <ns>/depth_registered/image_raw
// (16UC1 mm), <ns>/depth_registered/camera_info, all in <ns>_rgb_optical_frame, plus the camera's
// static transforms on /tf_static (latched).
#include <memory>
#include <string>

#include <rosbag/bag.h>

#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d {

class DriverBagWriter {
 public:
  /// Creates the bag (overwriting it) and writes /tf_static at `first_stamp` (seconds, > 0):
  /// <ns>_link -> <ns>_rgb_optical_frame and <ns>_link -> <ns>_depth_optical_frame with the
  /// openni2_launch offsets. Throws InputError naming the file when it cannot be created.
  explicit DriverBagWriter(const std::string& path, double first_stamp, const std::string& camera_ns = "camera");
  ~DriverBagWriter();

  /// Writes the four image / camera_info messages of one frame, stamped frame.stamp (seconds, > 0).
  void write(const RGBDFrame& frame);
  void close();

  const std::string& path() const { return path_; }
  size_t written() const { return written_; }
  /// Topic names as written (with the leading slash).
  std::string rgbTopic() const { return "/" + ns_ + "/rgb/image_raw"; }
  std::string depthTopic() const { return "/" + ns_ + "/depth_registered/image_raw"; }

 private:
  std::string path_, ns_;
  rosbag::Bag bag_;
  size_t written_ = 0;
  bool open_ = false;
};

}  // namespace kinect3d
