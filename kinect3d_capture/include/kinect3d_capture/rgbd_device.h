#pragma once
// One interface for every RGB-D source that streams like a camera: OpenNI2 devices and .oni files
// (openni2_device.h), the Microsoft Kinect v1 through libfreenect (freenect_device.h), and views /
// TUM folders replayed as if live (folder_playback_device.h). Each yields registered RGBDFrames:
// colour and depth on one pixel grid, depth in metres with NaN invalid.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d {

/// A streaming resolution and rate. width == 0 means "the default": 640x480 @ 30 Hz when the
/// device offers it, otherwise the device's own mode (with a warning).
struct DeviceMode {
  int width = 0;
  int height = 0;
  int fps = 0;

  bool isDefault() const { return width == 0; }
  bool operator==(const DeviceMode& o) const { return width == o.width && height == o.height && fps == o.fps; }
  /// "640x480@30".
  std::string str() const;
  /// Parses "640x480@30" or "640x480" (fps 30); "" or "default" gives the default mode. Throws InputError.
  static DeviceMode parse(const std::string& text);
};

/// What a device does; the same options reach every backend, each uses the ones that apply.
struct DeviceOptions {
  DeviceMode mode;
  /// Recordings (.oni files, folders): true plays at the recorded pace (folders: at `rate`),
  /// false as fast as the consumer reads. Live devices always stream at their own pace.
  bool realtime = false;
  /// Folder playback rate in Hz when realtime (the Kinect's 30 Hz by default).
  double rate = 30.0;
  /// ROS camera_info YAML files overriding the device's colour / depth intrinsics ("" = none).
  /// The colour file describes the registered frames' pixel grid.
  std::string rgb_camera_info;
  std::string depth_camera_info;
  /// Folder playback: also deliver the folder's mask/ images (ground truth). Off by default so a
  /// simulated scan goes through segmentation like a live one.
  bool include_masks = false;
};

enum class GrabResult {
  kFrame,        ///< A new registered frame was written.
  kTimeout,      ///< Nothing complete arrived within the timeout (a live stream may have stalled).
  kEndOfStream,  ///< A recording has no more frames; further grabs return kEndOfStream.
};

class RGBDDevice {
 public:
  using WarningHandler = std::function<void(const std::string&)>;
  virtual ~RGBDDevice() = default;

  /// Human-readable name, e.g. "OpenNI2 file kinect_v1_12frames.oni".
  virtual std::string description() const = 0;
  /// Opens the device and configures its streams. Throws InputError naming the device and the fault:
  /// no device connected, a URI or file that does not open, a file without frames, an unsupported
  /// mode (listing the supported ones).
  virtual void open() = 0;
  /// Starts colour and depth together. Throws InputError when a stream does not start.
  virtual void start() = 0;
  /// Waits at most timeout_s seconds for the next synchronised colour + depth pair. Never blocks longer
  /// than the timeout (plus the time to decode one frame). Throws InputError when the device fails
  /// (e.g. unplugged).
  virtual GrabResult grab(RGBDFrame* frame, double timeout_s) = 0;
  /// Stops the streams; safe to call twice and before start(). The destructor stops and closes.
  virtual void stop() = 0;
  /// Intrinsics of the registered frames; valid after open().
  virtual CameraIntrinsics intrinsics() const = 0;
  /// False for recordings (files, folders), whose end is reported as kEndOfStream.
  virtual bool isLive() const = 0;
  /// Frames delivered since start().
  size_t framesDelivered() const { return frames_delivered_; }

  /// Where warnings go (default: stderr with the device description). Warnings are conditions that
  /// do not stop streaming: a file device ignoring setVideoMode, registration not available, ...
  void setWarningHandler(WarningHandler handler) { warning_handler_ = std::move(handler); }

 protected:
  void warn(const std::string& message) const;
  size_t frames_delivered_ = 0;

 private:
  WarningHandler warning_handler_;
};

/// Creates (does not open) a device from a specification:
///   "openni2"               the first OpenNI2 device
///   "openni2:<uri>"         an OpenNI2 device URI, "Dummy", or a path to an .oni recording
///   "freenect", "freenect:<index>"   a Kinect v1 through libfreenect
///   "sim:<folder>"          a views folder (e.g. from `kinect3d simulate`) streamed as if live
///   "dataset:<folder>"      a views folder or TUM RGB-D folder streamed at options.rate
/// Throws InputError for an unknown backend.
std::unique_ptr<RGBDDevice> createDevice(const std::string& spec, const DeviceOptions& options = {});

/// Names accepted before the ':' in createDevice.
std::vector<std::string> deviceBackends();

}  // namespace kinect3d
