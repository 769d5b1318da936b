#pragma once
// Test scenes for the registration tests: an analytic ray caster of a cylinder or a box spinning on
// a turntable in front of a Kinect-like camera (depth noise from DepthNoiseModel, quantised), with
// exact ground-truth poses. Stands in for the capture stage's turntable simulator so the tests own
// their inputs and can place a textured or a plain surface exactly where a wrong answer would show.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_registration/depth_noise_model.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d_test {

enum class Shape { kCylinder, kBox };

struct TurntableScene {
  Shape shape = Shape::kCylinder;
  bool textured = true;
  double radius = 0.06, height = 0.15;         ///< cylinder, metres
  Eigen::Vector3d box_size{0.16, 0.14, 0.10};  ///< box x (width), y (height), z (depth)
  double distance = 0.8;                       ///< camera to turntable axis, metres
  double tilt_deg = 25.0;                      ///< camera looking down by this angle
  bool noise = true;
  unsigned int seed = 7;
  cv::Vec3b plain_colour{200, 70, 50};
  kinect3d::CameraIntrinsics intrinsics = kinect3d::CameraIntrinsics::kinect1();

  Eigen::Vector3d centre() const { return {0.0, 0.0, distance}; }
  /// Object-local -> camera rotation at turntable angle `spin_deg` (spin about local y, the axis).
  Eigen::Matrix3d rotation(double spin_deg) const {
    return (Eigen::AngleAxisd(tilt_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(spin_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()))
        .toRotationMatrix();
  }
  /// Pose (view -> object = view-0 optical frame) of the view taken at `spin_deg` when view 0 was at 0.
  Eigen::Matrix4d pose(double spin_deg) const {
    const Eigen::Matrix3d R = rotation(0.0) * rotation(spin_deg).transpose();
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = centre() - R * centre();
    return T;
  }
  /// Turntable axis direction in the view-0 frame (for perturbing about it).
  Eigen::Vector3d axis() const { return rotation(0.0) * Eigen::Vector3d::UnitY(); }
};

namespace detail {

inline uint32_t hash3(int a, int b, int c) {
  uint32_t h = static_cast<uint32_t>(a) * 73856093u ^ static_cast<uint32_t>(b) * 19349663u ^
               static_cast<uint32_t>(c) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}

/// Random-cell texture over surface coordinates (s, t) in metres, two scales so that SIFT finds
/// blobs and corners at the distances of a turntable scan.
inline cv::Vec3f texture(double s, double t, int face) {
  const int i = static_cast<int>(std::floor(s / 0.014)), j = static_cast<int>(std::floor(t / 0.014));
  const uint32_t h = hash3(i, j, face);
  cv::Vec3f c(static_cast<float>(h & 255), static_cast<float>((h >> 8) & 255), static_cast<float>((h >> 16) & 255));
  const int k = static_cast<int>(std::floor(s / 0.006)), l = static_cast<int>(std::floor(t / 0.006));
  const float m = 0.6f + 0.4f * static_cast<float>(hash3(k, l, face + 17) & 255) / 255.0f;
  return c * m;
}

/// Ray (origin o, direction d, object-local) against the shape: distance, local point and normal.
inline bool intersect(const TurntableScene& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t_hit,
                      Eigen::Vector3d& normal, cv::Vec3f& colour) {
  t_hit = std::numeric_limits<double>::infinity();
  Eigen::Vector3d x;
  if (s.shape == Shape::kCylinder) {
    const double a = d.x() * d.x() + d.z() * d.z(), b = 2 * (o.x() * d.x() + o.z() * d.z()),
                 c = o.x() * o.x() + o.z() * o.z() - s.radius * s.radius;
    const double disc = b * b - 4 * a * c;
    if (disc >= 0 && a > 0) {
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      const Eigen::Vector3d p = o + t * d;
      if (t > 0 && std::abs(p.y()) <= s.height / 2) {
        t_hit = t;
        normal = Eigen::Vector3d(p.x(), 0, p.z()) / s.radius;
        const double phi = std::atan2(p.z(), p.x());
        colour = texture(phi * s.radius, p.y(), 0);
      }
    }
    for (int side : {-1, 1}) {
      if (std::abs(d.y()) < 1e-12) continue;
      const double t = (side * s.height / 2 - o.y()) / d.y();
      const Eigen::Vector3d p = o + t * d;
      if (t > 0 && t < t_hit && p.x() * p.x() + p.z() * p.z() <= s.radius * s.radius) {
        t_hit = t;
        normal = Eigen::Vector3d(0, side, 0);
        colour = texture(p.x(), p.z(), side > 0 ? 1 : 2);
      }
    }
  } else {
    const Eigen::Vector3d half = s.box_size / 2;
    double t_near = -std::numeric_limits<double>::infinity(), t_far = std::numeric_limits<double>::infinity();
    int axis = -1, sign = 0;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        if (std::abs(o[k]) > half[k]) return false;
        continue;
      }
      double t1 = (-half[k] - o[k]) / d[k], t2 = (half[k] - o[k]) / d[k];
      int s1 = -1;
      if (t1 > t2) {
        std::swap(t1, t2);
        s1 = 1;
      }
      if (t1 > t_near) {
        t_near = t1;
        axis = k;
        sign = s1;
      }
      t_far = std::min(t_far, t2);
    }
    if (t_near <= t_far && t_near > 0 && axis >= 0) {
      t_hit = t_near;
      normal = Eigen::Vector3d::Zero();
      normal[axis] = sign;
      const Eigen::Vector3d p = o + t_near * d;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      colour = texture(p[u], p[v], 2 * axis + (sign > 0 ? 1 : 0) + 3);
    }
  }
  return std::isfinite(t_hit);
}

}  // namespace detail

