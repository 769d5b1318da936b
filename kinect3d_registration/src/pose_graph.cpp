#include "kinect3d_registration/pose_graph.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "kinect3d_capture/error.h"

namespace kinect3d {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// L^T with L L^T = information (eigen-decomposed: an information matrix may be singular along the
/// motions an edge does not see).
Matrix6d squareRootInformation(const Matrix6d& information) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (information + information.transpose()));
  const Eigen::Matrix<double, 6, 1> d = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return d.asDiagonal() * eig.eigenvectors().transpose();
}

/// log of a unit quaternion as an angle-axis vector (Ceres' QuaternionToAngleAxis takes w, x, y, z and
/// picks the short way round).
template <typename T>
Eigen::Matrix<T, 3, 1> logRotation(const Eigen::Quaternion<T>& q) {
  const T wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  Eigen::Matrix<T, 3, 1> aa;
  ceres::QuaternionToAngleAxis(wxyz, aa.data());
  return aa;
}

/// Eq. G1.
struct EdgeCost {
  EdgeCost(const PoseGraphEdge& edge)
      : z_rotation(Eigen::Matrix3d(edge.transform.topLeftCorner<3, 3>())),
        z_translation(edge.transform.topRightCorner<3, 1>()),
        centre(edge.centre),
        sqrt_information(squareRootInformation(edge.information)) {
    z_rotation.normalize();
  }
  template <typename T>
  bool operator()(const T* qi, const T* ti, const T* qj, const T* tj, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> Qi(qi), Qj(qj);
    const Eigen::Map<const Vec3> Ti(ti), Tj(tj);
    const Eigen::Quaternion<T> Qx = Qj.conjugate() * Qi;
    const Vec3 tx = Qj.conjugate() * (Ti - Tj);
    const Eigen::Quaternion<T> Qz = z_rotation.cast<T>();
    const Eigen::Quaternion<T> Qe = Qx * Qz.conjugate();
    const Vec3 te = tx - Qe * z_translation.cast<T>();
    const Vec3 c = centre.cast<T>();
    Eigen::Matrix<T, 6, 1> r;
    r.template head<3>() = logRotation(Qe);
    r.template tail<3>() = Qe * c + te - c;
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(residual);
    out = sqrt_information.cast<T>() * r;
    return true;
  }
  Eigen::Quaterniond z_rotation;
  Eigen::Vector3d z_translation, centre;
  Matrix6d sqrt_information;
};

/// Eq. G3.
struct TurntablePriorCost {
  TurntablePriorCost(const Eigen::Vector3d& c, double sigma_r, double sigma_t)
      : centre(c), sigma_rotation(sigma_r), sigma_translation(sigma_t) {}
  template <typename T>
  bool operator()(const T* qi, const T* ti, const T* axis, const T* point, const T* angle, T* residual) const {
    using std::cos;
    using std::sin;
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> Qi(qi);
    const Eigen::Map<const Vec3> Ti(ti), a(axis), p(point);
    const T half = angle[0] * T(0.5);
    Eigen::Quaternion<T> Qa;
    Qa.w() = cos(half);
    Qa.vec() = a * sin(half);
    const Vec3 ta = p - Qa * p;
    const Eigen::Quaternion<T> Qe = Qa.conjugate() * Qi;
    const Vec3 te = Qa.conjugate() * (Ti - ta);
    const Vec3 c = centre.cast<T>();
    const Vec3 rr = logRotation(Qe) / T(sigma_rotation);
    const Vec3 rt = (Qe * c + te - c) / T(sigma_translation);
    for (int k = 0; k < 3; ++k) residual[k] = rr[k], residual[3 + k] = rt[k];
    return true;
  }
  Eigen::Vector3d centre;
  double sigma_rotation, sigma_translation;
};

