#include "kinect3d_capture/openni2_device.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <thread>

#include <OpenNI.h>
#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/camera_yaml.h"
#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

using Clock = std::chrono::steady_clock;

std::string lastError() {
  std::string e = openni::OpenNI::getExtendedError();
  while (!e.empty() && (e.back() == '\n' || e.back() == ' ' || e.back() == '\t')) e.pop_back();
  while (!e.empty() && (e.front() == '\n' || e.front() == '\t' || e.front() == ' ')) e.erase(e.begin());
  return e.empty() ? "no details from OpenNI2" : e;
}

bool decodableDepth(openni::PixelFormat f) {
  return f == openni::PIXEL_FORMAT_DEPTH_1_MM || f == openni::PIXEL_FORMAT_DEPTH_100_UM;
}
bool decodableColor(openni::PixelFormat f) {
  return f == openni::PIXEL_FORMAT_RGB888 || f == openni::PIXEL_FORMAT_YUV422 || f == openni::PIXEL_FORMAT_YUYV ||
         f == openni::PIXEL_FORMAT_GRAY8;
}

const char* formatName(openni::PixelFormat f) {
  switch (f) {
    case openni::PIXEL_FORMAT_DEPTH_1_MM:
      return "DEPTH_1_MM";
    case openni::PIXEL_FORMAT_DEPTH_100_UM:
      return "DEPTH_100_UM";
    case openni::PIXEL_FORMAT_SHIFT_9_2:
      return "SHIFT_9_2";
    case openni::PIXEL_FORMAT_SHIFT_9_3:
      return "SHIFT_9_3";
    case openni::PIXEL_FORMAT_RGB888:
      return "RGB888";
    case openni::PIXEL_FORMAT_YUV422:
      return "YUV422";
    case openni::PIXEL_FORMAT_GRAY8:
      return "GRAY8";
    case openni::PIXEL_FORMAT_GRAY16:
      return "GRAY16";
    case openni::PIXEL_FORMAT_JPEG:
      return "JPEG";
    case openni::PIXEL_FORMAT_YUYV:
      return "YUYV";
  }
  return "unknown";
}

DeviceMode toMode(const openni::VideoMode& m) { return {m.getResolutionX(), m.getResolutionY(), m.getFps()}; }

std::string modeList(const openni::Array<openni::VideoMode>& modes) {
  std::ostringstream s;
  for (int i = 0; i < modes.getSize(); ++i) {
    if (i) s << ", ";
    s << toMode(modes[i]).str() << " " << formatName(modes[i].getPixelFormat());
  }
  return modes.getSize() ? s.str() : std::string("none");
}

/// Intrinsics of a w x h grid seen through a field of view (radians); 0 when the driver does not say.
bool intrinsicsFromFov(float hfov, float vfov, int w, int h, CameraIntrinsics* k) {
  if (!(hfov > 0.01f) || !(vfov > 0.01f)) return false;
  k->width = w;
  k->height = h;
  k->fx = 0.5 * w / std::tan(0.5 * hfov);
  k->fy = 0.5 * h / std::tan(0.5 * vfov);
  k->cx = 0.5 * (w - 1);
  k->cy = 0.5 * (h - 1);
  k->distortion.assign(5, 0.0);
  return true;
}

struct LatestImage {
  cv::Mat image;  // converted: CV_32FC1 metres (depth) or CV_8UC3 RGB (colour)
  uint64_t timestamp_us = 0;
  int index = 0;
  bool fresh = false;
};

}  // namespace

struct OpenNI2Device::Impl {
  openni::Device device;
  openni::VideoStream depth;
  openni::VideoStream color;
  bool initialized = false;
  bool opened = false;
  bool streams_created = false;
  bool streams_started = false;
  bool end_of_stream = false;
  bool warned_resize = false;
  int depth_frames = 0, color_frames = 0;  // recorded frames per stream (files)
  LatestImage latest_depth, latest_color;
};

