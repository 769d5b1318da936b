#pragma once
// Joint multi-view refinement of a scan's poses (ours, beyond the thesis; the last step of the
// `posegraph` method, global_alignment.h): the pose graph (pose_graph.h) solves for the poses that best
// agree with relative-pose edges, each the minimum of one pairwise ICP from its own start, so whatever
// bias an edge's minimum carries (a wrong basin, a trimming that kept the wrong side of an edge) survives
// the solve. Here every pose is re-estimated at once from the raw overlaps of the pairs the graph joined,
// as multiway / global ICP does (Pulli 1999, "Multiview registration for large data sets"; Choi, Zhou &
// Koltun 2015 use the same one-pair-one-linear-system form):
//   E(T_1..T_n) = sum_{pairs (i,j)} N_eff / sigma_ij^2 [ (1 - w) sum_k wt_k r_k^2 + w sum_l wt_l |e_l|^2 ]  (Eq. M1)
//   r_k = n_k . (T_j^-1 T_i p_k - q_k)   point-to-plane, correspondences both ways (i's points in j, j's
//                                        points in i), nearest neighbours at the current poses
//                                        (NearestNeighbourSearch, one tree per view, built once)
//   e_l = T_j^-1 T_i pf_l - qf_l         the pair's SIFT pairs (the RANSAC inliers of its edge)
//   wt_k ~ h_k / sigma_k^2, normalised to sum 1 per term: sigma_k the pair's noise from the sensor model
//        (DepthNoiseModel::pairSigma at both camera depths), h_k a Huber weight at huber_sigmas sigma_k;
//        the correspondences are gated by the pairwise ICP's rejection (Eqs. R1-R2, adaptive_outlier_rejection.h).
//   w, N_eff, sigma_ij = max(min_sigma, the pair's RMS distance) as the pose graph weighs its edges
//        (sift_icp.h Eq. F1 at w_min, global_alignment.h), so the turntable prior keeps its balance.
// One round: each pair's cost is linearised about the current relative pose X_ij = T_j^-1 T_i, for a motion
// x' = R_w (x - c) + c + v of i's points in j's frame about their centroid c, into (H_ij, g_ij); its
// minimum Z_ij = exp(-H_ij^+ g_ij) X_ij with information H_ij is exactly the quadratic the pair adds to
// the joint Gauss-Newton step, so the step is solved as a pose graph of these one-step edges with
// PoseGraphOptimizer (Eq. G2, Ceres) - in turntable mode with the same unknowns and prior (Eqs. G3-G4:
// one angle per view about the shared axis, the axis, the small off-axis freedom G3 allows), in free
// mode on SE(3) - and the correspondences are found again at the new poses, until no pose moves by more
// than the tolerances (rounds of ICP, jointly). The fixed view holds the gauge. A pair the graph found
// degenerate (the spin of a symmetric surface, Eq. D1) keeps that motion free here too. The joint step is
// written here because no library solves multi-view point-to-plane ICP under a turntable model; the
// nonlinear solve is Ceres' (through PoseGraphOptimizer).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_registration/adaptive_outlier_rejection.h"
#include "kinect3d_registration/depth_noise_model.h"
#include "kinect3d_registration/nearest_neighbour_search.h"
#include "kinect3d_registration/partial_cloud.h"
#include "kinect3d_registration/pose_graph.h"