/// Eq. G4.
struct StepPriorCost {
  StepPriorCost(double expected, double sigma) : expected_turn(expected), sigma_angle(sigma) {}
  template <typename T>
  bool operator()(const T* angle, const T* fixed_angle, T* residual) const {
    residual[0] = (angle[0] - fixed_angle[0] - T(expected_turn)) / T(sigma_angle);
    return true;
  }
  double expected_turn, sigma_angle;
};

}  // namespace

RobustLoss parseRobustLoss(const std::string& name) {
  if (name == "none") return RobustLoss::kNone;
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  throw InputError("robust loss '" + name + "' is not one of none, huber, cauchy");
}

Eigen::Matrix<double, 6, 1> PoseGraphOptimizer::edgeResidual(const PoseGraphEdge& edge,
                                                             const Eigen::Matrix4d& source_pose,
                                                             const Eigen::Matrix4d& target_pose) {
  const Eigen::Matrix4d e = target_pose.inverse() * source_pose * edge.transform.inverse();
  const Eigen::Matrix3d r = e.topLeftCorner<3, 3>();
  const Eigen::AngleAxisd aa(r);
  Eigen::Matrix<double, 6, 1> out;
  out.head<3>() = aa.angle() * aa.axis();
  out.tail<3>() = r * edge.centre + e.topRightCorner<3, 1>() - edge.centre;
  return out;
}

