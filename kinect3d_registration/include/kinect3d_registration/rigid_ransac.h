#pragma once
// RANSAC rigid transform from putative 3D correspondences (thesis 3.2.2.1, the coarse step):
// minimal 3-point samples, Umeyama (Eigen) fit, inlier threshold tied to the sensor's depth noise,
// refit on the inliers, a minimum inlier count.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace kinect3d {

struct RigidRansacParameters {
  /// Upper bound on the number of samples; the adaptive bound N = log(1 - confidence) / log(1 - w^3)
  /// (w = best inlier ratio so far) usually stops much earlier.
  int max_iterations = 5000;
  double confidence = 0.999;
  /// Correspondence i is an inlier when ||T s_i - t_i|| < tau_i with
  ///   tau_i = max(min_threshold, inlier_sigmas * sigma_i)
  /// where sigma_i is the noise of the pair (FeatureMatches::sigma, from DepthNoiseModel). 3 sigma
  /// keeps 97% of the true matches of a 3D Gaussian error.
  double inlier_sigmas = 3.0;
  /// Floor and fallback of the threshold (used when no sigmas are given), metres.
  double min_threshold = 0.004;
  /// Fewer inliers than this is a failure: 3 points always fit, a handful fit by chance.
  int min_inliers = 8;
  /// Samples whose points are closer than this to each other (metres) are degenerate.
  double min_sample_spread = 0.01;
  /// Maximum refit rounds (fit on inliers, recompute inliers) after the sampling.
  int refit_iterations = 10;
  unsigned int seed = 1;
};

struct RigidRansacResult {
  bool success = false;
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  ///< source -> target
  std::vector<int> inliers;                                 ///< Indices into the correspondences.
  int iterations = 0;
  double inlier_rmse = 0.0;  ///< RMS of ||T s_i - t_i|| over the inliers, metres.
  std::string status;        ///< "ok" or why it failed.
};

class RigidRansac {
 public:
  RigidRansac() = default;
  explicit RigidRansac(const RigidRansacParameters& parameters) : parameters_(parameters) {}
  const RigidRansacParameters& parameters() const { return parameters_; }

  /// `sigma` may be empty (then every threshold is min_threshold) or hold one value per pair.
  void compute(const std::vector<Eigen::Vector3f>& source, const std::vector<Eigen::Vector3f>& target,
               const std::vector<double>& sigma, RigidRansacResult& result) const;

 private:
  RigidRansacParameters parameters_;
};

/// Least-squares rigid transform (no scale) mapping source[i] to target[i] for i in `indices`
/// (Eigen::umeyama). Needs at least 3 non-collinear points.
Eigen::Matrix4d fitRigidTransform(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target, const std::vector<int>& indices);

}  // namespace kinect3d
