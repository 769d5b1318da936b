#include "kinect3d_capture/depth_sensor_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

constexpr double kPi = 3.14159265358979323846;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// theta^2 / (pi/2 - theta)^2, the angle factor of Nguyen et al. 2012, with theta clamped to 80 deg so the
/// term stays finite at grazing incidence (such pixels mostly drop out anyway).
double angleFactor(double theta) {
  const double t = std::clamp(theta, 0.0, 80.0 * kPi / 180.0);
  return t * t / ((kPi / 2 - t) * (kPi / 2 - t));
}

double ramp(double x, double from, double to) {  // 0 at `from`, 1 at `to` (either order)
  if (from == to) return x >= to ? 1.0 : 0.0;
  return std::clamp((x - from) / (to - from), 0.0, 1.0);
}

bool isJump(float a, float b, double jump) {
  if (std::isnan(a) != std::isnan(b)) return true;
  return !std::isnan(a) && std::abs(a - b) > jump;
}

/// Probability that a pixel returns no depth because of its surface: grazing incidence and dark albedo.
double surfaceDropout(float cos_incidence, float albedo, const DepthSensorParams& p) {
  const double theta_deg = std::acos(std::clamp(static_cast<double>(cos_incidence), 0.0, 1.0)) * 180.0 / kPi;
  const double grazing = ramp(theta_deg, p.grazing_start_deg, p.grazing_full_deg);
  const double dark = ramp(albedo, p.dark_start, p.dark_full);
  return 1.0 - (1.0 - grazing) * (1.0 - dark);
}

}  // namespace

DepthSensorType parseDepthSensorType(const std::string& name) {
  if (name == "ideal") return DepthSensorType::kIdeal;
  if (name == "kinect1") return DepthSensorType::kKinect1;
  if (name == "kinect2") return DepthSensorType::kKinect2;
  throw InputError("unknown sensor '" + name + "' (known: kinect1, kinect2, ideal)");
}

std::string toString(DepthSensorType type) {
  switch (type) {
    case DepthSensorType::kIdeal:
      return "ideal";
    case DepthSensorType::kKinect1:
      return "kinect1";
    case DepthSensorType::kKinect2:
      return "kinect2";
  }
  return "?";
}

CameraIntrinsics sensorIntrinsics(DepthSensorType type) {
  return type == DepthSensorType::kKinect2 ? CameraIntrinsics::kinect2() : CameraIntrinsics::kinect1();
}

double kinect1AxialSigma(double z, double theta, const DepthSensorParams& p) {
  const double dz = z - p.kinect1_sigma_z0;
  return p.kinect1_sigma_base + p.kinect1_sigma_quadratic * dz * dz +
         p.kinect1_sigma_angle / std::sqrt(std::max(z, 1e-3)) * angleFactor(theta);
}

double kinect2AxialSigma(double z, double theta, const DepthSensorParams& p) {
  return p.kinect2_sigma_a + p.kinect2_sigma_b * z + p.kinect2_sigma_c * z * z +
         p.kinect2_sigma_angle * std::pow(std::max(z, 0.0), 1.5) * angleFactor(theta);
}

double kinect1DepthStep(double z, const DepthSensorParams& p) { return p.disparity_step * z * z; }

DepthSensorModel::DepthSensorModel(DepthSensorType type, const CameraIntrinsics& intrinsics,
                                   const DepthSensorParams& params)
    : type_(type), intrinsics_(intrinsics), params_(params) {}

double DepthSensorModel::axialSigma(double z, double theta) const {
  switch (type_) {
    case DepthSensorType::kKinect1:
      return kinect1AxialSigma(z, theta, params_);
    case DepthSensorType::kKinect2:
      return kinect2AxialSigma(z, theta, params_);
    default:
      return 0.0;
  }
}

void DepthSensorModel::measure(const RenderedImage& ideal, uint64_t seed, cv::Mat* depth_m, cv::Mat* rgb) const {
  if (type_ == DepthSensorType::kIdeal) {
    *depth_m = ideal.depth.clone();
    *rgb = ideal.rgb.clone();
    return;
  }
  if (type_ == DepthSensorType::kKinect1) {
    measureKinect1(ideal, seed, depth_m);
  } else {
    measureKinect2(ideal, seed, depth_m);
  }
  // Colour: the slight blur of a Bayer camera's demosaicing and optics, then sensor noise.
  cv::Mat blurred;
  cv::GaussianBlur(ideal.rgb, blurred, cv::Size(3, 3), 0.6);
  cv::Mat noise(blurred.size(), CV_16SC3);
  cv::RNG cv_rng(splitmix(seed ^ 0xc0105ULL));
  cv_rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(params_.color_noise_sigma));
  cv::Mat sum;
  cv::add(blurred, noise, sum, cv::noArray(), CV_16SC3);
  sum.convertTo(*rgb, CV_8UC3);  // saturating
}

