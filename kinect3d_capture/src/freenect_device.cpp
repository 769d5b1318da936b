#include "kinect3d_capture/freenect_device.h"

#include <dlfcn.h>
#include <sys/time.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

// Types and prototypes only: nothing is linked against libfreenect (see the header).
#include <libfreenect.h>
#include <opencv2/rgbd.hpp>

#include "kinect3d_capture/camera_yaml.h"
#include "kinect3d_capture/error.h"

namespace fs = std::filesystem;

namespace kinect3d {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kWidth = 640;
constexpr int kHeight = 480;

CameraIntrinsics intrinsics(double fx, double fy, double cx, double cy, const char* name) {
  CameraIntrinsics k;
  k.width = kWidth;
  k.height = kHeight;
  k.fx = fx, k.fy = fy, k.cx = cx, k.cy = cy;
  k.distortion.assign(5, 0.0);
  k.camera_name = name;
  return k;
}

cv::Matx33d cameraMatrix(const CameraIntrinsics& k) { return {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1}; }

/// What fakenect needs before freenect_init (it calls exit(1) on a missing FAKENECT_PATH or file and
/// reads past short files): checked here so the caller gets an InputError instead.
struct FakeRecording {
  int depth_frames = 0;
  int color_frames = 0;
};

FakeRecording checkFakeRecording() {
  const char* env = std::getenv("FAKENECT_PATH");
  if (!env || !*env) {
    throw InputError("fakenect (the fake libfreenect) needs FAKENECT_PATH set to a libfreenect `record` folder");
  }
  const fs::path dir(env);
  const fs::path index = dir / "INDEX.txt";
  std::ifstream in(index);
  if (!in) throw InputError(index.string() + ": fakenect recording index not found (FAKENECT_PATH=" + env + ")");
  FakeRecording rec;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const fs::path file = dir / line;
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    if (ec) throw InputError(index.string() + ": lists " + line + ", which is missing");
    if (line[0] == 'd') {
      if (size < static_cast<uintmax_t>(kWidth * kHeight * 2)) {
        throw InputError(file.string() + ": too small for a 640x480 11-bit depth frame");
      }
      ++rec.depth_frames;
    } else if (line[0] == 'r') {
      if (size < static_cast<uintmax_t>(kWidth * kHeight * 3)) {
        throw InputError(file.string() + ": too small for a 640x480 RGB frame");
      }
      ++rec.color_frames;
    }
  }
  if (rec.depth_frames == 0 || rec.color_frames == 0) {
    throw InputError(index.string() + ": the recording holds " + std::to_string(rec.depth_frames) + " depth and " +
                     std::to_string(rec.color_frames) + " colour frames; it needs both");
  }
  return rec;
}

}  // namespace

KinectV1Calibration KinectV1Calibration::defaults() {
  KinectV1Calibration c;
  c.depth = intrinsics(5.9421434211923247e+02, 5.9104053696870778e+02, 3.3930780975300314e+02, 2.4273913761751615e+02,
                       "kinect1_depth");
  c.rgb = intrinsics(5.2921508098293293e+02, 5.2556393630057437e+02, 3.2894272028759258e+02, 2.6748068171871557e+02,
                     "kinect1_rgb");
  c.R << 9.9984628826577793e-01, 1.2635359098409581e-03, -1.7487233004436643e-02, -1.4779096108364480e-03,
      9.9992385683542895e-01, -1.2251380107679535e-02, 1.7470421412464927e-02, 1.2275341476520762e-02,
      9.9977202419716948e-01;
  c.T << 1.9985242312092553e-02, -7.4423738761617583e-04, -1.0916736334336222e-02;
  return c;
}

void KinectV1Calibration::overrideIntrinsics(const std::string& rgb_yaml, const std::string& depth_yaml) {
  auto load = [](const std::string& path) {
    CameraIntrinsics k = readCameraYaml(path);
    if (k.width != kWidth || k.height != kHeight) {
      throw InputError(path + ": calibration is for " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                       " but the Kinect v1 streams 640x480 (MEDIUM)");
    }
    return k;
  };
  if (!rgb_yaml.empty()) rgb = load(rgb_yaml);
  if (!depth_yaml.empty()) depth = load(depth_yaml);
}

