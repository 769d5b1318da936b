#pragma once
// Adaptive outlier rejection of the fine registration (thesis 3.2.2.2, last sentences): the
// nearest-neighbour (structural) pairs and the SIFT pairs are gated with thresholds that follow
// both their own statistics and each other's. The thesis cites its reference [12] without the
// formulas; these are ours.
//
// Per ICP iteration, with the current transform T:
//   structural distances d_i = ||T p_i - q_i*||       (nearest-neighbour pairs, Eq. 3.1)
//   feature distances    e_l = ||T pf_l - qf_l||      (SIFT pairs cf)
//   robust statistics    m_s = med(d),  s_s = 1.4826 med|d - m_s|   (MAD, consistent with a Gaussian)
//                        m_f = med(e),  s_f = 1.4826 med|e - m_f|
// Eq. R1: tau_s = clamp(max(m_s + kappa s_s, m_f), tau_min, tau_max)
// Eq. R2: tau_f = clamp(max(m_f + kappa s_f, tau_s), tau_min, tau_f_max)
//   keep pair i when d_i <= tau_s, keep SIFT pair l when e_l <= tau_f.
//
// Why R1 uses m_f: on a surface that matches itself along some motion (a cylinder spun about its
// axis), nearest-neighbour distances are small even while the alignment is still wrong, so a gate
// from their statistics alone would shrink to the noise and freeze the wrong pose. The SIFT pairs
// measure the remaining misalignment; the structural gate never falls below their median.
// Why R2 uses tau_s: SIFT pairs are judged against each other (a mismatched pair stands out from
// the common residual by more than kappa s_f), but never more strictly than the surface itself is
// aligned: once converged, all e_l are at noise level and a gate from ~50 values would otherwise
// cut true pairs in the tail.
// With fewer than `min_statistics` values a statistic is not trusted and its gate is the cap.
#include <vector>

namespace kinect3d {

struct OutlierRejectionParameters {
  /// Gate width in robust standard deviations (kappa); 3 keeps 99.7% of a Gaussian.
  double kappa = 3.0;
  /// tau_min: never reject closer than this (about 2 sigma of Kinect v1 noise at 0.8 m), metres.
  double min_distance = 0.003;
  /// tau_max: structural pairs farther than this are never used (the coarse step is better than it).
  double max_distance = 0.02;
  /// tau_f_max: SIFT pairs farther than this are never used.
  double max_feature_distance = 0.03;
  /// Fewest values for which median and MAD are computed.
  int min_statistics = 5;
};

struct RejectionGates {
  double structural = 0.0;  ///< tau_s, metres
  double feature = 0.0;     ///< tau_f, metres
  double structural_median = 0.0, structural_sigma = 0.0;
  double feature_median = 0.0, feature_sigma = 0.0;
};

class AdaptiveOutlierRejection {
 public:
  AdaptiveOutlierRejection() = default;
  explicit AdaptiveOutlierRejection(const OutlierRejectionParameters& parameters) : parameters_(parameters) {}
  const OutlierRejectionParameters& parameters() const { return parameters_; }

  /// Gates of Eqs. R1-R2 and the keep flags (1 = inlier) of both sets; either set may be empty.
  void compute(const std::vector<double>& structural_distances, const std::vector<double>& feature_distances,
               std::vector<char>& keep_structural, std::vector<char>& keep_feature, RejectionGates& gates) const;

 private:
  OutlierRejectionParameters parameters_;
};

/// Median and MAD-based sigma (1.4826 MAD) of `values` (copied, order kept).
void robustStatistics(const std::vector<double>& values, double& median, double& sigma);

}  // namespace kinect3d
