#pragma once
// SIFT correspondences between two views (thesis 3.2.2.1): keypoints and descriptors on the colour
// images (OpenCV SIFT), Lowe's ratio test and mutual consistency, 3D points from the depth at the
// keypoints. Their RANSAC inliers become the pairs cf = {(pf_l, qf_l)} of the fine step.
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_registration/depth_noise_model.h"

namespace kinect3d {

/// SIFT keypoints of one view that have a usable depth, with their 3D points (optical frame).
struct SiftFeatures {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;                  ///< CV_32F, one row per keypoint.
  std::vector<Eigen::Vector3f> points;  ///< Back-projected keypoints, metres, same order.
  double focal_px = 0.0;                ///< fx of the view, for the noise model.
  size_t size() const { return keypoints.size(); }
};

/// Putative 3D correspondences, source[i] <-> target[i]. `sigma[i]` is the standard deviation of
/// the difference of the two measured points (DepthNoiseModel::pairSigma of their camera depths),
/// so thresholds stay right after the points are moved to another frame.
struct FeatureMatches {
  std::vector<Eigen::Vector3f> source;
  std::vector<Eigen::Vector3f> target;
  std::vector<double> sigma;
  std::vector<int> source_keypoint, target_keypoint;
  size_t size() const { return source.size(); }
  void clear();
  /// Keeps only the matches at `indices` (in that order).
  void select(const std::vector<int>& indices);
};

struct SiftMatcherParameters {
  /// OpenCV SIFT settings (Lowe 2004 defaults); 0 features = keep all.
  int max_features = 0;
  int octave_layers = 3;
  double contrast_threshold = 0.04;
  double edge_threshold = 10.0;
  double sigma = 1.6;
  /// Lowe's ratio test: best / second-best descriptor distance below this.
  double ratio = 0.8;
  /// Keep a match only when it is also the best match in the target -> source direction.
  bool mutual = true;
  /// Keypoints closer than this to the mask border (pixels) are dropped: their depth mixes object
  /// and background.
  int mask_erosion_px = 3;
  /// Keypoints whose 5x5 depth neighbourhood spans more than this (metres) sit on a depth edge.
  float max_depth_spread = 0.01f;
  /// Detection runs on the mask's bounding box plus this margin only (SIFT cost scales with area).
  int roi_margin_px = 24;
  /// Noise model giving FeatureMatches::sigma.
  DepthNoiseModel noise;
};

class SiftFeatureMatcher {
 public:
  SiftFeatureMatcher() : SiftFeatureMatcher(SiftMatcherParameters{}) {}
  explicit SiftFeatureMatcher(const SiftMatcherParameters& parameters);
  const SiftMatcherParameters& parameters() const { return parameters_; }

  /// Keypoints with valid depth inside the (eroded) mask. A frame without colour gives no features.
  void extract(const RGBDFrame& frame, SiftFeatures& features) const;
  /// Ratio-tested (and, if enabled, mutually consistent) matches source -> target.
  void match(const SiftFeatures& source, const SiftFeatures& target, FeatureMatches& matches) const;

 private:
  SiftMatcherParameters parameters_;
  cv::Ptr<cv::SIFT> sift_;
};

}  // namespace kinect3d