cv::Mat kinectDisparityToMetres(const cv::Mat& disparity, const KinectV1Calibration& c) {
  if (disparity.type() != CV_16UC1) throw InputError("Kinect v1 disparity must be CV_16UC1 (11-bit raw values)");
  // 2048-entry lookup table: every 11-bit value maps to one depth, so the conversion is a table read.
  std::vector<float> lut(2048, std::numeric_limits<float>::quiet_NaN());
  for (int d = 0; d < 2048; ++d) {
    if (d == c.invalid_disparity) continue;
    const double denom = c.disparity_scale * d + c.disparity_offset;
    if (denom <= 0) continue;
    const double z = 1.0 / denom;
    if (z >= c.min_depth && z <= c.max_depth) lut[d] = static_cast<float>(z);
  }
  cv::Mat out(disparity.size(), CV_32FC1);
  for (int v = 0; v < disparity.rows; ++v) {
    const uint16_t* in = disparity.ptr<uint16_t>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < disparity.cols; ++u) {
      o[u] = in[u] < 2048 ? lut[in[u]] : std::numeric_limits<float>::quiet_NaN();
    }
  }
  return out;
}

cv::Mat registerDepthToColor(const cv::Mat& depth_m, const KinectV1Calibration& c) {
  if (depth_m.type() != CV_32FC1) throw InputError("registerDepthToColor: depth must be CV_32FC1 metres");
  cv::Mat zero_invalid = depth_m.clone();
  zero_invalid.setTo(0.0f, depth_m != depth_m);  // NaN -> 0, which registerDepth skips
  cv::Matx44d rt = cv::Matx44d::eye();
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) rt(r, col) = c.R(r, col);
    rt(r, 3) = c.T(r);
  }
  cv::Mat registered;
  cv::rgbd::registerDepth(cameraMatrix(c.depth), cameraMatrix(c.rgb), cv::noArray(), rt, zero_invalid,
                          cv::Size(c.rgb.width, c.rgb.height), registered, false);
  registered.setTo(std::numeric_limits<float>::quiet_NaN(), ~(registered > 0.0f));
  return registered;
}

struct FreenectDevice::Impl {
  void* handle = nullptr;
  decltype(&::freenect_init) init = nullptr;
  decltype(&::freenect_shutdown) shutdown = nullptr;
  decltype(&::freenect_num_devices) num_devices = nullptr;
  decltype(&::freenect_select_subdevices) select_subdevices = nullptr;
  decltype(&::freenect_open_device) open_device = nullptr;
  decltype(&::freenect_close_device) close_device = nullptr;
  decltype(&::freenect_set_user) set_user = nullptr;
  decltype(&::freenect_get_user) get_user = nullptr;
  decltype(&::freenect_set_depth_callback) set_depth_callback = nullptr;
  decltype(&::freenect_set_video_callback) set_video_callback = nullptr;
  decltype(&::freenect_find_depth_mode) find_depth_mode = nullptr;
  decltype(&::freenect_find_video_mode) find_video_mode = nullptr;
  decltype(&::freenect_set_depth_mode) set_depth_mode = nullptr;
  decltype(&::freenect_set_video_mode) set_video_mode = nullptr;
  decltype(&::freenect_start_depth) start_depth = nullptr;
  decltype(&::freenect_start_video) start_video = nullptr;
  decltype(&::freenect_stop_depth) stop_depth = nullptr;
  decltype(&::freenect_stop_video) stop_video = nullptr;
  decltype(&::freenect_process_events_timeout) process_events_timeout = nullptr;

  freenect_context* ctx = nullptr;
  freenect_device* dev = nullptr;
  FakeRecording recording;
  int depth_seen = 0, color_seen = 0;
  cv::Mat raw_depth, raw_color;
  uint32_t depth_timestamp = 0;
  bool depth_fresh = false, color_fresh = false;
  bool end_of_stream = false;

  template <typename F>
  void resolve(F* fn, const char* name, const std::string& lib) {
    *fn = reinterpret_cast<F>(dlsym(handle, name));
    if (!*fn) throw InputError(lib + ": libfreenect without " + name);
  }

  static void onDepth(freenect_device* dev, void* data, uint32_t timestamp);
  static void onVideo(freenect_device* dev, void* data, uint32_t timestamp);
  static Impl* self;  // fakenect's freenect_get_user is global too: one device per process
};

