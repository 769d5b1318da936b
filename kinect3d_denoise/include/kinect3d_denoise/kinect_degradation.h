#pragma once
// Kinect-style degradation of a ground-truth depth image for the hole-filling benchmark, in the
// spirit of Yang et al.'s synthetically degraded Middlebury set the thesis evaluates on (4.3.1):
//  - structural holes along depth discontinuities: a shadow band on the far (background) side of
//    every discontinuity, on the side away from the projector, as wide as the disparity jump times
//    shadow_px_per_unit (a Kinect shadow is as wide as the disparity difference), with ragged rows;
//  - a thin band of random drop-outs at every discontinuity, on its far side (the near surface
//    stays measured up to its rim: structural holes are the far side's, 4.3.1 and issue 4);
//  - random isolated holes and irregular hole blobs in flat areas (dark / shiny surface drop-outs);
//  - mild Gaussian noise on the remaining pixels, quantised like the input.
// Depths are in the image's own units (8-bit grey levels for Middlebury). Deterministic per seed.
#include <cstdint>

#include <opencv2/core.hpp>

namespace kinect3d {

struct KinectDegradationParams {
  uint64_t seed = 1;
  double discontinuity_threshold = 6.0;  ///< Neighbour depth jump that makes a discontinuity (depth units).
  bool larger_is_nearer = true;          ///< Disparity-like input (Middlebury grey levels); false for metric depth.
  int projector_side = +1;               ///< +1: projector to the right, shadows left of foreground; -1 mirrored.
  double shadow_px_per_unit = 0.12;      ///< Shadow width per depth unit of jump (pixels).
  int min_shadow_px = 2;                 ///< Shadow width bounds (pixels).
  int max_shadow_px = 14;
  int shadow_jitter_px = 2;            ///< Ragged shadow border: each row's width varies by up to this.
  int edge_band_px = 1;                ///< Drop-out band on the far side of every discontinuity: this + 1 px wide ...
  double edge_band_dropout = 0.3;      ///< ... and the probability a pixel in it is dropped.
  double flat_margin_px = 6.0;         ///< Random holes keep this far from discontinuities ("flat areas").
  double random_hole_fraction = 0.01;  ///< Isolated random holes, fraction of the flat pixels.
  double blobs_per_megapixel = 30.0;   ///< Irregular hole blobs (unions of 3 discs) in flat areas ...
  int min_blob_radius_px = 2;          ///< ... of disc radii in this range.
  int max_blob_radius_px = 7;
  /// Additive Gaussian noise on valid pixels (depth units), before quantisation: 0.25 grey levels
  /// moves ~5% of the pixels by one level. Mild on purpose: the thesis' plane test (t = 0.09 of
  /// Eq. 4.5, in grey levels squared) assumes flat areas flat to within quantisation, as in Yang et
  /// al.'s set; with sigma >~ 0.4 every hole's rim fails the plane test and J' covers every hole.
  double noise_sigma = 0.25;
  double quantisation_step = 1.0;  ///< Output rounded to multiples of this (1 = grey levels; 0 = none).
};

class KinectDegradation {
 public:
  KinectDegradation() = default;
  explicit KinectDegradation(const KinectDegradationParams& params) : params_(params) {}
  const KinectDegradationParams& params() const { return params_; }

  /// truth: CV_32FC1, NaN / <= 0 = no ground truth (stays a hole). degraded: CV_32FC1, NaN = hole.
  void compute(const cv::Mat& truth, cv::Mat& degraded) const;

 private:
  KinectDegradationParams params_;
};

}  // namespace kinect3d
