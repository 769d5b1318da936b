#include "kinect3d_registration/turntable_axis_refinement.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace kinect3d {

namespace {

/// One pair's share of a Gauss-Newton round.
struct PairSums {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  double weighted_squares = 0.0, weights = 0.0;
  double turn_squares = 0.0, lever_squares = 0.0;  ///< of n . dX/dtheta p and |dX/dtheta p|, Huber-weighted
  int count = 0;
};

Eigen::Matrix4d relativePose(const TurntableAxis& axis, double angle_source, double angle_target) {
  return turntablePose(axis, angle_target).inverse() * turntablePose(axis, angle_source);
}

}  // namespace

void TurntableAxisRefinement::setInputViews(const std::vector<ViewCloud::ConstPtr>& clouds,
                                            const std::vector<NearestNeighbourSearch::ConstPtr>& searches) {
  clouds_ = clouds;
  searches_ = searches;
}

void TurntableAxisRefinement::compute(const TurntableAxis& axis, const std::vector<double>& angles,
                                      const std::vector<std::pair<int, int>>& pairs,
                                      TurntableAxisRefinementResult& result) const {
  const TurntableAxisRefinementParameters& P = parameters_;
  result = TurntableAxisRefinementResult();
  result.axis = axis;
  const int n = static_cast<int>(std::min(clouds_.size(), searches_.size()));
  std::vector<std::pair<int, int>> usable;
  for (const auto& [i, j] : pairs) {
    if (i < 0 || j < 0 || i >= n || j >= n || i >= static_cast<int>(angles.size()) ||
        j >= static_cast<int>(angles.size()))
      continue;
    if (!clouds_[i] || clouds_[i]->empty() || !clouds_[j] || clouds_[j]->empty() || !searches_[j] ||
        searches_[j]->empty())
      continue;
    usable.emplace_back(i, j);
  }
  result.pairs = static_cast<int>(usable.size());
  if (usable.empty()) {
    result.message = "no pair of views far enough apart that overlap: axis kept";
    return;
  }

  const Eigen::Vector3d a = axis.direction.normalized();
  const Eigen::Vector3d u = a.unitOrthogonal(), v = a.cross(u);  // the plane of dc
  const double eps = 1e-4;                                       // metres, for the central differences
  const float max_d2 = static_cast<float>(P.max_distance * P.max_distance);
  const double min_cos = std::cos(P.max_normal_angle_deg * M_PI / 180.0);
  TurntableAxis current = axis;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  std::vector<PairSums> sums(usable.size());
  bool converged = false;
  for (int round = 1; round <= P.max_rounds; ++round) {
#pragma omp parallel for schedule(dynamic)
    for (int k = 0; k < static_cast<int>(usable.size()); ++k) {
      const int i = usable[k].first, j = usable[k].second;
      TurntableAxis plus_u = current, minus_u = current, plus_v = current, minus_v = current;
      plus_u.point += eps * u;
      minus_u.point -= eps * u;
      plus_v.point += eps * v;
      minus_v.point -= eps * v;
      const Eigen::Matrix4d X = relativePose(current, angles[i], angles[j]);
      // d(X p)/d(dc) by central differences: X is affine in p, so the difference of two transforms.
      const Eigen::Matrix4d dXu =
          (relativePose(plus_u, angles[i], angles[j]) - relativePose(minus_u, angles[i], angles[j])) / (2.0 * eps);
      const Eigen::Matrix4d dXv =
          (relativePose(plus_v, angles[i], angles[j]) - relativePose(minus_v, angles[i], angles[j])) / (2.0 * eps);
      const double eps_angle = 1e-4;  // radians
      const Eigen::Matrix4d dXt = (relativePose(current, angles[i], angles[j] + eps_angle) -
                                   relativePose(current, angles[i], angles[j] - eps_angle)) /
                                  (2.0 * eps_angle);
      const ViewCloud& source = *clouds_[i];
      const ViewCloud& target = *clouds_[j];
      const size_t stride = std::max<size_t>(1, source.size() / std::max(1, P.points_per_pair));
      PairSums s;
      for (size_t m = 0; m < source.size(); m += stride) {
        const Eigen::Vector4d p(source[m].x, source[m].y, source[m].z, 1.0);
        const Eigen::Vector3d x = (X * p).head<3>();
        int index;
        float d2;
        if (!searches_[j]->nearest(x.cast<float>(), max_d2, index, d2)) continue;
        const Eigen::Vector3d q = target[index].getVector3fMap().cast<double>();
        const Eigen::Vector3d nq = target[index].getNormalVector3fMap().cast<double>();
        const Eigen::Vector3d np = X.topLeftCorner<3, 3>() * source[m].getNormalVector3fMap().cast<double>();
        if (!(np.dot(nq) >= min_cos)) continue;
        const double r = nq.dot(x - q);
        const Eigen::Vector2d J(nq.dot((dXu * p).head<3>()), nq.dot((dXv * p).head<3>()));
        const double h = std::abs(r) <= P.huber_distance ? 1.0 : P.huber_distance / std::abs(r);
        s.A += h * J * J.transpose();
        s.b -= h * J * r;
        const Eigen::Vector3d turn = (dXt * p).head<3>();  // the point's velocity as view j turns
        s.turn_squares += h * nq.dot(turn) * nq.dot(turn);
        s.lever_squares += h * turn.squaredNorm();
        s.weighted_squares += h * r * r;
        s.weights += h;
        ++s.count;
      }
      sums[k] = s;
    }
    PairSums total;
    for (const PairSums& s : sums) {  // in the pairs' order: the same sum whatever the threads did
      total.A += s.A;
      total.b += s.b;
      total.weighted_squares += s.weighted_squares;
      total.weights += s.weights;
      total.count += s.count;
      total.turn_squares += s.turn_squares;
      total.lever_squares += s.lever_squares;
    }
    if (round == 1) {
      result.turn_observability = total.lever_squares > 0 ? std::sqrt(total.turn_squares / total.lever_squares) : 0.0;
      if (total.count >= P.min_correspondences && result.turn_observability < P.min_turn_observability) {
        std::ostringstream why;
        why << "the surface is close to one of revolution about the axis (turn observability "
            << result.turn_observability << ", min " << P.min_turn_observability << "): axis kept";
        result.message = why.str();
        result.rms_before = result.rms_after =
            total.weights > 0 ? std::sqrt(total.weighted_squares / total.weights) : 0.0;
        result.correspondences = total.count;
        return;
      }
    }
    result.correspondences = total.count;
    const double rms = total.weights > 0 ? std::sqrt(total.weighted_squares / total.weights) : 0.0;
    if (round == 1) result.rms_before = rms;
    result.rms_after = rms;
    if (total.count < P.min_correspondences) {
      std::ostringstream why;
      why << total.count << " correspondences over " << usable.size() << " pairs (min " << P.min_correspondences
          << "): axis kept";
      result.message = why.str();
      return;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(total.A);
    const double largest = eig.eigenvalues()(1), smallest = eig.eigenvalues()(0);
    if (!(largest > 0) || smallest < P.min_conditioning * largest) {
      std::ostringstream why;
      why << "the pairs do not fix the axis' position in every direction (conditioning " << smallest / largest
          << ", min " << P.min_conditioning << "): axis kept";
      result.message = why.str();
      return;
    }
    const Eigen::Vector2d step = total.A.ldlt().solve(total.b);
    shift += step;
    {  // the shift against this round's fit: sqrt(dc^T A dc / s^2), s^2 the weighted residual variance
      const double s2 = total.weighted_squares / std::max(1.0, total.weights);
      result.shift_sigmas = std::sqrt(shift.dot(total.A * shift) / std::max(1e-30, s2));
    }
    current.point = axis.point + shift.x() * u + shift.y() * v;
    result.rounds = round;
    if (shift.norm() > P.max_shift) {
      std::ostringstream why;
      why << "the wide pairs ask to move the axis by " << shift.norm() * 1000 << " mm (max " << P.max_shift * 1000
          << "): not a bias the edges shared, axis kept";
      result.message = why.str();
      return;
    }
    if (step.norm() < P.tolerance) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    std::ostringstream why;
    why << "the axis was still moving after " << P.max_rounds << " rounds (" << shift.norm() * 1000
        << " mm so far): axis kept";
    result.message = why.str();
    return;
  }
  result.refined = true;
  result.axis = current;
  result.shift = shift.x() * u + shift.y() * v;
  std::ostringstream status;
  status << "axis moved by " << result.shift.norm() * 1000 << " mm from " << usable.size() << " wide pairs ("
         << result.correspondences << " correspondences, RMS " << result.rms_before * 1000 << " -> "
         << result.rms_after * 1000 << " mm, " << result.rounds << " rounds, turn observability "
         << result.turn_observability << ", " << result.shift_sigmas << " sigmas)";
  result.message = status.str();
}

}  // namespace kinect3d
