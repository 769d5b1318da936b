#pragma once
// The Microsoft Kinect v1 through libfreenect (Debian's OpenNI2 cannot drive it). libfreenect is
// loaded at run time (dlopen) and only the functions every build exports are used, so the same
// binary runs against the real library and against Debian's fake one (fakenect, which replays a
// `record` dump named by FAKENECT_PATH and lacks e.g. freenect_set_flag and the registration API).
#include <memory>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "kinect3d_capture/rgbd_device.h"

namespace kinect3d {

/// Kinect v1 depth model and depth-to-colour calibration. Defaults: the widely used calibration of
/// N. Burrus ("Kinect calibration", 2011), measured on a Kinect v1 at 640x480 (MEDIUM).
struct KinectV1Calibration {
  /// Depth (IR) camera intrinsics of the 11-bit disparity image.
  CameraIntrinsics depth;
  /// Colour camera intrinsics: the registered frames' pixel grid.
  CameraIntrinsics rgb;
  /// Rigid transform from the depth camera frame to the colour camera frame: X_rgb = R X_depth + T (m).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  /// Raw 11-bit disparity d to metres: z = 1 / (disparity_scale * d + disparity_offset) (Burrus'
  /// inverse-linear fit of the structured-light disparity, valid while the denominator is > 0).
  double disparity_scale = -0.0030711016;
  double disparity_offset = 3.3309495161;
  /// The value libfreenect uses for "no measurement".
  int invalid_disparity = 2047;
  /// Depths outside [min_depth, max_depth] (m) are set invalid: the Kinect v1 measures from about
  /// 0.4 m, and beyond ~10 m one disparity step spans metres.
  double min_depth = 0.4;
  double max_depth = 10.0;

  /// Burrus' calibration (depth fx 594.21, fy 591.04; colour fx 529.22, fy 525.56; baseline ~2.0 cm).
  static KinectV1Calibration defaults();
  /// Replaces the intrinsics from ROS camera_info YAML files ("" keeps the default). Throws InputError
  /// when a file does not describe a 640x480 camera.
  void overrideIntrinsics(const std::string& rgb_yaml, const std::string& depth_yaml);
};

/// Raw 11-bit disparity (CV_16UC1, depth camera grid) to CV_32FC1 metres, NaN invalid.
cv::Mat kinectDisparityToMetres(const cv::Mat& disparity, const KinectV1Calibration& calibration);

/// Metric depth on the depth camera grid to the colour camera grid (calibration.rgb size), with
/// z-buffering where two depth pixels land on one colour pixel (cv::rgbd::registerDepth); NaN where no
/// depth pixel lands.
cv::Mat registerDepthToColor(const cv::Mat& depth_m, const KinectV1Calibration& calibration);

/// Kinect v1 through libfreenect: DEPTH_11BIT and VIDEO_RGB at MEDIUM (640x480 @ 30 Hz), the only
/// modes fakenect replays; tilt and LED are left alone. A frame pairs the newest depth and colour
/// images once both have arrived since the previous frame. Under fakenect the device is a recording:
/// it ends after the dump's last image (fakenect does not loop) and grab() reports kEndOfStream.
class FreenectDevice : public RGBDDevice {
 public:
  /// library: the libfreenect to load; "" = $KINECT3D_LIBFREENECT, else "libfreenect.so.0.5" (found
  /// through LD_LIBRARY_PATH, so LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect selects fakenect).
  FreenectDevice(int index = 0, const DeviceOptions& options = {},
                 const KinectV1Calibration& calibration = KinectV1Calibration::defaults(),
                 const std::string& library = "");
  ~FreenectDevice() override;

  std::string description() const override;
  void open() override;
  void start() override;
  GrabResult grab(RGBDFrame* frame, double timeout_s) override;
  void stop() override;
  CameraIntrinsics intrinsics() const override { return calibration_.rgb; }
  bool isLive() const override { return !fake_; }

  /// True when the loaded library is fakenect (a recording).
  bool isFakenect() const { return fake_; }
  /// Path of the loaded library (after open()).
  const std::string& libraryPath() const { return library_path_; }
  const KinectV1Calibration& calibration() const { return calibration_; }

  /// The path fakenect ships at in Debian.
  static constexpr const char* kDebianFakenect = "/usr/lib/x86_64-linux-gnu/fakenect/libfreenect.so";

 private:
  struct Impl;
  int index_;
  DeviceOptions options_;
  KinectV1Calibration calibration_;
  std::string library_;
  std::string library_path_;
  std::unique_ptr<Impl> impl_;
  bool fake_ = false;
  bool started_ = false;
};

}  // namespace kinect3d