void PoseGraphOptimizer::optimize(std::vector<Eigen::Matrix4d>& poses, const std::vector<char>& active,
                                  const std::vector<PoseGraphEdge>& edges, int fixed, PoseGraphTurntable* turntable,
                                  PoseGraphSummary& summary) const {
  const auto t0 = std::chrono::steady_clock::now();
  summary = PoseGraphSummary();
  const PoseGraphParameters& p = parameters_;
  const int n = static_cast<int>(poses.size());
  if (static_cast<int>(active.size()) != n) throw std::invalid_argument("PoseGraphOptimizer: active size differs");
  if (fixed < 0 || fixed >= n || !active[fixed]) throw std::invalid_argument("PoseGraphOptimizer: bad fixed node");
  for (const PoseGraphEdge& e : edges)
    if (e.source < 0 || e.source >= n || e.target < 0 || e.target >= n || !active[e.source] || !active[e.target] ||
        e.source == e.target)
      throw std::invalid_argument("PoseGraphOptimizer: an edge joins nodes that are not in the graph");

  // Parameter blocks: quaternion (x, y, z, w) + translation per node.
  std::vector<Eigen::Quaterniond> q(n);
  std::vector<Eigen::Vector3d> t(n);
  for (int i = 0; i < n; ++i) {
    q[i] = Eigen::Quaterniond(Eigen::Matrix3d(poses[i].topLeftCorner<3, 3>())).normalized();
    t[i] = poses[i].topRightCorner<3, 1>();
  }
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  auto addNode = [&](int i) {
    if (problem.HasParameterBlock(q[i].coeffs().data())) return;
    problem.AddParameterBlock(q[i].coeffs().data(), 4, new ceres::EigenQuaternionManifold);
    problem.AddParameterBlock(t[i].data(), 3);
    if (i == fixed) {
      problem.SetParameterBlockConstant(q[i].coeffs().data());
      problem.SetParameterBlockConstant(t[i].data());
    }
  };
  auto makeLoss = [&]() -> ceres::LossFunction* {
    switch (p.loss) {
      case RobustLoss::kHuber:
        return new ceres::HuberLoss(p.loss_scale);
      case RobustLoss::kCauchy:
        return new ceres::CauchyLoss(p.loss_scale);
      case RobustLoss::kNone:
        break;
    }
    return nullptr;
  };
  for (const PoseGraphEdge& e : edges) {
    addNode(e.source);
    addNode(e.target);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<EdgeCost, 6, 4, 3, 4, 3>(new EdgeCost(e)), makeLoss(),
                             q[e.source].coeffs().data(), t[e.source].data(), q[e.target].coeffs().data(),
                             t[e.target].data());
  }

  Eigen::Vector3d axis, point;
  std::vector<double> angles;
  if (turntable && turntable->enabled) {
    if (static_cast<int>(turntable->angles.size()) != n)
      throw std::invalid_argument("PoseGraphOptimizer: one turntable angle per node is needed");
    axis = turntable->axis.direction.normalized();
    point = turntable->axis.point;
    angles = turntable->angles;
    problem.AddParameterBlock(axis.data(), 3, new ceres::SphereManifold<3>);
    problem.AddParameterBlock(point.data(), 3);
    for (int i = 0; i < n; ++i) {
      if (!active[i]) continue;
      addNode(i);
      problem.AddParameterBlock(&angles[i], 1);
      if (i == fixed) problem.SetParameterBlockConstant(&angles[i]);
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<TurntablePriorCost, 6, 4, 3, 3, 3, 1>(new TurntablePriorCost(
              turntable->centre, p.turntable_rotation_sigma_deg * M_PI / 180.0, p.turntable_translation_sigma)),
          nullptr, q[i].coeffs().data(), t[i].data(), axis.data(), point.data(), &angles[i]);
    }
    if (turntable->known_step) {
      if (static_cast<int>(turntable->scan_index.size()) != n)
        throw std::invalid_argument("PoseGraphOptimizer: one scan index per node is needed for a known step");
      for (int i = 0; i < n; ++i) {
        if (!active[i] || i == fixed) continue;
        const double expected = turntable->step * (turntable->scan_index[i] - turntable->scan_index[fixed]);
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<StepPriorCost, 1, 1, 1>(
                                     new StepPriorCost(expected, p.step_sigma_deg * M_PI / 180.0)),
                                 nullptr, &angles[i], &angles[fixed]);
      }
    }
  }
  if (problem.NumResidualBlocks() == 0) {
    summary.message = "no edges";
    summary.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return;
  }

  ceres::Solver::Options options;
  // A pose graph's normal equations are sparse (each edge couples two nodes, the turntable prior a node
  // with the axis): SuiteSparse's Cholesky where Ceres has it (Debian's does), dense otherwise. 75 views
  // are ~600 unknowns, where the dense factorisation was most of the solve.
  options.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)
                                   ? ceres::SPARSE_NORMAL_CHOLESKY
                                   : ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = p.max_iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.function_tolerance = 1e-10;
  options.parameter_tolerance = 1e-10;
  ceres::Solver::Summary s;
  ceres::Solve(options, &problem, &s);
  summary.solved = s.IsSolutionUsable();
  summary.iterations = static_cast<int>(s.iterations.size());
  summary.initial_cost = s.initial_cost;
  summary.final_cost = s.final_cost;
  std::ostringstream msg;
  msg << s.BriefReport();
  summary.message = msg.str();
  if (summary.solved) {
    for (int i = 0; i < n; ++i) {
      if (!active[i]) continue;
      poses[i].setIdentity();
      poses[i].topLeftCorner<3, 3>() = q[i].normalized().toRotationMatrix();
      poses[i].topRightCorner<3, 1>() = t[i];
    }
    if (turntable && turntable->enabled) {
      turntable->axis.direction = axis.normalized();
      turntable->axis.point = point;
      turntable->angles = angles;
    }
  }
  for (const PoseGraphEdge& e : edges) {
    const Eigen::Matrix<double, 6, 1> r =
        squareRootInformation(e.information) * edgeResidual(e, poses[e.source], poses[e.target]);
    summary.edge_chi2.push_back(r.squaredNorm());
    // Cauchy's weight 1 / (1 + chi^2 / a^2) is below 0.2 here: the loss has all but dropped the edge.
    summary.edge_outlier.push_back(p.loss != RobustLoss::kNone && r.squaredNorm() > 4.0 * p.loss_scale * p.loss_scale);
  }
  summary.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace kinect3d
