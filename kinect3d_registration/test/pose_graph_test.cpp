#include "kinect3d_registration/pose_graph.h"

#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

using namespace kinect3d;

namespace {

constexpr double kDeg = M_PI / 180.0;

double angleDeg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return Eigen::AngleAxisd(Eigen::Matrix3d((a.inverse() * b).topLeftCorner<3, 3>())).angle() / kDeg;
}

/// A turntable ring: the object 0.7 m in front of camera 0, turning about a tilted vertical axis.
struct Ring {
  TurntableAxis axis;
  std::vector<Eigen::Matrix4d> truth;
  Eigen::Vector3d centre{0.0, 0.0, 0.7};
};

Ring makeRing(int n) {
  Ring ring;
  ring.axis.direction = Eigen::Vector3d(0.0, -0.95, -0.3).normalized();
  ring.axis.point = ring.centre;
  for (int i = 0; i < n; ++i) ring.truth.push_back(turntablePose(ring.axis, 2.0 * M_PI * i / n));
  return ring;
}

Eigen::Matrix<double, 6, 6> information(double sigma_deg, double sigma_m) {
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Zero();
  info.diagonal() << Eigen::Vector3d::Constant(1.0 / std::pow(sigma_deg * kDeg, 2)),
      Eigen::Vector3d::Constant(1.0 / (sigma_m * sigma_m));
  return info;
}

PoseGraphEdge edgeFromTruth(const Ring& ring, int i, int j,
                            const Eigen::Matrix4d& error = Eigen::Matrix4d::Identity()) {
  PoseGraphEdge e;
  e.source = i;
  e.target = j;
  e.transform = error * ring.truth[j].inverse() * ring.truth[i];
  e.centre = (ring.truth[j].inverse() * ring.centre.homogeneous()).head<3>();
  e.information = information(0.2, 0.0005);
  return e;
}

/// The poses chained from the edges i -> i-1, each turned a further `drift_deg` short: pairwise drift.
std::vector<Eigen::Matrix4d> drifted(const Ring& ring, double drift_deg) {
  std::vector<Eigen::Matrix4d> poses = ring.truth;
  TurntableAxis axis = ring.axis;
  for (size_t i = 0; i < poses.size(); ++i) poses[i] = turntablePose(axis, -drift_deg * kDeg * i) * ring.truth[i];
  return poses;
}

}  // namespace

TEST(PoseGraph, RecoversInjectedDriftFromTheLoopEdges) {
  const int n = 24;
  const Ring ring = makeRing(n);
  std::vector<PoseGraphEdge> edges;
  for (int i = 1; i < n; ++i) edges.push_back(edgeFromTruth(ring, i, i - 1));
  edges.push_back(edgeFromTruth(ring, n - 1, 0));  // the loop
  std::vector<Eigen::Matrix4d> poses = drifted(ring, 0.4);
  ASSERT_GT(angleDeg(poses[n - 1], ring.truth[n - 1]), 9.0);
  PoseGraphSummary summary;
  PoseGraphOptimizer().optimize(poses, std::vector<char>(n, 1), edges, 0, nullptr, summary);
  ASSERT_TRUE(summary.solved) << summary.message;
  for (int i = 0; i < n; ++i) EXPECT_LT(angleDeg(poses[i], ring.truth[i]), 0.01) << "view " << i;
  EXPECT_LT(summary.final_cost, 1e-6);
}

