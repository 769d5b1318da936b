#pragma once
// Fine registration fusing structural and photometric information (thesis 3.2.2.2): ICP whose
// cost adds the spatial distances of the SIFT correspondence pairs cf to the nearest-neighbour
// term, with a dynamic weight between the two terms and adaptive outlier rejection
// (adaptive_outlier_rejection.h). The thesis cites its reference [12] without the formulas; the
// cost, weight and stopping rules below are ours.
//
// Iteration k = 1, 2, ... with T^(k-1) the current source -> target transform:
// Eq. 3.1:  q_i* = argmin_{q in Q} ||T^(k-1) p_i - q||            (FLANN, nearest_neighbour_search.h)
//   pairs whose normals differ by more than max_normal_angle are dropped, then Eqs. R1-R2 give the
//   kept sets S_k (structural) and F_k (SIFT).
// Eq. F1 (extends Eq. 3.2; alpha_i = (1 - w_k) / |S_k| on S_k, 0 elsewhere):
//   E_k(T) = (1 - w_k) / |S_k| sum_{i in S_k} r_i(T)^2 + w_k / W_k sum_{l in F_k} omega_l ||T pf_l - qf_l||^2,
//   omega_l = 1 / sigma_l^2 (the pair's noise, FeatureMatches::sigma; 1 without), W_k = sum_{F_k} omega_l.
//   A keypoint on a face seen at a slant is localised along the surface 1/cos(theta) times worse
//   (depth_noise_model.h), and where the surface leaves a motion free (the axis of a textured
//   cylinder) the SIFT pairs alone decide it, so each pair counts by what it can resolve.
//   point-to-point: r_i = ||T p_i - q_i*||;  point-to-plane: r_i = n_i* . (T p_i - q_i*).
//   Each term is normalised by its count (the SIFT term by its total weight W_k) so that w_k is the
//   share of the cost whatever the number of surface points (thousands) and SIFT pairs (tens).
// Eq. F2 (dynamic weight): w_k = w_min + (w_0 - w_min) exp(-(k - 1) / k_w), and w_k = 0 if F_k is empty.
//   Early on the nearest neighbours are off by the coarse error while the SIFT pairs are right by
//   construction, so the photometric term leads (w_0 = 0.8); near convergence the two share the cost
//   equally (w_min = 0.5). The dense surface pairs are more numerous but not more right: the
//   sensor's camera-fixed errors (disparity steps, shadow edges, the same in every view) pull a
//   near-symmetric object's turn towards no turn. Measured with `bench registration` at 15 views,
//   Kinect v1: w_min 0.1 -> 0.5 took the textured cylinder's mean error about the turntable axis from
//   +0.21 to +0.08 deg per pair and the median pair rotation of the four objects from 0.33 to 0.24 deg.
//   w_min > 0 keeps the SIFT pairs deciding the motions the surface leaves free (symmetry).
// Minimisation: point-to-point by weighted Kabsch (closed form, Eigen SVD); point-to-plane (and its
//   SIFT term) by one Gauss-Newton step on the small-angle linearisation, about the source centroid.
//   Written here because the mixed point-to-plane + point-to-point cost with per-term weights is not
//   among PCL's transformation estimators.
// Convergence: the update's rotation < rotation_epsilon and translation < translation_epsilon, or
//   max_iterations.
// Constraint (degeneracy test, after Gelfand et al. 2003): with c the source centroid and rho the RMS
//   radius about it, H = (1-w)/|S| sum J_i^T J_i + w/W sum omega_l J_l^T J_l, J_i = [((p_i - c) x n_i)/rho, n_i],
//   J_l = [-[pf_l - c]_x / rho, I_3]; v = the eigenvector of H's smallest eigenvalue, the motion the
//   cost fixes least (rotation scaled by rho, so v is a displacement in metres at the object's size).
//   H's eigenvalue itself is not used: on a cylinder, normal noise makes the symmetric motion look
//   constrained. Instead the pose is moved by +-delta along v and the cost re-evaluated with fresh
//   nearest neighbours, which on a surface that maps to itself find the same surface again:
// Eq. D1: constraint = min_{s = +-delta} (E(T_s) - E(T)) / delta^2,
//   E(T) = (1-w)/|S| sum r_i^2 (point-to-plane, pairs within tau_max) + w/W sum_{l in F} omega_l e_l^2.
//   About 0 for a motion that changes nothing (a plain cylinder spun about its axis), up to 1 for a
//   motion every point sees along its normal.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_registration/adaptive_outlier_rejection.h"
#include "kinect3d_registration/nearest_neighbour_search.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

