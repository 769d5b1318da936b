#pragma once
// Pose graph optimisation of a scan (ours, beyond the thesis' single-loop SLERP distribution of 3.2.3),
// solved with Ceres. Nodes are view poses T_i (view -> object) on SE(3), a unit quaternion (Ceres'
// EigenQuaternionManifold) and a translation; view `fixed` (the object frame's view) is held.
// An edge (i, j) is a pairwise registration Z_ij of view i against view j (source i -> target j,
// SiftIcp: the ICP with the SIFT term), with the Gauss-Newton matrix of its cost as information:
//   E_ij = (T_j^-1 T_i) Z_ij^-1,   r_ij = [log R_E ; R_E c + t_E - c]               (Eq. G1)
//   cost = sum_edges rho(|L_ij^T r_ij|^2)                                          (Eq. G2)
// with c the edge's centre (target frame), Lambda_ij = L L^T its information, rho a robust loss
// (Cauchy or Huber, Ceres' LossFunction): a wrong loop edge costs a bounded amount instead of bending
// every pose towards it.
// Turntable prior (turntable_motion.h, Eq. T1): the axis (a on Ceres' SphereManifold, p) and one angle
// theta_i per view are unknowns beside the poses, and each pose is tied to A(theta_i) by
//   r_i = [log(R_A^T R_i) / sigma_r ; (E_i c - c) / sigma_t],  E_i = A(theta_i)^-1 T_i  (Eq. G3)
// With a known turntable step s (a motorised turntable): (theta_i - theta_f - s k_i) / sigma_s, k_i the
// view's place in the scan (Eq. G4).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_registration/turntable_motion.h"

namespace kinect3d {

struct PoseGraphEdge {
  int source = 0, target = 0;                               ///< Node indices; Z: source -> target.
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  ///< Z_ij = measured T_target^-1 T_source
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();         ///< c of Eq. G1, target frame
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();  ///< (w, v) about c
  bool loop = false;  ///< A loop edge (for reports; it is weighed like any other).
};

enum class RobustLoss { kNone, kHuber, kCauchy };
/// "none", "huber", "cauchy"; throws InputError naming the value.
RobustLoss parseRobustLoss(const std::string& name);

struct PoseGraphParameters {
  RobustLoss loss = RobustLoss::kCauchy;
  /// The loss' scale on the whitened residual norm: an edge this many sigmas off starts to count less.
  double loss_scale = 3.0;
  int max_iterations = 100;
  /// Eq. G3: how closely a turntable holds the camera on its circle (a rigid mount: hundredths of a
  /// degree, tenths of a millimetre at the object).
  double turntable_rotation_sigma_deg = 0.03;
  double turntable_translation_sigma = 0.0003;
  /// Eq. G4: the uncertainty of a known step, per view.
  double step_sigma_deg = 0.3;
};

/// The turntable unknowns, in and out (initial values from TurntableFitter).
struct PoseGraphTurntable {
  bool enabled = false;
  TurntableAxis axis;
  std::vector<double> angles;                        ///< One per node (radians); nodes not in the graph are ignored.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< c of Eq. G3, object frame
  bool known_step = false;
  double step = 0.0;            ///< s of Eq. G4, radians (signed like the angles)
  std::vector<int> scan_index;  ///< k_i of Eq. G4, one per node
};

struct PoseGraphSummary {
  bool solved = false;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  /// Per edge, |L^T r|^2 at the solution, and whether the robust loss took it for an outlier (chi beyond
  /// the loss scale).
  std::vector<double> edge_chi2;
  std::vector<char> edge_outlier;
  std::string message;
  double milliseconds = 0.0;
};

class PoseGraphOptimizer {
 public:
  PoseGraphOptimizer() = default;
  explicit PoseGraphOptimizer(const PoseGraphParameters& parameters) : parameters_(parameters) {}
  const PoseGraphParameters& parameters() const { return parameters_; }
  void setParameters(const PoseGraphParameters& parameters) { parameters_ = parameters; }

  /// Optimises the poses of the nodes with `active` set (others are left as they are) from their
  /// current values; node `fixed` is held. Edges must join active nodes (throws std::invalid_argument
  /// otherwise). `turntable` (optional) adds Eqs. G3-G4 and is updated.
  void optimize(std::vector<Eigen::Matrix4d>& poses, const std::vector<char>& active,
                const std::vector<PoseGraphEdge>& edges, int fixed, PoseGraphTurntable* turntable,
                PoseGraphSummary& summary) const;

  /// r of Eq. G1 for the poses given (for tests and reports).
  static Eigen::Matrix<double, 6, 1> edgeResidual(const PoseGraphEdge& edge, const Eigen::Matrix4d& source_pose,
                                                  const Eigen::Matrix4d& target_pose);

 private:
  PoseGraphParameters parameters_;
};

}  // namespace kinect3d
