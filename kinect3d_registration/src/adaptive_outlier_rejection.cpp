#include "kinect3d_registration/adaptive_outlier_rejection.h"

#include <algorithm>
#include <cmath>

namespace kinect3d {

namespace {

double medianInPlace(std::vector<double>& v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + mid));
  return m;
}

}  // namespace

void robustStatistics(const std::vector<double>& values, double& median, double& sigma) {
  median = sigma = 0.0;
  if (values.empty()) return;
  std::vector<double> v(values);
  median = medianInPlace(v);
  for (double& x : v) x = std::abs(x - median);
  sigma = 1.4826 * medianInPlace(v);
}

void AdaptiveOutlierRejection::compute(const std::vector<double>& structural_distances,
                                       const std::vector<double>& feature_distances, std::vector<char>& keep_structural,
                                       std::vector<char>& keep_feature, RejectionGates& gates) const {
  const auto& p = parameters_;
  gates = RejectionGates{};
  const bool structural_stats = static_cast<int>(structural_distances.size()) >= p.min_statistics;
  const bool feature_stats = static_cast<int>(feature_distances.size()) >= p.min_statistics;
  if (structural_stats) robustStatistics(structural_distances, gates.structural_median, gates.structural_sigma);
  if (feature_stats) robustStatistics(feature_distances, gates.feature_median, gates.feature_sigma);

  // Eq. R1
  double tau_s = structural_stats ? gates.structural_median + p.kappa * gates.structural_sigma : p.max_distance;
  if (feature_stats) tau_s = std::max(tau_s, gates.feature_median);
  gates.structural = std::clamp(tau_s, p.min_distance, p.max_distance);
  // Eq. R2
  double tau_f = feature_stats ? gates.feature_median + p.kappa * gates.feature_sigma : p.max_feature_distance;
  tau_f = std::max(tau_f, gates.structural);
  gates.feature = std::clamp(tau_f, p.min_distance, p.max_feature_distance);

  keep_structural.resize(structural_distances.size());
  for (size_t i = 0; i < structural_distances.size(); ++i)
    keep_structural[i] = structural_distances[i] <= gates.structural;
  keep_feature.resize(feature_distances.size());
  for (size_t l = 0; l < feature_distances.size(); ++l) keep_feature[l] = feature_distances[l] <= gates.feature;
}

}  // namespace kinect3d
