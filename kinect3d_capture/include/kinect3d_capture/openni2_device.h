#pragma once
// OpenNI2 devices (PrimeSense / Asus Xtion / Carmine, the Dummy driver) and .oni recordings.
// Debian's OpenNI2 has no driver for the Microsoft Kinect v1: use freenect_device.h for that.
#include <memory>
#include <string>

#include "kinect3d_capture/rgbd_device.h"

namespace kinect3d {

/// Colour and depth started together; hardware depth-to-colour registration and frame sync where
/// the device supports them (on file devices those calls fail by design and are tolerated: the
/// recording plays as recorded). Depth arrives in mm (or 100 um) and is converted with
/// depth_conversion.h. A frame is emitted once both streams have delivered a new image since the
/// previous frame, pairing the newest of each.
class OpenNI2Device : public RGBDDevice {
 public:
  /// uri: "" = the first device, an OpenNI2 URI (e.g. "Dummy"), or a path to an .oni file.
  explicit OpenNI2Device(const std::string& uri, const DeviceOptions& options = {});
  ~OpenNI2Device() override;

  std::string description() const override;
  void open() override;
  void start() override;
  GrabResult grab(RGBDFrame* frame, double timeout_s) override;
  void stop() override;
  CameraIntrinsics intrinsics() const override { return intrinsics_; }
  bool isLive() const override { return !is_file_; }

  /// Whether depth is registered to colour (hardware registration, or a recording made with it).
  bool registered() const { return registered_; }
  /// Frames in the recording (0 for live devices).
  int recordedFrames() const { return recorded_frames_; }
  /// URIs of the connected OpenNI2 devices.
  static std::vector<std::string> listDevices();

 private:
  struct Impl;
  std::string uri_;
  DeviceOptions options_;
  std::unique_ptr<Impl> impl_;
  CameraIntrinsics intrinsics_;
  bool is_file_ = false;
  bool registered_ = false;
  bool started_ = false;
  int recorded_frames_ = 0;
};

}  // namespace kinect3d