FreenectDevice::Impl* FreenectDevice::Impl::self = nullptr;

void FreenectDevice::Impl::onDepth(freenect_device*, void* data, uint32_t timestamp) {
  Impl* d = self;
  if (!d) return;
  cv::Mat(kHeight, kWidth, CV_16UC1, data).copyTo(d->raw_depth);
  d->depth_timestamp = timestamp;
  d->depth_fresh = true;
  ++d->depth_seen;
}

void FreenectDevice::Impl::onVideo(freenect_device*, void* data, uint32_t) {
  Impl* d = self;
  if (!d) return;
  cv::Mat(kHeight, kWidth, CV_8UC3, data).copyTo(d->raw_color);
  d->color_fresh = true;
  ++d->color_seen;
}

FreenectDevice::FreenectDevice(int index, const DeviceOptions& options, const KinectV1Calibration& calibration,
                               const std::string& library)
    : index_(index), options_(options), calibration_(calibration), library_(library), impl_(std::make_unique<Impl>()) {
  calibration_.overrideIntrinsics(options.rgb_camera_info, options.depth_camera_info);
  if (library_.empty()) {
    const char* env = std::getenv("KINECT3D_LIBFREENECT");
    library_ = env && *env ? env : "libfreenect.so.0.5";
  }
}

FreenectDevice::~FreenectDevice() {
  stop();
  Impl& d = *impl_;
  if (d.dev) d.close_device(d.dev);
  if (d.ctx) d.shutdown(d.ctx);
  if (Impl::self == &d) Impl::self = nullptr;
  // Unloading resets fakenect's globals (its index file position), so a later device replays anew.
  if (d.handle) dlclose(d.handle);
}

std::string FreenectDevice::description() const {
  return fake_ ? "fakenect recording " + std::string(std::getenv("FAKENECT_PATH") ? std::getenv("FAKENECT_PATH") : "")
               : "Kinect v1 #" + std::to_string(index_) + " (libfreenect)";
}

void FreenectDevice::open() {
  Impl& d = *impl_;
  if (d.ctx) return;
  if (Impl::self && Impl::self != &d) throw InputError("libfreenect: only one FreenectDevice can be open per process");
  d.handle = dlopen(library_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!d.handle) throw InputError("libfreenect: cannot load " + library_ + ": " + dlerror());
  d.resolve(&d.init, "freenect_init", library_);
  d.resolve(&d.shutdown, "freenect_shutdown", library_);
  d.resolve(&d.num_devices, "freenect_num_devices", library_);
  d.resolve(&d.select_subdevices, "freenect_select_subdevices", library_);
  d.resolve(&d.open_device, "freenect_open_device", library_);
  d.resolve(&d.close_device, "freenect_close_device", library_);
  d.resolve(&d.set_user, "freenect_set_user", library_);
  d.resolve(&d.get_user, "freenect_get_user", library_);
  d.resolve(&d.set_depth_callback, "freenect_set_depth_callback", library_);
  d.resolve(&d.set_video_callback, "freenect_set_video_callback", library_);
  d.resolve(&d.find_depth_mode, "freenect_find_depth_mode", library_);
  d.resolve(&d.find_video_mode, "freenect_find_video_mode", library_);
  d.resolve(&d.set_depth_mode, "freenect_set_depth_mode", library_);
  d.resolve(&d.set_video_mode, "freenect_set_video_mode", library_);
  d.resolve(&d.start_depth, "freenect_start_depth", library_);
  d.resolve(&d.start_video, "freenect_start_video", library_);
  d.resolve(&d.stop_depth, "freenect_stop_depth", library_);
  d.resolve(&d.stop_video, "freenect_stop_video", library_);
  d.resolve(&d.process_events_timeout, "freenect_process_events_timeout", library_);
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(d.init), &info) && info.dli_fname) {
    std::error_code ec;
    const fs::path real = fs::weakly_canonical(info.dli_fname, ec);
    library_path_ = ec ? std::string(info.dli_fname) : real.string();
  }
  fake_ = library_path_.find("fakenect") != std::string::npos;
  if (fake_) d.recording = checkFakeRecording();

  if (!options_.mode.isDefault() && !(options_.mode == DeviceMode{kWidth, kHeight, 30})) {
    throw InputError(description() + ": mode " + options_.mode.str() +
                     " is not supported; supported: 640x480@30 (DEPTH_11BIT + VIDEO_RGB at MEDIUM)");
  }
  if (d.init(&d.ctx, nullptr) < 0 || !d.ctx) {
    d.ctx = nullptr;
    throw InputError("libfreenect: initialisation failed (libusb unavailable?)");
  }
  d.select_subdevices(d.ctx, FREENECT_DEVICE_CAMERA);  // tilt motor and LED are left alone
  const int count = d.num_devices(d.ctx);
  if (count <= index_) {
    throw InputError("libfreenect: Kinect v1 #" + std::to_string(index_) + " not found (" + std::to_string(count) +
                     " connected; check the USB cable, power supply and /dev/bus/usb permissions)");
  }
  if (d.open_device(d.ctx, &d.dev, index_) < 0 || !d.dev) {
    d.dev = nullptr;
    throw InputError("libfreenect: cannot open Kinect v1 #" + std::to_string(index_) +
                     " (in use by another program, or no permission on /dev/bus/usb)");
  }
  Impl::self = &d;
  d.set_user(d.dev, &d);
  d.set_depth_callback(d.dev, &Impl::onDepth);
  d.set_video_callback(d.dev, &Impl::onVideo);
  const freenect_frame_mode depth_mode = d.find_depth_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_11BIT);
  const freenect_frame_mode video_mode = d.find_video_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_VIDEO_RGB);
  if (!depth_mode.is_valid || !video_mode.is_valid || d.set_depth_mode(d.dev, depth_mode) < 0 ||
      d.set_video_mode(d.dev, video_mode) < 0) {
    throw InputError(description() + ": DEPTH_11BIT / VIDEO_RGB at MEDIUM resolution not accepted");
  }
}

