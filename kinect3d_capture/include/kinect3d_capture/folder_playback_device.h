#pragma once
// A recorded folder streamed through the device interface: `sim` (a `kinect3d simulate` views folder
// played as if it were a live camera) and `dataset` (a views folder or TUM RGB-D folder at a set rate).
#include <chrono>
#include <memory>
#include <string>

#include "kinect3d_capture/frame_source.h"
#include "kinect3d_capture/rgbd_device.h"

namespace kinect3d {

/// Plays the frames of openFrameFolder(dir) in order, once. With options.realtime it paces them at
/// options.rate Hz like a camera (a consumer that is slower sees the newest frame: frames are dropped
/// as a live driver would); otherwise every frame is delivered as fast as it is read. Masks in the
/// folder are ground truth and are dropped unless options.include_masks. Stamps are wall-clock time
/// when realtime, else the folder's own timestamps (views folders: poses.txt, or index / rate).
class FolderPlaybackDevice : public RGBDDevice {
 public:
  /// kind: "sim" or "dataset" (only changes the description).
  FolderPlaybackDevice(const std::string& dir, const DeviceOptions& options = {}, const std::string& kind = "dataset");
  ~FolderPlaybackDevice() override;

  std::string description() const override;
  void open() override;
  void start() override;
  GrabResult grab(RGBDFrame* frame, double timeout_s) override;
  void stop() override {}
  CameraIntrinsics intrinsics() const override;
  bool isLive() const override { return false; }

  /// Frames in the folder (after open()).
  size_t size() const { return source_ ? source_->size() : 0; }

 private:
  std::string dir_;
  DeviceOptions options_;
  std::string kind_;
  std::unique_ptr<FrameSource> source_;
  size_t next_ = 0;
  std::chrono::steady_clock::time_point start_time_;
};

}  // namespace kinect3d
