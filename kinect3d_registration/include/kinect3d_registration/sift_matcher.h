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
  /// |cos| of the angle between each keypoint's viewing ray and the surface normal of its 5x5 depth
  /// plane (keypointDepth), same order: 1 facing the camera, towards 0 at grazing incidence.
  std::vector<float> incidence;
  double focal_px = 0.0;  ///< fx of the view, for the noise model.
  size_t size() const { return keypoints.size(); }
};

/// Putative 3D correspondences, source[i] <-> target[i]. `sigma[i]` is the standard deviation of
/// the difference of the two measured points (DepthNoiseModel::pairSigma of their camera depths,
/// incidence angles and keypoint scales),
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
  /// OpenCV SIFT settings (Lowe 2004 defaults but the contrast threshold); 0 features = keep all.
  /// contrast_threshold 0.02 instead of 0.04: a small object at 0.8 m covers ~100x150 pixels (less at
  /// Kinect v2's 512x424), where Lowe's value leaves tens of keypoints on a face; RANSAC and the
  /// ratio test sort the weaker ones (measured: every 15-view pair of the simulated objects registers).
  int max_features = 0;
  int octave_layers = 3;
  double contrast_threshold = 0.02;
  double edge_threshold = 10.0;
  double sigma = 1.6;
  /// Lowe's ratio test: best / second-best descriptor distance below this.
  double ratio = 0.8;
  /// Keep a match only when it is also the best match in the target -> source direction.
  bool mutual = true;
  /// Keypoints closer than this to the mask border (pixels) are dropped: their depth mixes object
  /// and background.
  int mask_erosion_px = 3;
  /// Keypoints nearer the object's outline (its mask's border, or the valid depth's without a mask) than
  /// this many times their size (OpenCV's diameter of the keypoint's neighbourhood) are dropped; 0 keeps
  /// them. Why: such a keypoint's neighbourhood holds the outline, which is where the surface turns away
  /// from the camera, not a mark on it: as the object turns the outline slides over the surface, and on an
  /// untextured object the outline and the shading are all SIFT finds. Those pairs agree with each other
  /// (12-25 RANSAC inliers per 8-degree step) on a turn about 30 % short and fixed the pose by themselves
  /// (simulated LINEMOD obj_000005 / obj_000001 untextured, Kinect v1, 45 views, denoised: 21 / 36 views
  /// more than 2 degrees off, none flagged; with 1: 0 / 0 off).
  double min_outline_distance_sizes = 1.0;
  /// Keypoints whose 5x5 depth neighbourhood leaves a larger RMS residual (metres) about its
  /// least-squares plane sit on a depth edge (keypointDepth). Several times the Kinect v1 noise and
  /// quantisation at 1 m; a 1 cm step across the window leaves ~2.5 mm, a 65-degree slant ~0.
  float max_depth_residual = 0.003f;
  /// Detection runs on the mask's bounding box plus this margin only (SIFT cost scales with area).
  int roi_margin_px = 24;
  /// When the object's mask box covers fewer than min_object_size_px^2 pixels, the detection image is
  /// enlarged (bicubic) by min_object_size_px / sqrt(area), at most max_upscale; 0 = never. At 0.8 m
  /// a mug covers ~80x90 pixels at Kinect v1 and ~40x50 at Kinect v2 (f 365): Lowe's doubled first
  /// octave still leaves too few keypoints there (measured: no Kinect v2 mug pair registered at 1x,
  /// every one at 2.5x); a box of 16 cm (~130 pixels) is left as it is.
  double min_object_size_px = 120.0;
  double max_upscale = 3.0;
  /// Noise model giving FeatureMatches::sigma.
  DepthNoiseModel noise;
  /// Guided matching (matchGuided): a target keypoint is a candidate for a source keypoint only when
  /// it lies within this distance (metres) of where a predicted pose puts the source point. The
  /// prediction of a turntable (the last step repeated) is good to a few millimetres at the object's
  /// radius; a hand-turned object needs a wider radius.
  double guided_radius = 0.02;
  /// Lowe's ratio among the candidates only: the second-best candidate is a nearby keypoint, so the
  /// test still rejects ambiguous texture, while keypoints on the other faces no longer compete.
  double guided_ratio = 0.8;
  /// A source keypoint with a single candidate is matched when the descriptor distance (OpenCV SIFT
  /// descriptors have norm 512) is below this: about the distance of true matches across a 30-40
  /// degree change of viewpoint, well below that of unrelated keypoints (~350-450).
  double guided_max_descriptor_distance = 250.0;
};

/// Depth at a keypoint (x, y) from a least-squares plane over its 5x5 window; false when a pixel of the
/// window is invalid or outside the mask, or the plane's RMS residual exceeds `max_residual` metres (a
/// depth edge; a slanted face fits its plane). `incidence`, when given, receives |cos| of the angle
/// between the viewing ray and the plane's normal.
bool keypointDepth(const RGBDFrame& frame, float x, float y, float max_residual, double& depth,
                   double* incidence = nullptr);

class SiftFeatureMatcher {
 public:
  SiftFeatureMatcher() : SiftFeatureMatcher(SiftMatcherParameters{}) {}
  explicit SiftFeatureMatcher(const SiftMatcherParameters& parameters);
  const SiftMatcherParameters& parameters() const { return parameters_; }

  /// Keypoints with valid depth inside the (eroded) mask. A frame without colour gives no features.
  void extract(const RGBDFrame& frame, SiftFeatures& features) const;
  /// Features of a reference view warped into another camera (predicted_view_warp.h): SIFT on the
  /// warped image, each keypoint moved back to the reference pixel it came from (`reference_pixel`,
  /// bilinear) and given the reference's depth there, so `points` are in the reference's optical frame.
  void extractWarped(const RGBDFrame& warped, const cv::Mat& reference_pixel, const RGBDFrame& reference,
                     SiftFeatures& features) const;
  /// Ratio-tested (and, if enabled, mutually consistent) matches source -> target.
  void match(const SiftFeatures& source, const SiftFeatures& target, FeatureMatches& matches) const;
  /// Guided matching with a predicted source -> target transform (thesis 3.2.2.1 gives no fallback for
  /// a face seen at a new, grazing angle, where foreshortening pushes most true matches over the global
  /// ratio test): candidates are the target keypoints within guided_radius of the predicted position,
  /// the ratio test runs among them (guided_ratio, or guided_max_descriptor_distance for a single
  /// candidate), and the match must be mutual among the candidates. The 3D pairs are the measured
  /// points, not the predicted ones: RANSAC and the fine step then correct the prediction.
  void matchGuided(const SiftFeatures& source, const SiftFeatures& target, const Eigen::Matrix4d& source_to_target,
                   FeatureMatches& matches) const;
  /// Localisation scale of keypoint i (DepthNoiseModel::pointSigma), used in FeatureMatches::sigma:
  /// max(1, size / (2 sigma_0)); larger keypoints are located less accurately.
  double localisationScale(const SiftFeatures& features, size_t i) const;

 private:
  SiftMatcherParameters parameters_;
  cv::Ptr<cv::SIFT> sift_;
};

}  // namespace kinect3d