void FreenectDevice::start() {
  Impl& d = *impl_;
  if (!d.ctx) open();
  if (started_) return;
  if (d.start_depth(d.dev) < 0) throw InputError(description() + ": depth stream does not start");
  if (d.start_video(d.dev) < 0) {
    d.stop_depth(d.dev);
    throw InputError(description() + ": colour stream does not start");
  }
  started_ = true;
  frames_delivered_ = 0;
  d.depth_fresh = d.color_fresh = false;
}

void FreenectDevice::stop() {
  Impl& d = *impl_;
  if (!started_) return;
  d.stop_depth(d.dev);
  d.stop_video(d.dev);
  started_ = false;
}

GrabResult FreenectDevice::grab(RGBDFrame* frame, double timeout_s) {
  Impl& d = *impl_;
  if (!started_) start();
  if (d.end_of_stream) return GrabResult::kEndOfStream;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  while (true) {
    if (d.depth_fresh && d.color_fresh) {
      d.depth_fresh = d.color_fresh = false;
      RGBDFrame out;
      out.rgb = d.raw_color.clone();
      out.depth = registerDepthToColor(kinectDisparityToMetres(d.raw_depth, calibration_), calibration_);
      out.intrinsics = calibration_.rgb;
      out.stamp = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
      out.view_id = static_cast<uint32_t>(frames_delivered_);
      out.steps = {"capture:freenect"};
      *frame = std::move(out);
      ++frames_delivered_;
      return GrabResult::kFrame;
    }
    if (fake_ && d.depth_seen >= d.recording.depth_frames && d.color_seen >= d.recording.color_frames) {
      d.end_of_stream = true;
      return GrabResult::kEndOfStream;
    }
    const auto remaining = deadline - Clock::now();
    if (remaining <= Clock::duration::zero()) return GrabResult::kTimeout;
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(remaining).count();
    timeval tv{static_cast<time_t>(us / 1000000), static_cast<suseconds_t>(us % 1000000)};
    if (d.process_events_timeout(d.ctx, &tv) < 0) {
      if (fake_) {  // fakenect: the index has no more lines
        d.end_of_stream = true;
        return GrabResult::kEndOfStream;
      }
      throw InputError(description() + ": libfreenect event processing failed (Kinect unplugged?)");
    }
  }
}

}  // namespace kinect3d
