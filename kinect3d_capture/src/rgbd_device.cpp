#include "kinect3d_capture/rgbd_device.h"

#include <cstdio>
#include <iostream>

#include "kinect3d_capture/error.h"
#include "kinect3d_capture/folder_playback_device.h"
#include "kinect3d_capture/freenect_device.h"
#include "kinect3d_capture/openni2_device.h"

namespace kinect3d {

std::string DeviceMode::str() const {
  if (isDefault()) return "default";
  return std::to_string(width) + "x" + std::to_string(height) + "@" + std::to_string(fps);
}

DeviceMode DeviceMode::parse(const std::string& text) {
  if (text.empty() || text == "default") return {};
  DeviceMode m;
  char at = 0;
  int consumed = 0;
  const int n = std::sscanf(text.c_str(), "%dx%d%c%d%n", &m.width, &m.height, &at, &m.fps, &consumed);
  if (n == 2) {
    m.fps = 30;
  } else if (n != 4 || at != '@' || consumed != static_cast<int>(text.size())) {
    throw InputError("device mode '" + text + "': expected WIDTHxHEIGHT[@FPS], e.g. 640x480@30");
  }
  if (m.width <= 0 || m.height <= 0 || m.fps <= 0) throw InputError("device mode '" + text + "': values must be > 0");
  return m;
}

void RGBDDevice::warn(const std::string& message) const {
  if (warning_handler_) {
    warning_handler_(message);
  } else {
    std::cerr << "warning: " << message << std::endl;
  }
}

std::vector<std::string> deviceBackends() { return {"openni2", "freenect", "sim", "dataset"}; }

std::unique_ptr<RGBDDevice> createDevice(const std::string& spec, const DeviceOptions& options) {
  const size_t colon = spec.find(':');
  const std::string backend = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (backend == "openni2") return std::make_unique<OpenNI2Device>(arg, options);
  if (backend == "freenect") {
    int index = 0;
    if (!arg.empty()) {
      try {
        size_t used = 0;
        index = std::stoi(arg, &used);
        if (used != arg.size() || index < 0) throw std::invalid_argument(arg);
      } catch (const std::exception&) {
        throw InputError("device '" + spec + "': freenect takes a device index (freenect:0)");
      }
    }
    return std::make_unique<FreenectDevice>(index, options);
  }
  if (backend == "sim" || backend == "dataset") {
    if (arg.empty()) throw InputError("device '" + spec + "': " + backend + " needs a folder (" + backend + ":<dir>)");
    return std::make_unique<FolderPlaybackDevice>(arg, options, backend);
  }
  throw InputError("device '" + spec + "': unknown backend '" + backend +
                   "'; use openni2[:<uri|file.oni>], freenect[:<index>], sim:<views folder> or dataset:<folder>");
}

}  // namespace kinect3d
