#pragma once
// The turntable motion model (ours, beyond the thesis): in a turntable scan the camera stands still and
// the object turns, so in the `object` frame (view 0's optical frame) every camera pose is a rotation
// about one fixed line, the turntable axis (direction a, through point p):
//   A(theta) = [R(a, theta) | p - R(a, theta) p]          (Eq. T1)
// TurntableFitter fits a, p and one angle per view to registered poses by least squares:
//   a = argmin_{|a| = 1} sum_i |(R_i - I) a|^2            (Eq. T2: the smallest eigenvector; each R_i fixes a)
//   theta_i = the twist of R_i about a                     (swing-twist decomposition of its quaternion)
//   p = argmin sum_i |(I - R(a, theta_i)) p - t_i|^2      (Eq. T3, with a.p = a.c fixing p along the axis)
// and reports how far the poses are from the model (rotation RMS, and the RMS displacement of the
// object centre c): a turntable scan fits to its registration noise, a hand-held one does not.
// One wrong pairwise step tilts every pose after it, so when the poses miss the bounds the steps
// D_k = T_k^-1 T_k+1 are fitted robustly (Eq. T4): each is A(phi_k) about the same line, in its own
// frame, for a turntable; Eqs. T2-T3 over the inlier steps (trimmed, iterated), and the decision on
// how many steps are inliers, how closely they turn about the line, and how closely the poses re-chained
// over the inliers (outlier steps replaced by the line's turn) fit it.
//
// symmetryAxis() finds the axis of a surface of revolution from its own points: a rotation about that
// axis moves every point along its surface, so the point-to-plane normal matrix
//   H = sum_i J_i J_i^T, J_i = [(x_i - c) x n_i ; n_i]     (Gelfand et al. 2003)
// has a null vector (w, v) whose screw axis is the symmetry axis (direction w, through c + w x v / |w|^2).
// That is where an untextured, rotationally symmetric object turns, whatever its angle.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct TurntableAxis {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();  ///< a, unit
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       ///< p, a point on the axis
};

/// Eq. T1: the view -> object pose of a camera turned by `angle` (radians) about `axis`.
Eigen::Matrix4d turntablePose(const TurntableAxis& axis, double angle);
/// The twist angle (radians, in (-pi, pi]) of the rotation of `pose` about `direction`.
double twistAngle(const Eigen::Matrix4d& pose, const Eigen::Vector3d& direction);

struct TurntableFitParameters {
  /// The fit needs this many poses turning at least min_turn_deg in all: the axis of a small turn is
  /// not determined.
  int min_views = 3;
  double min_turn_deg = 10.0;
  /// A turntable scan: the registered poses deviate from Eq. T1 by at most these RMS figures (its
  /// registration noise and drift about other axes are tenths of a degree and a few millimetres; a
  /// hand-held camera leaves the circle by centimetres and turns about changing axes).
  double max_rotation_rms_deg = 1.5;
  double max_translation_rms = 0.008;
  /// Robust test (Eq. T4), when the poses miss those bounds: a wrong pairwise step tilts every pose after
  /// it, so the poses can leave one axis by degrees while all other steps turn about it. Each step
  /// between consecutive poses is itself a turn about the same line (in its own frame, which a turn about
  /// the line maps onto itself); a step is an outlier when it leaves the line fitted to the inlier steps
  /// by more than step_outlier_deg or step_outlier_translation (at the object's centre), and the poses
  /// are a turntable's when at least min_step_inlier_fraction of the steps are inliers whose RMS is
  /// within max_step_rotation_rms_deg and max_step_translation_rms, and the poses re-chained with each
  /// outlier step replaced by the line's turn fit the line within the bounds above or, if larger, the
  /// steps' RMS times sqrt(steps) (their noise adds up as a random walk; a hand-held camera's steps wander
  /// by centimetres and turn about changing axes, or wander a little the same way at every step).
  double step_outlier_deg = 1.5;
  double step_outlier_translation = 0.003;
  double min_step_inlier_fraction = 0.6;
  double max_step_rotation_rms_deg = 0.75;
  double max_step_translation_rms = 0.0015;
};

struct TurntableFit {
  bool valid = false;  ///< Enough poses and turn for an axis.
  TurntableAxis axis;
  std::vector<double> angles;   ///< theta_i per input pose, radians, unwrapped in input order.
  double rotation_rms_deg = 0;  ///< RMS angle of A(theta_i)^-1 R_i
  double translation_rms = 0;   ///< RMS of |T_i c - A(theta_i) c|, metres
  double max_rotation_deg = 0, max_translation = 0;
  /// Eq. T4 (computed when the poses miss the bounds): steps, inlier steps, their RMS off the line.
  int steps = 0, inlier_steps = 0;
  double step_rotation_rms_deg = 0, step_translation_rms = 0;
  bool is_turntable = false;  ///< valid and within the parameters' bounds (the poses', or Eq. T4's)
  std::string reason;         ///< Why it is or is not a turntable, with the figures.
};

class TurntableFitter {
 public:
  TurntableFitter() = default;
  explicit TurntableFitter(const TurntableFitParameters& parameters) : parameters_(parameters) {}
  const TurntableFitParameters& parameters() const { return parameters_; }
  void setParameters(const TurntableFitParameters& parameters) { parameters_ = parameters; }

  /// Fits Eqs. T2-T3 to `poses` (view -> object, in scanning order); `centre` is the object's centre in
  /// the object frame (the residuals are measured there). The axis direction is signed so that the
  /// angles grow along the scan.
  void compute(const std::vector<Eigen::Matrix4d>& poses, const Eigen::Vector3d& centre, TurntableFit& fit) const;

 private:
  TurntableFitParameters parameters_;
};

/// The symmetry axis of `cloud` (with normals) when its surface is one of revolution: true when H's
/// smallest eigenvalue is below max_ratio of the next one and its null vector is a rotation (not a
/// slide along a plane or an extrusion). `ratio` receives that eigenvalue ratio.
bool symmetryAxis(const ViewCloud& cloud, TurntableAxis& axis, double max_ratio = 0.02, double* ratio = nullptr);

}  // namespace kinect3d
