#pragma once
// Depth sensor models for the turntable simulator (DESIGN.md section 6): they turn an ideal rendering
// into what a Kinect v1 (structured light) or Kinect v2 (time of flight) would measure.
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "kinect3d_capture/camera_intrinsics.h"
#include "kinect3d_capture/zbuffer_renderer.h"

namespace kinect3d {

enum class DepthSensorType { kIdeal, kKinect1, kKinect2 };

/// "ideal", "kinect1", "kinect2"; throws InputError listing them for anything else.
DepthSensorType parseDepthSensorType(const std::string& name);
std::string toString(DepthSensorType type);
/// Registered image grid of the sensor: 640x480 f = 525 (kinect1, ideal), 512x424 f = 365 (kinect2).
/// For kinect2 the colour is rendered straight onto the depth grid: what resampling the 1920x1080
/// colour image onto it with an exact registration gives (as iai_kinect2's "sd" topics), without the
/// colour camera's parallax.
CameraIntrinsics sensorIntrinsics(DepthSensorType type);

struct DepthSensorParams {
  // --- Kinect v1 (structured light) --------------------------------------------------------------
  /// Disparity quantisation: depth step dz = disparity_step * z^2 (m), 1.8 mm at 0.8 m. Depth is
  /// snapped to the grid 1/z = k * disparity_step (Khoshelham & Elberink 2012; DESIGN.md section 6).
  double disparity_step = 2.85e-3;
  /// Axial noise sigma(z) = sigma_base + sigma_quadratic * (z - sigma_z0)^2 (Nguyen et al. 2012).
  /// The Gaussian part is reduced so that, with quantisation, the total error std equals sigma(z).
  double kinect1_sigma_base = 1.2e-3;
  double kinect1_sigma_quadratic = 1.9e-3;
  double kinect1_sigma_z0 = 0.4;
  /// Angle term of Nguyen et al.: + kinect1_sigma_angle / sqrt(z) * theta^2 / (pi/2 - theta)^2 (m).
  double kinect1_sigma_angle = 0.1e-3;
  /// Lateral noise (pixels, std): depth edges move by this much (Nguyen et al.: ~0.8 px at 0.8 m).
  double lateral_sigma_px = 0.8;
  /// IR projector to IR camera baseline (m); the projector sits at +x, so shadows fall on the -x
  /// (image left) side of foreground edges.
  double baseline = 0.075;
  /// A point is shadowed when the projector sees a surface nearer than it by more than this (m).
  double shadow_tolerance = 0.005;
  double kinect1_min_range = 0.4;
  double kinect1_max_range = 4.0;
  /// Registration border (pixels): OpenNI's depth-to-colour registration leaves no depth where the IR
  /// camera does not see the colour camera's image. Measured on the real Kinect v1 frames of
  /// ../shared/data/kinect_frames/pcl_grabber: 32 columns at the right, 15 rows at the top, 6 at the
  /// bottom (about 9 % of the image).
  int registration_border_left = 0;
  int registration_border_right = 32;
  int registration_border_top = 15;
  int registration_border_bottom = 6;
  // --- Kinect v2 (time of flight) ------------------------------------------------------------------
  /// sigma(z) = a + b z + c z^2 (mm, z in m) + kinect2_sigma_angle * z^1.5 * theta^2 / (pi/2 - theta)^2
  /// (Fankhauser et al. 2015).
  double kinect2_sigma_a = 1.5e-3;
  double kinect2_sigma_b = -0.5e-3;
  double kinect2_sigma_c = 0.3e-3;
  double kinect2_sigma_angle = 0.1e-3;
  /// Pixels whose 3x3 neighbourhood spans more than this depth step mix both surfaces ("flying
  /// pixels") with this probability.
  double flying_pixel_jump = 0.02;
  double flying_pixel_probability = 0.6;
  double kinect2_min_range = 0.5;
  double kinect2_max_range = 4.5;
  // --- both -------------------------------------------------------------------------------------
  /// Drop-outs at grazing incidence: probability rises linearly from 0 at grazing_start_deg to 1 at
  /// grazing_full_deg (angle between surface normal and viewing ray).
  double grazing_start_deg = 72.0;
  double grazing_full_deg = 86.0;
  /// Drop-outs on dark surfaces: probability rises from 0 at albedo dark_start to 1 at dark_full
  /// (IR reflectance is taken to follow the visible albedo).
  double dark_start = 0.12;
  double dark_full = 0.04;
  /// Kinect v1: pixels next to a depth jump (> edge_jump m) lose their depth with this probability
  /// (the 9x9 correlation window straddles the edge).
  double edge_jump = 0.02;
  double edge_dropout_probability = 0.35;
  /// Colour sensor noise, std in 8-bit levels (not applied by the ideal sensor).
  double color_noise_sigma = 2.0;
};

/// Kinect v1 axial noise sigma(z, theta) in metres (Nguyen et al. 2012), z in metres, theta the angle
/// of incidence in radians (clamped below 80 deg).
double kinect1AxialSigma(double z, double theta = 0.0, const DepthSensorParams& p = {});
/// Kinect v2 axial noise sigma(z, theta) in metres.
double kinect2AxialSigma(double z, double theta = 0.0, const DepthSensorParams& p = {});
/// Kinect v1 depth quantisation step at z (metres).
double kinect1DepthStep(double z, const DepthSensorParams& p = {});

class DepthSensorModel {
 public:
  DepthSensorModel(DepthSensorType type, const CameraIntrinsics& intrinsics, const DepthSensorParams& params = {});

  /// Measured depth (CV_32FC1 metres, NaN invalid) and colour (CV_8UC3 RGB) for an ideal rendering.
  /// Deterministic for a given seed. The ideal sensor returns the rendering unchanged.
  void measure(const RenderedImage& ideal, uint64_t seed, cv::Mat* depth_m, cv::Mat* rgb) const;

  /// Model sigma(z, theta) of this sensor (0 for the ideal one).
  double axialSigma(double z, double theta = 0.0) const;
  DepthSensorType type() const { return type_; }
  const DepthSensorParams& params() const { return params_; }

 private:
  void measureKinect1(const RenderedImage& ideal, uint64_t seed, cv::Mat* depth_m) const;
  void measureKinect2(const RenderedImage& ideal, uint64_t seed, cv::Mat* depth_m) const;

  DepthSensorType type_;
  CameraIntrinsics intrinsics_;
  DepthSensorParams params_;
};

}  // namespace kinect3d
