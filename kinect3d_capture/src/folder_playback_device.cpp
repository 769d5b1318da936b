#include "kinect3d_capture/folder_playback_device.h"

#include <cmath>
#include <thread>

#include "kinect3d_capture/camera_yaml.h"
#include "kinect3d_capture/error.h"

namespace kinect3d {

using Clock = std::chrono::steady_clock;

FolderPlaybackDevice::FolderPlaybackDevice(const std::string& dir, const DeviceOptions& options,
                                           const std::string& kind)
    : dir_(dir), options_(options), kind_(kind) {}

FolderPlaybackDevice::~FolderPlaybackDevice() = default;

std::string FolderPlaybackDevice::description() const {
  return (kind_ == "sim" ? "simulated camera on " : "dataset ") + dir_;
}

void FolderPlaybackDevice::open() {
  if (source_) return;
  if (options_.realtime && !(options_.rate > 0)) {
    throw InputError(description() + ": rate must be > 0 Hz, got " + std::to_string(options_.rate));
  }
  source_ = openFrameFolder(dir_);
  if (!options_.mode.isDefault()) {
    const CameraIntrinsics k = source_->intrinsics();
    if (k.width != options_.mode.width || k.height != options_.mode.height) {
      throw InputError(description() + ": mode " + options_.mode.str() + " is not supported; the folder holds " +
                       std::to_string(k.width) + "x" + std::to_string(k.height) + " frames");
    }
  }
}

CameraIntrinsics FolderPlaybackDevice::intrinsics() const {
  if (!source_) return {};
  if (!options_.rgb_camera_info.empty()) return readCameraYaml(options_.rgb_camera_info);
  return source_->intrinsics();
}

void FolderPlaybackDevice::start() {
  if (!source_) open();
  next_ = 0;
  frames_delivered_ = 0;
  start_time_ = Clock::now();
}

GrabResult FolderPlaybackDevice::grab(RGBDFrame* frame, double timeout_s) {
  if (!source_) start();
  if (next_ >= source_->size()) return GrabResult::kEndOfStream;
  size_t index = next_;
  if (options_.realtime) {
    // Frame i is "exposed" at start + i / rate; wait for the next one, or skip to the newest when late.
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_time_).count();
    const size_t due = static_cast<size_t>(std::floor(elapsed * options_.rate));
    if (due > index) {
      const size_t newest = std::min(due, source_->size() - 1);
      warn(description() + ": reading is slower than " + std::to_string(options_.rate) + " Hz; skipped " +
           std::to_string(newest - index) + " frame(s) as a live camera would");
      index = newest;
    }
    const double wait = index / options_.rate - elapsed;
    if (wait > timeout_s) {
      std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
      return GrabResult::kTimeout;
    }
    if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }
  RGBDFrame out = source_->read(index);
  if (!options_.include_masks) out.mask.release();
  const CameraIntrinsics k = intrinsics();
  if (k.width != out.depth.cols || k.height != out.depth.rows) {
    throw InputError(options_.rgb_camera_info + ": calibration is for " + std::to_string(k.width) + "x" +
                     std::to_string(k.height) + " but " + description() + " holds " + std::to_string(out.depth.cols) +
                     "x" + std::to_string(out.depth.rows) + " frames");
  }
  out.intrinsics = k;
  if (options_.realtime) {
    out.stamp = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  }  // else: the folder's own stamp (poses.txt / TUM timestamps, or the view index)
  out.view_id = static_cast<uint32_t>(frames_delivered_);
  out.steps = {"capture:" + kind_};
  *frame = std::move(out);
  // The camera's clock starts with the first frame delivered, so reading it does not count as lateness.
  if (frames_delivered_ == 0) start_time_ = Clock::now();
  next_ = index + 1;
  ++frames_delivered_;
  return GrabResult::kFrame;
}

}  // namespace kinect3d
