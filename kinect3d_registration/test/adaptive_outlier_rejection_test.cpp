#include "kinect3d_registration/adaptive_outlier_rejection.h"

#include <random>

#include <gtest/gtest.h>

using namespace kinect3d;

TEST(AdaptiveOutlierRejection, RemovesPlantedStructuralOutliers) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.001);
  std::uniform_real_distribution<double> far(0.006, 0.02);
  std::vector<double> d;
  for (int i = 0; i < 1000; ++i) d.push_back(std::abs(noise(rng)));
  for (int i = 0; i < 150; ++i) d.push_back(far(rng));  // planted
  std::vector<char> keep_s, keep_f;
  RejectionGates g;
  AdaptiveOutlierRejection().compute(d, {}, keep_s, keep_f, g);
  int kept_true = 0, kept_planted = 0;
  for (size_t i = 0; i < d.size(); ++i) (i < 1000 ? kept_true : kept_planted) += keep_s[i];
  EXPECT_GE(kept_true, 980);
  EXPECT_EQ(kept_planted, 0);
  EXPECT_LT(g.structural, 0.006);
}

TEST(AdaptiveOutlierRejection, RemovesMismatchedSiftPairsButKeepsConsistentlyDisplacedOnes) {
  // All true SIFT pairs 8 mm off (alignment still wrong along a symmetric direction), 5 mismatches.
  std::mt19937 rng(6);
  std::normal_distribution<double> spread(0.008, 0.0005);
  std::vector<double> e;
  for (int l = 0; l < 40; ++l) e.push_back(spread(rng));
  for (double x : {0.022, 0.025, 0.027, 0.029, 0.05}) e.push_back(x);
  std::vector<double> d;  // the surface matches itself: tiny structural distances
  std::normal_distribution<double> noise(0.0, 0.0005);
  for (int i = 0; i < 500; ++i) d.push_back(std::abs(noise(rng)));
  std::vector<char> keep_s, keep_f;
  RejectionGates g;
  AdaptiveOutlierRejection().compute(d, e, keep_s, keep_f, g);
  for (int l = 0; l < 40; ++l) EXPECT_TRUE(keep_f[l]) << l;
  for (int l = 40; l < 45; ++l) EXPECT_FALSE(keep_f[l]) << l;
  // Eq. R1: the structural gate does not collapse below the SIFT pairs' median misalignment.
  EXPECT_GE(g.structural, g.feature_median);
  EXPECT_GT(g.structural, g.structural_median + 3 * g.structural_sigma);
}

TEST(AdaptiveOutlierRejection, SiftGateNeverTighterThanStructuralGate) {
  // Converged: SIFT pairs at noise level with a tight spread would give a gate cutting their tail.
  std::vector<double> e(30, 0.0012);
  e[0] = 0.0026;  // a true pair in the tail
  std::vector<double> d;
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0.0, 0.0012);
  for (int i = 0; i < 800; ++i) d.push_back(std::abs(noise(rng)));
  std::vector<char> keep_s, keep_f;
  RejectionGates g;
  AdaptiveOutlierRejection().compute(d, e, keep_s, keep_f, g);
  EXPECT_GE(g.feature, g.structural);
  EXPECT_TRUE(keep_f[0]);
}

TEST(AdaptiveOutlierRejection, GatesStayWithinFloorAndCap) {
  OutlierRejectionParameters p;
  std::vector<double> zeros(100, 0.0), huge(100, 1.0);
  std::vector<char> ks, kf;
  RejectionGates g;
  AdaptiveOutlierRejection(p).compute(zeros, zeros, ks, kf, g);
  EXPECT_DOUBLE_EQ(g.structural, p.min_distance);
  AdaptiveOutlierRejection(p).compute(huge, huge, ks, kf, g);
  EXPECT_DOUBLE_EQ(g.structural, p.max_distance);
  EXPECT_DOUBLE_EQ(g.feature, p.max_feature_distance);
  EXPECT_EQ(std::count(ks.begin(), ks.end(), 1), 0);
}

TEST(AdaptiveOutlierRejection, RobustStatisticsIgnoreOutliers) {
  std::vector<double> v = {1, 2, 3, 4, 5, 1000};
  double m, s;
  robustStatistics(v, m, s);
  EXPECT_DOUBLE_EQ(m, 3.5);
  EXPECT_NEAR(s, 1.4826 * 1.5, 1e-9);
}