/// Renders the view at turntable angle `spin_deg`: rgb (2x2 supersampled), depth in metres with
/// NaN background, mask. `view_seed` varies the noise between views.
inline kinect3d::RGBDFrame renderTurntableView(const TurntableScene& s, double spin_deg, uint32_t view_id = 0) {
  const auto& K = s.intrinsics;
  kinect3d::RGBDFrame f;
  f.intrinsics = K;
  f.view_id = view_id;
  f.stamp = view_id;
  f.rgb = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(40, 170, 60));
  f.depth = cv::Mat(K.height, K.width, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  f.mask = cv::Mat::zeros(K.height, K.width, CV_8UC1);
  const Eigen::Matrix3d R = s.rotation(spin_deg);
  const Eigen::Vector3d o = R.transpose() * (-s.centre());
  const kinect3d::DepthNoiseModel noise = kinect3d::DepthNoiseModel::kinect1();
  std::mt19937 rng(s.seed * 7919u + view_id);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      cv::Vec3f sum(0, 0, 0);
      int hits = 0;
      for (int sub = 0; sub < 5; ++sub) {
        // sample 0 is the pixel centre (gives depth and mask); 1-4 a 2x2 grid for the colour.
        const double du = sub == 0 ? 0.0 : ((sub - 1) % 2 ? 0.25 : -0.25);
        const double dv = sub == 0 ? 0.0 : ((sub - 1) / 2 ? 0.25 : -0.25);
        const Eigen::Vector3d ray((u + du - K.cx) / K.fx, (v + dv - K.cy) / K.fy, 1.0);
        const Eigen::Vector3d d = R.transpose() * ray;
        double t;
        Eigen::Vector3d n;
        cv::Vec3f c;
        const bool hit = detail::intersect(s, o, d, t, n, c);
        if (sub == 0) {
          if (!hit) break;
          double z = t;  // ray has unit z, so t is the depth
          if (s.noise) {
            z += noise.axialSigma(z) * gauss(rng);
            const double step = noise.quantisation * z * z;
            z = std::round(z / step) * step;
          }
          f.depth.at<float>(v, u) = static_cast<float>(z);
          f.mask.at<uint8_t>(v, u) = 255;
          continue;
        }
        if (!s.textured) c = cv::Vec3f(s.plain_colour[0], s.plain_colour[1], s.plain_colour[2]);
        const double shade = 0.35 + 0.65 * std::abs(n.dot(d.normalized()));
        sum += hit ? c * static_cast<float>(shade) : cv::Vec3f(40, 170, 60);
        ++hits;
      }
      if (hits) {
        const cv::Vec3f c = sum / static_cast<float>(hits);
        f.rgb.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                                              cv::saturate_cast<uint8_t>(c[2]));
      }
    }
  }
  return f;
}

/// Rotation angle (degrees) of the error between two poses, and the translation error (metres) at
/// `point` (view frame; the object centre): how far apart the two poses put the object. Measured at
/// the camera origin instead, 0.1 deg of rotation would read as 1.4 mm at 0.8 m.
/// The registration clouds (PartialCloudBuilder's defaults) of a full turn of `views` views, view i at
/// turntable angle i * 360 / views, each rendered with its own noise (view id i).
inline std::vector<kinect3d::ViewCloud::ConstPtr> turntableClouds(const TurntableScene& s, int views) {
  const kinect3d::PartialCloudBuilder builder;
  std::vector<kinect3d::ViewCloud::ConstPtr> clouds;
  for (int i = 0; i < views; ++i) {
    kinect3d::ViewCloud::Ptr cloud(new kinect3d::ViewCloud);
    builder.compute(renderTurntableView(s, i * 360.0 / views, static_cast<uint32_t>(i)), *cloud);
    clouds.push_back(cloud);
  }
  return clouds;
}

inline void poseError(const Eigen::Matrix4d& estimate, const Eigen::Matrix4d& truth, const Eigen::Vector3d& point,
                      double& rotation_deg, double& translation_m) {
  const Eigen::Matrix4d E = truth.inverse() * estimate;
  rotation_deg = Eigen::AngleAxisd(Eigen::Matrix3d(E.topLeftCorner<3, 3>())).angle() * 180.0 / M_PI;
  translation_m = ((estimate - truth) * point.homogeneous()).head<3>().norm();
}

}  // namespace kinect3d_test