// Kinect v1 (structured light), in order: lateral edge noise, projector shadows, range limits,
// drop-outs (grazing, dark, next to depth jumps), axial noise and disparity quantisation, and the
// registration border.
void DepthSensorModel::measureKinect1(const RenderedImage& ideal, uint64_t seed, cv::Mat* depth_m) const {
  const DepthSensorParams& p = params_;
  const int W = ideal.depth.cols, H = ideal.depth.rows;
  std::mt19937_64 rng(splitmix(seed));
  std::normal_distribution<float> lateral(0.0f, static_cast<float>(p.lateral_sigma_px));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  // Lateral noise: each pixel may take the depth of a jittered neighbour, but only across a depth jump,
  // so edges wander by ~lateral_sigma_px while smooth surfaces keep their own depth.
  cv::Mat depth(H, W, CV_32FC1), cos_inc(H, W, CV_32FC1), albedo(H, W, CV_32FC1);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const int su = std::clamp(static_cast<int>(std::lround(u + lateral(rng))), 0, W - 1);
      const int sv = std::clamp(static_cast<int>(std::lround(v + lateral(rng))), 0, H - 1);
      const float z = ideal.depth.at<float>(v, u), zs = ideal.depth.at<float>(sv, su);
      const bool take = isJump(z, zs, p.edge_jump);
      const int tu = take ? su : u, tv = take ? sv : v;
      depth.at<float>(v, u) = take ? zs : z;
      cos_inc.at<float>(v, u) = ideal.cos_incidence.at<float>(tv, tu);
      albedo.at<float>(v, u) = ideal.albedo.at<float>(tv, tu);
    }
  }

  // Projector shadows. The projector sits at x = +baseline on the camera's row, so epipolar lines are
  // image rows and a point at (u, z) is lit at projector column u_p = u - f * b / z. A 1D z-buffer per row
  // (four cells per pixel) holds the nearest surface the projector sees in each column; a pixel farther
  // than that is in shadow (no pattern, no depth).
  const double fb = intrinsics_.fx * p.baseline;
  constexpr int kSub = 4;
  const int offset = static_cast<int>(std::ceil(fb / 0.2)) + 2;  // u_p >= -f b / 0.2 m
  std::vector<float> projector((W + offset + 2) * kSub);
  cv::Mat shadow(H, W, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < H; ++v) {
    std::fill(projector.begin(), projector.end(), std::numeric_limits<float>::infinity());
    const float* row = depth.ptr<float>(v);
    auto cell = [&](double u_p) {
      return std::clamp(static_cast<int>(std::floor((u_p + offset) * kSub)), 0, static_cast<int>(projector.size()) - 1);
    };
    for (int u = 0; u < W; ++u) {
      const float z = row[u];
      if (std::isnan(z)) continue;
      const double up = u - fb / z;
      // Connected to the next pixel: the surface spans the projector columns between them.
      const bool connected = u + 1 < W && !isJump(z, row[u + 1], p.edge_jump);
      const double up_next = connected ? (u + 1) - fb / row[u + 1] : up;
      const double lo = connected ? std::min(up, up_next) : up - 0.5;
      const double hi = connected ? std::max(up, up_next) : up + 0.5;
      for (int c = cell(lo), c_end = cell(hi); c <= c_end; ++c) {
        float zc = z;
        if (connected && up_next != up) {
          const double s = std::clamp(((c + 0.5) / kSub - offset - up) / (up_next - up), 0.0, 1.0);
          zc = static_cast<float>(z + s * (row[u + 1] - z));
        }
        projector[c] = std::min(projector[c], zc);
      }
    }
    for (int u = 0; u < W; ++u) {
      const float z = row[u];
      if (std::isnan(z)) continue;
      if (z > projector[cell(u - fb / z)] + p.shadow_tolerance) shadow.at<uint8_t>(v, u) = 255;
    }
  }

  depth_m->create(H, W, CV_32FC1);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const float z = depth.at<float>(v, u);
      float& out = depth_m->at<float>(v, u);
      out = kNaN;
      // Draw the random numbers for every pixel so that one effect does not shift another's noise.
      const double r_drop = unit(rng), r_gauss = gauss(rng);
      if (std::isnan(z) || shadow.at<uint8_t>(v, u) || z < p.kinect1_min_range || z > p.kinect1_max_range) continue;
      bool next_to_jump = false;
      for (const auto& d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
        const int nu = u + d.x, nv = v + d.y;
        if (nu >= 0 && nu < W && nv >= 0 && nv < H && isJump(z, depth.at<float>(nv, nu), p.edge_jump))
          next_to_jump = true;
      }
      const double p_surface = surfaceDropout(cos_inc.at<float>(v, u), albedo.at<float>(v, u), p);
      const double p_drop = 1.0 - (1.0 - p_surface) * (1.0 - (next_to_jump ? p.edge_dropout_probability : 0.0));
      if (r_drop < p_drop) continue;
      // Axial noise, then quantisation to the disparity grid 1/z = k * disparity_step. The Gaussian part
      // leaves room for the quantisation error (uniform, variance step^2 / 12) so that together they
      // have the std of the model sigma(z, theta).
      const double theta = std::acos(std::clamp(static_cast<double>(cos_inc.at<float>(v, u)), 0.0, 1.0));
      const double sigma = kinect1AxialSigma(z, theta, p);
      const double step = kinect1DepthStep(z, p);
      const double sigma_gauss = std::sqrt(std::max(0.0, sigma * sigma - step * step / 12.0));
      const double noisy = z + sigma_gauss * r_gauss;
      const double k = std::round(1.0 / (noisy * p.disparity_step));
      if (k <= 0.0) continue;
      out = static_cast<float>(1.0 / (k * p.disparity_step));
    }
  }
  const int left = std::clamp(p.registration_border_left, 0, W), right = std::clamp(p.registration_border_right, 0, W);
  const int top = std::clamp(p.registration_border_top, 0, H), bottom = std::clamp(p.registration_border_bottom, 0, H);
  depth_m->colRange(0, left).setTo(kNaN);
  depth_m->colRange(W - right, W).setTo(kNaN);
  depth_m->rowRange(0, top).setTo(kNaN);
  depth_m->rowRange(H - bottom, H).setTo(kNaN);
}

