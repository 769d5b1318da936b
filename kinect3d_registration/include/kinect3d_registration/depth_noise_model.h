#pragma once
// Axial depth noise of Kinect-class sensors, used to tie registration thresholds (RANSAC inlier
// distance, ICP gates) to what the sensor can actually resolve instead of fixed millimetres.
#include <string>

#include <Eigen/Core>

namespace kinect3d {

/// sigma_z(z) = c0 + c1 z + c2 z^2 (metres, z in metres), combined with the quantisation step
/// q(z) = k_q z^2 as a uniform error (q / sqrt(12)) and a lateral keypoint localisation error of
/// `pixel_sigma` pixels, which on a surface seen at incidence angle theta (c = |cos theta|) moves the
/// point along the surface by 1/c as much in the direction of the slant (the pixel's footprint):
///   sigma(p)^2 = sigma_z(z)^2 + (k_q z^2)^2 / 12 + (z * s * pixel_sigma / f)^2 * (1 + 1 / c^2)
/// c is clamped to min_incidence (a keypoint the plane test kept at a near-grazing angle). s >= 1 is the
/// keypoint's localisation scale: a keypoint detected on a coarser octave of the scale space is located
/// on a coarser grid, its error grows with its scale (Lowe 2004 sec. 4; Zeisl et al., BMVC 2009); the
/// SIFT matcher passes s = max(1, keypoint size / 2 sigma_0) (SiftFeatureMatcher::localisationScale).
/// Kinect v1: sigma_z = 1.2 mm + 1.9 mm (z - 0.4)^2 (Nguyen 2012), q = 2.85e-3 z^2 (DESIGN.md 6).
/// Kinect v2: sigma_z = 1.5 - 0.5 z + 0.3 z^2 mm, no disparity quantisation.
struct DepthNoiseModel {
  double c0 = 1.504e-3, c1 = -1.52e-3, c2 = 1.9e-3;  ///< Kinect v1 defaults (expanded Nguyen model).
  double quantisation = 2.85e-3;                     ///< k_q, metres^-1.
  double pixel_sigma = 0.5;                          ///< Keypoint localisation error, pixels.
  double min_incidence = 0.2;                        ///< Clamp of c = |cos theta| (78 degrees).

  static DepthNoiseModel kinect1();
  static DepthNoiseModel kinect2();
  /// "kinect1" / "kinect2"; throws InputError naming the value otherwise.
  static DepthNoiseModel fromName(const std::string& sensor);

  /// Axial standard deviation sigma_z(z), metres.
  double axialSigma(double z) const;
  /// Standard deviation of a 3D point measured at depth z with focal length f (pixels) on a surface
  /// at incidence |cos theta| = incidence, localised to localisation_scale * pixel_sigma: sigma(p) above.
  double pointSigma(double z, double focal_px, double incidence = 1.0, double localisation_scale = 1.0) const;
  /// Standard deviation of the difference of two independently measured points (camera-frame depths,
  /// incidences and localisation scales).
  double pairSigma(double z_source, double z_target, double focal_px, double incidence_source = 1.0,
                   double incidence_target = 1.0, double localisation_source = 1.0,
                   double localisation_target = 1.0) const;
};

}  // namespace kinect3d