enum class IcpMetric { kPointToPoint, kPointToPlane };

struct SiftIcpParameters {
  IcpMetric metric = IcpMetric::kPointToPlane;
  /// Use the SIFT term (false: plain ICP with the same correspondences and rejection).
  bool use_feature_term = true;
  /// Eq. F2: w_0, w_min, k_w.
  double initial_feature_weight = 0.8;
  double min_feature_weight = 0.5;
  double weight_decay_iterations = 2.0;
  int max_iterations = 30;
  double rotation_epsilon = 1e-4;     ///< rad (0.006 deg)
  double translation_epsilon = 1e-5;  ///< m
  double max_normal_angle_deg = 60.0;
  /// The source is subsampled (evenly) to at most this many points for the iterations.
  int max_source_points = 1500;
  /// Fitness / RMSE after convergence: source points with a target neighbour within this distance.
  double fitness_distance = 0.005;
  /// delta of Eq. D1, metres: well above the sensor noise, well below the object size.
  double constraint_displacement = 0.005;
  OutlierRejectionParameters rejection;
};

struct SiftIcpResult {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  ///< source -> target
  int iterations = 0;
  bool converged = false;
  double fitness = 0.0;  ///< Fraction of source points within fitness_distance of the target.
  double rmse = 0.0;     ///< RMS nearest-neighbour distance of those points, metres.
  int structural_inliers = 0;
  int feature_inliers = 0;  ///< SIFT pairs kept by Eq. R2 at the last iteration.
  int feature_pairs = 0;
  double constraint_ratio = 0.0;     ///< Eq. D1
  std::vector<double> weights;       ///< w_k per iteration (Eq. F2), for inspection.
  std::vector<char> feature_inlier;  ///< Per SIFT pair, kept at the last iteration.
  RejectionGates gates;              ///< Gates of the last iteration.
  /// The Gauss-Newton matrix of Eq. F1 at the result (the terms' shares as in the last iteration, each
  /// normalised by its count), for a motion x' = R_w (x - c) + c + v of the moved source about
  /// c = hessian_centre (target frame), rows and columns (w, v): what the pose graph's edge information
  /// is made of (pose_graph.h). Zero when fewer than 6 surface pairs were kept.
  Eigen::Matrix<double, 6, 6> hessian = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d hessian_centre = Eigen::Vector3d::Zero();
  /// v of Eq. D1 as a motion (w, v) about hessian_centre, unit length with w scaled by the RMS radius:
  /// the motion the cost fixes least, the one constraint_ratio measures.
  Eigen::Matrix<double, 6, 1> weakest_motion = Eigen::Matrix<double, 6, 1>::Zero();
};

class SiftIcp {
 public:
  SiftIcp() = default;
  explicit SiftIcp(const SiftIcpParameters& parameters) : parameters_(parameters) {}
  const SiftIcpParameters& parameters() const { return parameters_; }
  void setParameters(const SiftIcpParameters& parameters) { parameters_ = parameters; }

  /// Source cloud with normals, in its own frame.
  void setInputSource(const ViewCloud::ConstPtr& source);
  /// Target cloud with normals; builds the KD-tree.
  void setInputTarget(const ViewCloud::ConstPtr& target);
  /// ... with its KD-tree already built (over exactly this cloud), e.g. shared by every pair that has
  /// this view as its target.
  void setInputTarget(const ViewCloud::ConstPtr& target, const NearestNeighbourSearch::ConstPtr& search);
  /// SIFT pairs cf: source_points[l] (source frame) <-> target_points[l] (target frame), with the
  /// standard deviation of each pair's difference (omega_l of Eq. F1; empty = equal weights).
  /// Throws std::invalid_argument when the sizes differ or a sigma is not positive.
  void setFeaturePairs(const std::vector<Eigen::Vector3f>& source_points,
                       const std::vector<Eigen::Vector3f>& target_points, const std::vector<double>& sigma = {});

  /// Runs from `initial` (T^(0), e.g. the RANSAC result). Throws std::logic_error without clouds.
  void compute(const Eigen::Matrix4d& initial, SiftIcpResult& result) const;

  /// Eq. F2.
  static double featureWeight(const SiftIcpParameters& parameters, int iteration);

 private:
  SiftIcpParameters parameters_;
  ViewCloud::ConstPtr source_, target_;
  NearestNeighbourSearch::ConstPtr tree_;
  std::vector<Eigen::Vector3f> feature_source_, feature_target_;
  std::vector<double> feature_weight_;  ///< omega_l, 1 / sigma_l^2
};

}  // namespace kinect3d