// Kinect v2 (time of flight): flying pixels at depth edges (a pixel integrates light from both
// surfaces), range limits, drop-outs (grazing, dark) and axial noise. No projector, so no shadows.
void DepthSensorModel::measureKinect2(const RenderedImage& ideal, uint64_t seed, cv::Mat* depth_m) const {
  const DepthSensorParams& p = params_;
  const int W = ideal.depth.cols, H = ideal.depth.rows;
  std::mt19937_64 rng(splitmix(seed));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  depth_m->create(H, W, CV_32FC1);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const double r_fly = unit(rng), r_mix = unit(rng), r_drop = unit(rng), r_gauss = gauss(rng);
      float& out = depth_m->at<float>(v, u);
      out = kNaN;
      float z = ideal.depth.at<float>(v, u);
      if (std::isnan(z)) continue;
      float lo = z, hi = z;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int nu = std::clamp(u + du, 0, W - 1), nv = std::clamp(v + dv, 0, H - 1);
          const float zn = ideal.depth.at<float>(nv, nu);
          if (std::isnan(zn)) continue;
          lo = std::min(lo, zn);
          hi = std::max(hi, zn);
        }
      }
      if (hi - lo > p.flying_pixel_jump && r_fly < p.flying_pixel_probability) {
        z = static_cast<float>(lo + r_mix * (hi - lo));  // mixed return, between the two surfaces
      }
      if (z < p.kinect2_min_range || z > p.kinect2_max_range) continue;
      if (r_drop < surfaceDropout(ideal.cos_incidence.at<float>(v, u), ideal.albedo.at<float>(v, u), p)) continue;
      const double theta = std::acos(std::clamp(static_cast<double>(ideal.cos_incidence.at<float>(v, u)), 0.0, 1.0));
      out = static_cast<float>(z + kinect2AxialSigma(z, theta, p) * r_gauss);
    }
  }
}

}  // namespace kinect3d