TEST(PoseGraph, LeavesALoopOfIdenticalPosesUnchanged) {
  const int n = 10;
  Ring ring;
  ring.truth.assign(n, Eigen::Matrix4d::Identity());
  std::vector<PoseGraphEdge> edges;
  for (int i = 0; i < n; ++i) edges.push_back(edgeFromTruth(ring, (i + 1) % n, i));
  std::vector<Eigen::Matrix4d> poses = ring.truth;
  PoseGraphSummary summary;
  PoseGraphOptimizer().optimize(poses, std::vector<char>(n, 1), edges, 0, nullptr, summary);
  ASSERT_TRUE(summary.solved) << summary.message;
  for (int i = 0; i < n; ++i) EXPECT_LT((poses[i] - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(PoseGraph, RobustLossDownWeightsAWrongLoopEdge) {
  const int n = 24;
  const Ring ring = makeRing(n);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1 * kDeg);
  std::vector<PoseGraphEdge> edges;
  for (int i = 1; i < n; ++i) {
    for (int g = 1; g <= 2 && i - g >= 0; ++g) {
      const Eigen::Matrix4d err =
          turntablePose(TurntableAxis{Eigen::Vector3d::UnitY(), Eigen::Vector3d(0, 0, 0.7)}, noise(rng));
      edges.push_back(edgeFromTruth(ring, i, i - g, err));
    }
  }
  edges.push_back(edgeFromTruth(ring, n - 1, 0));
  // A wrong loop match: view 12 registered onto view 0 as if the object were symmetric (no turn at all).
  PoseGraphEdge wrong = edgeFromTruth(ring, 12, 0);
  wrong.transform = Eigen::Matrix4d::Identity();
  wrong.loop = true;
  edges.push_back(wrong);

  for (RobustLoss loss : {RobustLoss::kCauchy, RobustLoss::kNone}) {
    PoseGraphParameters parameters;
    parameters.loss = loss;
    std::vector<Eigen::Matrix4d> poses = ring.truth;
    PoseGraphSummary summary;
    PoseGraphOptimizer(parameters).optimize(poses, std::vector<char>(n, 1), edges, 0, nullptr, summary);
    ASSERT_TRUE(summary.solved) << summary.message;
    double worst = 0.0;
    for (int i = 0; i < n; ++i) worst = std::max(worst, angleDeg(poses[i], ring.truth[i]));
    if (loss == RobustLoss::kCauchy) {
      EXPECT_LT(worst, 0.3) << "the wrong edge bent the poses";
      EXPECT_TRUE(summary.edge_outlier.back()) << "chi2 " << summary.edge_chi2.back();
    } else {
      EXPECT_GT(worst, 5.0) << "without the robust loss the wrong edge should bend the poses";
    }
  }
}

TEST(PoseGraph, TurntablePriorHoldsPosesOnTheAxisAndTheKnownStep) {
  const int n = 12;
  const Ring ring = makeRing(n);
  // Only a chain with a biased step (each edge 0.3 deg short, no loop edge): alone it drifts; the known
  // step of 30 deg pulls every view back.
  std::vector<PoseGraphEdge> edges;
  for (int i = 1; i < n; ++i) {
    PoseGraphEdge e = edgeFromTruth(ring, i, i - 1);
    e.transform = ring.truth[i - 1].inverse() * turntablePose(ring.axis, 2.0 * M_PI * i / n - 0.3 * kDeg);
    e.information = information(1.0, 0.002);
    edges.push_back(e);
  }
  std::vector<Eigen::Matrix4d> poses = drifted(ring, 0.3);
  PoseGraphTurntable turntable;
  turntable.enabled = true;
  turntable.axis.direction = (ring.axis.direction + Eigen::Vector3d(0.02, 0.0, 0.01)).normalized();
  turntable.axis.point = ring.axis.point + Eigen::Vector3d(0.003, 0.0, -0.002);
  turntable.centre = ring.centre;
  turntable.known_step = true;
  turntable.step = 2.0 * M_PI / n;
  for (int i = 0; i < n; ++i) {
    turntable.angles.push_back(turntable.step * i * 0.99);
    turntable.scan_index.push_back(i);
  }
  PoseGraphParameters parameters;
  parameters.step_sigma_deg = 0.05;
  PoseGraphSummary summary;
  PoseGraphOptimizer(parameters).optimize(poses, std::vector<char>(n, 1), edges, 0, &turntable, summary);
  ASSERT_TRUE(summary.solved) << summary.message;
  for (int i = 0; i < n; ++i) EXPECT_LT(angleDeg(poses[i], ring.truth[i]), 0.1) << "view " << i;
  EXPECT_LT(std::acos(std::min(1.0, std::abs(turntable.axis.direction.dot(ring.axis.direction)))) / kDeg, 0.2);
}

TEST(PoseGraph, RejectsEdgesToNodesOutsideTheGraph) {
  std::vector<Eigen::Matrix4d> poses(3, Eigen::Matrix4d::Identity());
  PoseGraphEdge e;
  e.source = 2;
  e.target = 0;
  PoseGraphSummary summary;
  EXPECT_THROW(PoseGraphOptimizer().optimize(poses, {1, 1, 0}, {e}, 0, nullptr, summary), std::invalid_argument);
}
