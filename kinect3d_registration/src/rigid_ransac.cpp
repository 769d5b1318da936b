#include "kinect3d_registration/rigid_ransac.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

namespace kinect3d {

Eigen::Matrix4d fitRigidTransform(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target, const std::vector<int>& indices) {
  Eigen::Matrix3Xd s(3, indices.size()), t(3, indices.size());
  for (size_t k = 0; k < indices.size(); ++k) {
    s.col(k) = source[indices[k]].cast<double>();
    t.col(k) = target[indices[k]].cast<double>();
  }
  return Eigen::umeyama(s, t, false);
}

namespace {

double thresholdOf(const RigidRansacParameters& p, const std::vector<double>& sigma, size_t i) {
  return sigma.empty() ? p.min_threshold : std::max(p.min_threshold, p.inlier_sigmas * sigma[i]);
}

/// Inliers of T and the sum of squared residuals of the inliers (the tie-breaker between equal counts).
void scoreTransform(const Eigen::Matrix4d& T, const std::vector<Eigen::Vector3f>& source,
                    const std::vector<Eigen::Vector3f>& target, const std::vector<double>& thresholds,
                    std::vector<int>& inliers, double& sse) {
  inliers.clear();
  sse = 0.0;
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  for (size_t i = 0; i < source.size(); ++i) {
    const double r2 = (R * source[i].cast<double>() + t - target[i].cast<double>()).squaredNorm();
    if (r2 < thresholds[i] * thresholds[i]) {
      inliers.push_back(static_cast<int>(i));
      sse += r2;
    }
  }
}

}  // namespace

void RigidRansac::compute(const std::vector<Eigen::Vector3f>& source, const std::vector<Eigen::Vector3f>& target,
                          const std::vector<double>& sigma, RigidRansacResult& result) const {
  result = RigidRansacResult{};
  const size_t n = source.size();
  const int min_inliers = std::max(3, parameters_.min_inliers);
  if (n < static_cast<size_t>(min_inliers) || target.size() != n) {
    result.status = std::to_string(n) + " correspondences, need at least " + std::to_string(min_inliers);
    return;
  }
  std::vector<double> thresholds(n);
  for (size_t i = 0; i < n; ++i) thresholds[i] = thresholdOf(parameters_, sigma, i);

  std::mt19937 rng(parameters_.seed);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(n) - 1);
  const double spread2 = parameters_.min_sample_spread * parameters_.min_sample_spread;
  std::vector<int> best_inliers, inliers;
  double best_sse = 0.0, sse = 0.0;
  long needed = parameters_.max_iterations;
  int it = 0;
  for (; it < needed && it < parameters_.max_iterations; ++it) {
    const int a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || b == c || a == c) continue;
    const Eigen::Vector3f &sa = source[a], &sb = source[b], &sc = source[c];
    if ((sa - sb).squaredNorm() < spread2 || (sb - sc).squaredNorm() < spread2 || (sa - sc).squaredNorm() < spread2)
      continue;
    if ((sb - sa).cross(sc - sa).norm() < 0.5 * spread2) continue;  // nearly collinear
    // A rigid motion keeps distances: a sample whose pairwise distances disagree holds an outlier.
    const auto consistent = [&](int i, int j) {
      const double ds = (source[i] - source[j]).norm(), dt = (target[i] - target[j]).norm();
      return std::abs(ds - dt) < thresholds[i] + thresholds[j];
    };
    if (!consistent(a, b) || !consistent(b, c) || !consistent(a, c)) continue;
    const Eigen::Matrix4d T = fitRigidTransform(source, target, {a, b, c});
    scoreTransform(T, source, target, thresholds, inliers, sse);
    if (inliers.size() > best_inliers.size() || (inliers.size() == best_inliers.size() && sse < best_sse)) {
      best_inliers.swap(inliers);
      best_sse = sse;
      result.transform = T;
      const double w = static_cast<double>(best_inliers.size()) / n;
      const double miss = 1.0 - w * w * w;
      if (miss <= 1e-12) {
        needed = it + 1;
      } else {
        needed = std::min<long>(parameters_.max_iterations,
                                static_cast<long>(std::ceil(std::log(1.0 - parameters_.confidence) / std::log(miss))));
      }
    }
  }
  result.iterations = it;
  if (best_inliers.size() < static_cast<size_t>(min_inliers)) {
    result.status = "RANSAC found " + std::to_string(best_inliers.size()) + " inliers of " + std::to_string(n) +
                    " correspondences, need " + std::to_string(min_inliers);
    result.inliers = best_inliers;
    return;
  }
  // Refit on all inliers until the inlier set stops changing: the minimal-sample fit carries the
  // noise of 3 points, the refit averages it over all inliers.
  for (int r = 0; r < parameters_.refit_iterations; ++r) {
    const Eigen::Matrix4d T = fitRigidTransform(source, target, best_inliers);
    scoreTransform(T, source, target, thresholds, inliers, sse);
    if (inliers.size() < best_inliers.size()) break;  // the refit lost support: keep the previous
    result.transform = T;
    const bool same = inliers == best_inliers;
    best_inliers.swap(inliers);
    best_sse = sse;
    if (same) break;
  }
  result.inliers = best_inliers;
  result.inlier_rmse = std::sqrt(best_sse / best_inliers.size());
  result.success = true;
  result.status = "ok";
}

}  // namespace kinect3d