namespace kinect3d {

/// One pair of overlapping views (indices into the views), with its SIFT pairs (source frame <->
/// target frame, the standard deviation of each pair's difference), if any.
struct MultiViewPair {
  int source = 0, target = 0;
  std::vector<Eigen::Vector3f> feature_source, feature_target;
  std::vector<double> feature_sigma;
  /// The pair's surface leaves this motion free (Eq. D1's weakest motion (w, v) about `free_centre`,
  /// target frame, at the pair's pose); zero = none.
  Eigen::Matrix<double, 6, 1> free_motion = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d free_centre = Eigen::Vector3d::Zero();
};

struct MultiViewRefinementParameters {
  /// Rounds (correspondences found again, one joint Gauss-Newton step) at most.
  int max_rounds = 6;
  /// Converged when no active pose moves by more than these in a round (degrees; metres at the
  /// object centre).
  double rotation_tolerance_deg = 0.003;
  double translation_tolerance = 0.00003;
  /// Points per pair and direction (evenly subsampled from each view's cloud): the pair's system is
  /// 6 x 6 whatever the count, so a few hundred fix it to the sensor noise, and the cost is in the
  /// nearest-neighbour queries (pairs x 2 x points per round).
  int points_per_direction = 200;
  /// Fewest kept correspondences for a pair to count in a round.
  int min_correspondences = 30;
  double max_normal_angle_deg = 60.0;
  OutlierRejectionParameters rejection;
  /// Huber weight of a correspondence beyond this many of its sigmas.
  double huber_sigmas = 2.0;
  /// SIFT share of a pair's cost (w of Eq. M1; sift_icp.h's w_min) when it has SIFT pairs.
  double feature_weight = 0.5;
  /// N_eff and the floor of sigma_ij (as PoseGraphAlignmentParameters' effective_samples, min_sigma).
  double effective_samples = 100.0;
  double min_sigma = 0.001;
  /// The sensor (sigma_k of Eq. M1) and the focal length (pixels) its lateral term uses.
  DepthNoiseModel noise;
  double focal_px = 525.0;
  /// The joint solve: the turntable prior's sigmas (Eqs. G3-G4) and iterations of `graph`, with this loss
  /// on each pair's one-step edge (scale graph.loss_scale). Cauchy, as the graph's robust solve: a pair
  /// whose fresh correspondences disagree with the rest counts less. Measured (bench alignment, Kinect v1,
  /// 11 textured objects, refinement on): none -> cauchy 15 views median / max / last 0.293 / 1.344 / 0.577
  /// -> 0.259 / 1.231 / 0.537 deg, 45 views 0.249 / 1.567 / 0.288 -> 0.252 / 1.496 / 0.281.
  PoseGraphParameters graph;
  RobustLoss loss = RobustLoss::kCauchy;
  /// Safeguard: a refinement that moves any view farther than this from its input pose (degrees)
  /// left the basin the graph found; the input poses are kept and the result says why.
  double max_change_deg = 2.0;
};

struct MultiViewRefinementResult {
  bool refined = false;    ///< The poses were changed.
  bool converged = false;  ///< The last round moved no pose beyond the tolerances.
  int rounds = 0;
  int pairs = 0;                      ///< Pairs given.
  int pairs_used = 0;                 ///< Pairs with enough correspondences in the last round.
  std::vector<double> round_max_deg;  ///< Largest pose change of each round (degrees).
  double max_change_deg = 0.0;        ///< Largest change of a pose from its input (degrees).
  double median_change_deg = 0.0;
  std::string status;
  double milliseconds = 0.0;
};

class MultiViewRefinement {
 public:
  MultiViewRefinement() = default;
  explicit MultiViewRefinement(const MultiViewRefinementParameters& parameters) : parameters_(parameters) {}
  const MultiViewRefinementParameters& parameters() const { return parameters_; }
  void setParameters(const MultiViewRefinementParameters& parameters) { parameters_ = parameters; }

  /// Each view's cloud (own frame, with normals; null = not in the scan) and optionally its KD-tree over
  /// exactly that cloud (null: built here).
  void setInputViews(const std::vector<ViewCloud::ConstPtr>& clouds,
                     const std::vector<NearestNeighbourSearch::ConstPtr>& searches = {});
  void setPairs(const std::vector<MultiViewPair>& pairs) { pairs_ = pairs; }

  /// Refines `poses` (view -> object) of the nodes with `active` set from their current values; node
  /// `fixed` is held. `turntable` (optional, enabled) parameterises the poses as in PoseGraphOptimizer and
  /// is updated. Pairs that join inactive views are ignored. Throws std::invalid_argument on sizes that
  /// do not match the views.
  void compute(std::vector<Eigen::Matrix4d>& poses, const std::vector<char>& active, int fixed,
               PoseGraphTurntable* turntable, MultiViewRefinementResult& result) const;

  /// One pair's linearised cost (Eq. M1) at the relative pose `source_to_target`, as a pose graph edge
  /// (its one-step minimum and information); false when fewer than min_correspondences were kept.
  /// `rmse` receives the RMS distance of the kept surface pairs.
  bool pairEdge(const MultiViewPair& pair, const Eigen::Matrix4d& source_to_target, PoseGraphEdge& edge,
                double* rmse = nullptr) const;

 private:
  MultiViewRefinementParameters parameters_;
  std::vector<ViewCloud::ConstPtr> clouds_;
  std::vector<NearestNeighbourSearch::ConstPtr> searches_;
  std::vector<MultiViewPair> pairs_;
};

}  // namespace kinect3d
