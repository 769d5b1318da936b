#pragma once
// A recorded sequence of RGB-D frames with random access: a views folder, a TUM RGB-D folder or
// (in the ROS layer) a rosbag. Live devices are streams instead (rgbd_device.h).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_capture/trajectory.h"

namespace kinect3d {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// "views folder", "TUM RGB-D folder", "rosbag".
  virtual std::string kind() const = 0;
  virtual std::string path() const = 0;
  virtual size_t size() const = 0;
  /// Intrinsics shared by all frames.
  virtual CameraIntrinsics intrinsics() const = 0;
  /// Frame i (0 <= i < size()); throws InputError naming the file when it cannot be decoded.
  virtual RGBDFrame read(size_t i) const = 0;
  /// Ground-truth pose of frame i in the object / world frame, when the source has one.
  virtual std::optional<Eigen::Isometry3d> groundTruth(size_t i) const { return std::nullopt; }
};

/// Opens a views folder (has camera.yaml) or a TUM folder (has rgb.txt and depth.txt);
/// throws InputError saying which of the two it expected and what is missing.
std::unique_ptr<FrameSource> openFrameFolder(const std::string& path);

}  // namespace kinect3d
