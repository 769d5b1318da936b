#pragma once
// The reference view's colour as seen from the current camera, warped with the current depth and a
// predicted pose (the coarse step's help for faces that turned to or from a grazing angle). SIFT is
// invariant to rotation and scale but not to the strong foreshortening of a face that turns from 65
// to 40 degrees off the line of sight between two turntable views; the thesis' coarse step (3.2.2.1)
// then finds too few matches exactly where the object shows a new face. Warping the reference into
// the current view's geometry undoes the foreshortening, so SIFT on the warped image matches the
// current image again; the 3D point of a warped keypoint is then read from the reference's own
// depth at the pixel it came from, so the pairs measure the reference surface, not the prediction.
//
// Eq. W1: for a current pixel u with depth z(u) (inside the mask):
//   X = K_c^-1 [u, 1] z(u),  Y = T X (T: current -> reference camera, predicted),  u' = pi_r(Y)
//   I_w(u) = I_r(u') (bilinear) and M(u) = u' when u' lies in the reference mask and
//   |z_r(u') - Y_z| < max_depth_difference (the reference sees that surface: not occluded, not a
//   newly revealed face); otherwise u is invalid (mask 0, depth NaN).
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d {

struct PredictedViewWarpParameters {
  /// Visibility test of Eq. W1, metres: several sigma of the sensor plus the prediction's error along
  /// the line of sight, far below the depth step of an occluding surface.
  float max_depth_difference = 0.015f;
};

class PredictedViewWarp {
 public:
  PredictedViewWarp() = default;
  explicit PredictedViewWarp(const PredictedViewWarpParameters& parameters) : parameters_(parameters) {}
  const PredictedViewWarpParameters& parameters() const { return parameters_; }

  /// Eq. W1. `warped`: the current view's grid and intrinsics, rgb = the reference colour, depth = the
  /// current depth and mask = 255 where valid. `reference_pixel`: CV_32FC2, u' per valid pixel (-1
  /// elsewhere). Throws InputError when either frame lacks colour or is invalid.
  void compute(const RGBDFrame& current, const RGBDFrame& reference, const Eigen::Matrix4d& current_to_reference,
               RGBDFrame& warped, cv::Mat& reference_pixel) const;

 private:
  PredictedViewWarpParameters parameters_;
};

}  // namespace kinect3d