std::vector<std::string> OpenNI2Device::listDevices() {
  std::vector<std::string> uris;
  if (openni::OpenNI::initialize() != openni::STATUS_OK) return uris;
  openni::Array<openni::DeviceInfo> infos;
  openni::OpenNI::enumerateDevices(&infos);
  for (int i = 0; i < infos.getSize(); ++i) uris.push_back(infos[i].getUri());
  openni::OpenNI::shutdown();
  return uris;
}

OpenNI2Device::OpenNI2Device(const std::string& uri, const DeviceOptions& options)
    : uri_(uri), options_(options), impl_(std::make_unique<Impl>()) {}

OpenNI2Device::~OpenNI2Device() {
  stop();
  if (impl_->streams_created) {
    impl_->depth.destroy();
    impl_->color.destroy();
  }
  if (impl_->opened) impl_->device.close();
  if (impl_->initialized) openni::OpenNI::shutdown();
}

std::string OpenNI2Device::description() const {
  if (uri_.empty()) return "OpenNI2 device (first found)";
  if (is_file_ || std::filesystem::path(uri_).extension() == ".oni") {
    return "OpenNI2 recording " + std::filesystem::path(uri_).filename().string();
  }
  return "OpenNI2 device '" + uri_ + "'";
}

void OpenNI2Device::open() {
  Impl& d = *impl_;
  if (d.opened) return;
  if (openni::OpenNI::initialize() != openni::STATUS_OK) {
    throw InputError("OpenNI2: initialisation failed: " + lastError());
  }
  d.initialized = true;

  const bool looks_like_file =
      !uri_.empty() && (std::filesystem::path(uri_).extension() == ".oni" || std::filesystem::is_regular_file(uri_));
  if (looks_like_file && !std::filesystem::is_regular_file(uri_)) {
    throw InputError(uri_ + ": no such OpenNI recording (.oni file)");
  }
  if (d.device.open(uri_.empty() ? openni::ANY_DEVICE : uri_.c_str()) != openni::STATUS_OK) {
    const std::string detail = lastError();
    if (looks_like_file) {
      throw InputError(uri_ + ": OpenNI2 opens no device from this file: it holds no frames or is not an OpenNI " +
                       "recording (" + detail + ")");
    }
    std::string connected;
    openni::Array<openni::DeviceInfo> infos;
    openni::OpenNI::enumerateDevices(&infos);
    for (int i = 0; i < infos.getSize(); ++i) connected += std::string(i ? ", " : "") + infos[i].getUri();
    if (uri_.empty()) {
      throw InputError("OpenNI2: no device connected (" + detail +
                       "). Debian's OpenNI2 cannot drive the Microsoft Kinect v1: use the freenect backend for it");
    }
    throw InputError("OpenNI2: cannot open device '" + uri_ + "' (" + detail +
                     "); connected devices: " + (connected.empty() ? std::string("none") : connected));
  }
  d.opened = true;
  is_file_ = d.device.isFile();

  if (!d.device.hasSensor(openni::SENSOR_DEPTH) || !d.device.hasSensor(openni::SENSOR_COLOR)) {
    throw InputError(description() + ": needs both a depth and a colour stream, it has" +
                     (d.device.hasSensor(openni::SENSOR_DEPTH) ? " depth" : "") +
                     (d.device.hasSensor(openni::SENSOR_COLOR) ? " colour" : "") + " only");
  }
  if (d.depth.create(d.device, openni::SENSOR_DEPTH) != openni::STATUS_OK ||
      d.color.create(d.device, openni::SENSOR_COLOR) != openni::STATUS_OK) {
    throw InputError(description() + ": cannot create the depth/colour streams: " + lastError());
  }
  d.streams_created = true;

  // Mode selection: the requested mode, or 640x480@30 by default when offered, else the device's own.
  auto configure = [&](openni::VideoStream& stream, const char* name, bool is_depth) {
    const auto& modes = stream.getSensorInfo().getSupportedVideoModes();
    auto decodable = [&](openni::PixelFormat f) { return is_depth ? decodableDepth(f) : decodableColor(f); };
    const DeviceMode want = options_.mode.isDefault() ? DeviceMode{640, 480, 30} : options_.mode;
    int best = -1;
    for (int i = 0; i < modes.getSize(); ++i) {
      if (!(toMode(modes[i]) == want) || !decodable(modes[i].getPixelFormat())) continue;
      const auto f = modes[i].getPixelFormat();
      const bool preferred = f == openni::PIXEL_FORMAT_DEPTH_1_MM || f == openni::PIXEL_FORMAT_RGB888;
      if (best < 0 || preferred) best = i;
    }
    const openni::VideoMode current = stream.getVideoMode();
    if (best < 0) {
      if (!options_.mode.isDefault()) {
        throw InputError(description() + ": " + name + " mode " + want.str() + " is not supported; supported " + name +
                         " modes: " + modeList(modes));
      }
      if (!decodable(current.getPixelFormat())) {
        throw InputError(description() + ": " + name + " stream format " + formatName(current.getPixelFormat()) +
                         " cannot be decoded and no decodable mode is offered; supported: " + modeList(modes));
      }
      warn(description() + ": " + name + " stream does not offer 640x480@30; using its own mode " +
           toMode(current).str() + " (supported: " + modeList(modes) + ")");
      return;
    }
    const openni::VideoMode& chosen = modes[best];
    if (toMode(current) == toMode(chosen) && current.getPixelFormat() == chosen.getPixelFormat()) return;
    // File devices reject setVideoMode by design; they play what was recorded (which is listed).
    if (stream.setVideoMode(chosen) != openni::STATUS_OK && !is_file_) {
      throw InputError(description() + ": cannot set " + name + " mode " + want.str() + ": " + lastError());
    }
  };
  configure(d.depth, "depth", true);
  configure(d.color, "colour", false);

  // Mirroring, registration and sync fail on file devices by design; only live devices warn.
  const bool mirror_ok = d.depth.setMirroringEnabled(false) == openni::STATUS_OK &&
                         d.color.setMirroringEnabled(false) == openni::STATUS_OK;
  if (!mirror_ok && !is_file_) warn(description() + ": cannot disable mirroring (" + lastError() + ")");
  if (d.device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) &&
      d.device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) == openni::STATUS_OK) {
    registered_ = true;
  } else {
    registered_ = d.device.getImageRegistrationMode() == openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR;
  }
  if (!registered_) {
    warn(description() +
         (is_file_ ? ": the recording does not say depth was registered to colour"
                   : ": hardware depth-to-colour registration not supported") +
         "; frames pair the images as delivered, with the depth camera's intrinsics");
  }
  if (d.device.setDepthColorSyncEnabled(true) != openni::STATUS_OK && !is_file_) {
    warn(description() + ": depth/colour frame sync not supported; pairing frames by arrival");
  }

  if (is_file_) {
    openni::PlaybackControl* playback = d.device.getPlaybackControl();
    if (!playback) throw InputError(description() + ": file device without playback control");
    d.depth_frames = playback->getNumberOfFrames(d.depth);
    d.color_frames = playback->getNumberOfFrames(d.color);
    recorded_frames_ = std::min(d.depth_frames, d.color_frames);
    if (d.depth_frames <= 0 || d.color_frames <= 0) {
      throw InputError(uri_ + ": the recording holds " + std::to_string(d.depth_frames) + " depth and " +
                       std::to_string(d.color_frames) + " colour frames; it needs both");
    }
    playback->setRepeatEnabled(false);
    // Speed -1 ("manual") advances as the consumer reads, so no frame is dropped; 1 = recorded pace.
    playback->setSpeed(options_.realtime ? 1.0f : -1.0f);
  }

  // Intrinsics of the frames' grid (the depth stream's size; colour is resized to it when different).
  const openni::VideoMode dm = d.depth.getVideoMode();
  const int w = dm.getResolutionX(), h = dm.getResolutionY();
  openni::VideoStream& primary = registered_ ? d.color : d.depth;
  openni::VideoStream& secondary = registered_ ? d.depth : d.color;
  CameraIntrinsics k;
  if (!intrinsicsFromFov(primary.getHorizontalFieldOfView(), primary.getVerticalFieldOfView(), w, h, &k) &&
      !intrinsicsFromFov(secondary.getHorizontalFieldOfView(), secondary.getVerticalFieldOfView(), w, h, &k)) {
    k = CameraIntrinsics::kinect1().scaled(w / 640.0);
    warn(description() +
         ": the driver reports no field of view; assuming Kinect v1 intrinsics (f = 525 px at 640x480)");
  }
  k.camera_name = is_file_ ? std::filesystem::path(uri_).stem().string() : "openni2";
  const std::string& yaml = registered_ ? options_.rgb_camera_info : options_.depth_camera_info;
  if (!yaml.empty()) {
    CameraIntrinsics from_yaml = readCameraYaml(yaml);
    if (from_yaml.width != w || from_yaml.height != h) {
      throw InputError(yaml + ": calibration is for " + std::to_string(from_yaml.width) + "x" +
                       std::to_string(from_yaml.height) + " but " + description() + " streams " + std::to_string(w) +
                       "x" + std::to_string(h));
    }
    k = from_yaml;
  }
  intrinsics_ = k;
}

