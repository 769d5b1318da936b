#pragma once
// The turntable axis' position from wide-baseline overlaps (ours, beyond the thesis; a step of the
// `posegraph` method in turntable mode, global_alignment.h).
//
// Why: the pose graph's edges join views one to a few steps apart. Two views turned by delta about an axis
// through c differ by the translation t = (I - R(delta)) c (Eq. T1), so an edge fixes c only to its own
// translation error over |I - R| ~ delta. A lateral error b that the edges share (the SIFT pairs' sub-pixel
// localisation, the sensor's camera-fixed errors; measured 0.1 mm per edge on simulated scans started at
// the true poses) therefore moves the fitted axis by about b / delta - 0.7 mm at 45 views, more at 75 - and
// the loop closure cannot see it: every edge and the loop agree with the shifted axis. The views then
// place the object up to 2 |dc| apart across the turn, and the fused model is smeared by it (simulated
// bunny, 45 views: 0.30 mm RMSE at the true poses, 0.65 mm with rotations as good but this translation).
// Views 40-140 deg apart still see common surface, and there the same shift moves the overlap by
// 2 sin(Delta / 2) |dc|, up to 1.4 |dc|: the shift is observable where the step edges leave it free.
//
// Eq. A1: with the axis direction a and every view's angle theta_i held (the graph fixes them well), find the
// shift dc of the axis point, perpendicular to a, minimising
//   E(dc) = sum_{pairs (i, j)} sum_k h_k r_k^2,   r_k = n_k . (X_ij(c + dc) p_k - q_k),
//   X_ij(c) = T(a, c, theta_j)^-1 T(a, c, theta_i)   (Eq. T1: i's points in j's frame),
// p_k evenly sampled points of view i, q_k / n_k the nearest point of view j to X_ij p_k and its normal
// (within max_distance, normals within max_normal_angle_deg), h_k a Huber weight at huber_distance.
// Gauss-Newton on the two unknowns (Jacobian by central differences of X_ij in dc), correspondences found
// again each round, until the step is below `tolerance` (or the axis is kept). Geometry only: the SIFT pairs' shared
// bias is what moved the axis. Written here because no library refines one shared axis of a turntable model from
// point-to-plane pairs; the nearest neighbours are the project's NearestNeighbourSearch (FLANN).
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_registration/nearest_neighbour_search.h"
#include "kinect3d_registration/partial_cloud.h"
#include "kinect3d_registration/turntable_motion.h"

namespace kinect3d {

struct TurntableAxisRefinementParameters {
  /// Gauss-Newton rounds (fresh correspondences each) at most ...
  int max_rounds = 10;
  /// ... to converge: a round moves the axis point by less than this (metres). A refinement still moving
  /// after max_rounds is sliding along accidental neighbours, not converging: the axis is kept.
  double tolerance = 1e-5;
  /// Source points per pair and round (evenly subsampled).
  int points_per_pair = 300;
  /// A correspondence is the nearest target point within this distance (metres) ...
  double max_distance = 0.003;
  /// ... whose normal is within this angle of the moved source normal.
  double max_normal_angle_deg = 45.0;
  /// Huber weight's scale on the point-to-plane distance (metres, about the sensor's noise at 0.7 m).
  double huber_distance = 0.001;
  /// Fewest correspondences over all pairs for a round to count.
  int min_correspondences = 200;
  /// The smaller eigenvalue of the 2x2 normal matrix over the larger one at least this: below, one direction
  /// of the shift is not seen by the pairs (a surface of revolution on the axis) and the axis is kept.
  double min_conditioning = 1e-3;
  /// The surface must see a turn about the axis at least this much (TurntableAxisRefinementResult::
  /// turn_observability), or the axis is kept. Why: on a surface of revolution about the axis (a cylinder,
  /// a bottle) the wide pairs see the axis' position only through each view's radial profile, whose ends lie
  /// at grazing incidence where the sensor's errors are largest, and the fit follows those errors. Measured
  /// on the built-in textured cylinder, 45 views: observability 0.03-0.04 (Kinect v1 / v2), the refinement
  /// moved the axis 0.87 mm and the model's RMSE went 0.348 -> 1.178 mm (Kinect v1, denoised); from the true
  /// poses, Kinect v2 raw, the half-turn error went 0.75 -> 2.95 mm. Every other object measured: 0.30-0.69.
  double min_turn_observability = 0.15;
  /// A shift larger than this (metres) is not a small bias the edges shared: the axis is kept.
  double max_shift = 0.01;
};

struct TurntableAxisRefinementResult {
  bool refined = false;                             ///< The axis was moved (false: kept, `message` says why).
  TurntableAxis axis;                               ///< The refined axis (the input one when not refined).
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  ///< dc, object frame (metres).
  int pairs = 0, rounds = 0, correspondences = 0;   ///< correspondences: of the last round.
  double rms_before = 0.0, rms_after = 0.0;         ///< Huber-weighted RMS of r_k (metres), first and last round.
  /// How much the surface sees a turn about the axis (first round): the RMS over the correspondences of
  /// n . d(X p)/d(theta_j) over the RMS of |d(X p)/d(theta_j)| (Huber-weighted), the normals' share along
  /// the turn: 0 on a surface of revolution about the axis, 1 on facets facing along the turn.
  double turn_observability = 0.0;
  /// The shift in standard deviations of the last round's fit, sqrt(dc^T A dc / s^2) (A its normal matrix, s^2
  /// its weighted residual variance); optimistic, as neighbouring residuals are correlated. Reported, not
  /// gated on: at 45 views the models it improved had 3-21, and it hurt one at 4.9 (dragon, Kinect v2).
  double shift_sigmas = 0.0;
  std::string message;
};

class TurntableAxisRefinement {
 public:
  explicit TurntableAxisRefinement(const TurntableAxisRefinementParameters& parameters = {})
      : parameters_(parameters) {}
  const TurntableAxisRefinementParameters& parameters() const { return parameters_; }
  void setParameters(const TurntableAxisRefinementParameters& parameters) { parameters_ = parameters; }

  /// The views' clouds (camera frames, with normals) and a nearest-neighbour search over each; null or empty
  /// entries are views without a cloud.
  void setInputViews(const std::vector<ViewCloud::ConstPtr>& clouds,
                     const std::vector<NearestNeighbourSearch::ConstPtr>& searches);

  /// Eq. A1 for `axis` and one angle per view (radians, Eq. T1) over `pairs` (source i, target j) of views
  /// that overlap. Deterministic: the pairs' sums are added in the order given.
  void compute(const TurntableAxis& axis, const std::vector<double>& angles,
               const std::vector<std::pair<int, int>>& pairs, TurntableAxisRefinementResult& result) const;

 private:
  TurntableAxisRefinementParameters parameters_;
  std::vector<ViewCloud::ConstPtr> clouds_;
  std::vector<NearestNeighbourSearch::ConstPtr> searches_;
};

}  // namespace kinect3d