void OpenNI2Device::start() {
  Impl& d = *impl_;
  if (!d.opened) open();
  if (started_) return;
  if (d.depth.start() != openni::STATUS_OK)
    throw InputError(description() + ": depth stream does not start: " + lastError());
  if (d.color.start() != openni::STATUS_OK) {
    d.depth.stop();
    throw InputError(description() + ": colour stream does not start: " + lastError());
  }
  d.streams_started = true;
  started_ = true;
  frames_delivered_ = 0;
  d.end_of_stream = false;
  d.latest_depth = {};
  d.latest_color = {};
}

void OpenNI2Device::stop() {
  Impl& d = *impl_;
  if (!started_) return;
  d.depth.stop();
  d.color.stop();
  started_ = false;
  // OpenNI2's Dummy driver crashes when a stream is destroyed right after stop() (its frame thread is
  // still running); give its thread time to notice before anything is destroyed.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
}

GrabResult OpenNI2Device::grab(RGBDFrame* frame, double timeout_s) {
  Impl& d = *impl_;
  if (!started_) start();
  if (d.end_of_stream) return GrabResult::kEndOfStream;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  openni::VideoStream* streams[] = {&d.depth, &d.color};
  while (true) {
    if (d.latest_depth.fresh && d.latest_color.fresh) {
      d.latest_depth.fresh = d.latest_color.fresh = false;
      RGBDFrame out;
      out.depth = d.latest_depth.image.clone();
      out.rgb = d.latest_color.image.clone();
      if (out.rgb.size() != out.depth.size()) {
        if (!d.warned_resize) {
          warn(description() + ": colour " + std::to_string(out.rgb.cols) + "x" + std::to_string(out.rgb.rows) +
               " resized to the depth grid " + std::to_string(out.depth.cols) + "x" + std::to_string(out.depth.rows));
          d.warned_resize = true;
        }
        cv::resize(out.rgb, out.rgb, out.depth.size(), 0, 0, cv::INTER_AREA);
      }
      out.intrinsics = intrinsics_;
      out.stamp = is_file_ ? d.latest_depth.timestamp_us * 1e-6
                           : std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
      out.view_id = static_cast<uint32_t>(frames_delivered_);
      out.steps = {"capture:openni2"};
      *frame = std::move(out);
      ++frames_delivered_;
      return GrabResult::kFrame;
    }
    if (is_file_ && d.latest_depth.index >= d.depth_frames && d.latest_color.index >= d.color_frames) {
      d.end_of_stream = true;
      return GrabResult::kEndOfStream;
    }
    const auto remaining = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    int ready = -1;
    const openni::Status status =
        openni::OpenNI::waitForAnyStream(streams, 2, &ready, static_cast<int>(std::max<int64_t>(0, remaining)));
    if (status == openni::STATUS_TIME_OUT || (status == openni::STATUS_OK && ready < 0)) {
      if (!is_file_) return GrabResult::kTimeout;
      // A recording that stops delivering before its last frame: report what happened, then end.
      if (d.latest_depth.index == 0 && d.latest_color.index == 0) {
        throw InputError(uri_ + ": the recording delivered no frame within " + std::to_string(timeout_s) + " s");
      }
      warn(description() + ": recording stopped delivering after depth frame " + std::to_string(d.latest_depth.index) +
           "/" + std::to_string(d.depth_frames) + " and colour frame " + std::to_string(d.latest_color.index) + "/" +
           std::to_string(d.color_frames));
      d.end_of_stream = true;
      return GrabResult::kEndOfStream;
    }
    if (status != openni::STATUS_OK) {
      throw InputError(description() + ": waiting for frames failed (device unplugged?): " + lastError());
    }
    openni::VideoFrameRef ref;
    if (streams[ready]->readFrame(&ref) != openni::STATUS_OK || !ref.isValid()) {
      throw InputError(description() + ": reading a frame failed (device unplugged?): " + lastError());
    }
    const openni::PixelFormat format = ref.getVideoMode().getPixelFormat();
    const cv::Mat raw_view(ref.getHeight(), ref.getWidth(), CV_8UC1, const_cast<void*>(ref.getData()),
                           ref.getStrideInBytes());
    LatestImage& slot = ready == 0 ? d.latest_depth : d.latest_color;
    if (ready == 0) {
      const cv::Mat depth16(ref.getHeight(), ref.getWidth(), CV_16UC1, const_cast<void*>(ref.getData()),
                            ref.getStrideInBytes());
      if (format == openni::PIXEL_FORMAT_DEPTH_1_MM) {
        slot.image = depthFromUint16(depth16, 1000.0);
      } else if (format == openni::PIXEL_FORMAT_DEPTH_100_UM) {
        slot.image = depthFromUint16(depth16, 10000.0);
      } else {
        throw InputError(description() + ": depth format " + formatName(format) + " cannot be decoded");
      }
    } else {
      const int w = ref.getWidth(), h = ref.getHeight();
      void* data = const_cast<void*>(ref.getData());
      switch (format) {
        case openni::PIXEL_FORMAT_RGB888:
          slot.image = cv::Mat(h, w, CV_8UC3, data, ref.getStrideInBytes()).clone();
          break;
        case openni::PIXEL_FORMAT_YUV422:
          cv::cvtColor(cv::Mat(h, w, CV_8UC2, data, ref.getStrideInBytes()), slot.image, cv::COLOR_YUV2RGB_UYVY);
          break;
        case openni::PIXEL_FORMAT_YUYV:
          cv::cvtColor(cv::Mat(h, w, CV_8UC2, data, ref.getStrideInBytes()), slot.image, cv::COLOR_YUV2RGB_YUYV);
          break;
        case openni::PIXEL_FORMAT_GRAY8:
          cv::cvtColor(raw_view, slot.image, cv::COLOR_GRAY2RGB);
          break;
        default:
          throw InputError(description() + ": colour format " + formatName(format) + " cannot be decoded");
      }
    }
    slot.timestamp_us = ref.getTimestamp();
    slot.index = ref.getFrameIndex();
    slot.fresh = true;
  }
}

}  // namespace kinect3d
