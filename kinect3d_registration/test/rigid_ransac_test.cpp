#include "kinect3d_registration/rigid_ransac.h"

#include <random>

#include <gtest/gtest.h>

using namespace kinect3d;

namespace {

Eigen::Matrix4d knownTransform() {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(0.05, -0.02, 0.1);
  return T;
}

/// n correspondences in a 15 cm cube at 0.8 m, the first (1 - outlier_fraction) n related by T with
/// 1 mm noise, the rest with random targets.
void makeCorrespondences(int n, double outlier_fraction, const Eigen::Matrix4d& T, std::vector<Eigen::Vector3f>& s,
                         std::vector<Eigen::Vector3f>& t, int& inliers) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> box(-0.075f, 0.075f);
  std::normal_distribution<float> noise(0.0f, 0.001f);
  inliers = static_cast<int>(n * (1.0 - outlier_fraction));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f p(box(rng), box(rng), 0.8f + box(rng));
    s.push_back(p);
    if (i < inliers) {
      const Eigen::Vector3f q = (T.topLeftCorner<3, 3>() * p.cast<double>() + T.topRightCorner<3, 1>()).cast<float>();
      t.push_back(q + Eigen::Vector3f(noise(rng), noise(rng), noise(rng)));
    } else {
      t.push_back(Eigen::Vector3f(box(rng), box(rng), 0.8f + box(rng)) * 1.5f);
    }
  }
}

}  // namespace

TEST(RigidRansac, RecoversKnownTransformWithHalfOutliers) {
  const Eigen::Matrix4d T = knownTransform();
  std::vector<Eigen::Vector3f> s, t;
  int inliers = 0;
  makeCorrespondences(200, 0.5, T, s, t, inliers);
  RigidRansacParameters p;
  p.min_threshold = 0.004;
  RigidRansacResult r;
  RigidRansac(p).compute(s, t, {}, r);
  ASSERT_TRUE(r.success) << r.status;
  const Eigen::Matrix4d E = T.inverse() * r.transform;
  EXPECT_LT(Eigen::AngleAxisd(Eigen::Matrix3d(E.topLeftCorner<3, 3>())).angle() * 180 / M_PI, 0.3);
  EXPECT_LT(((r.transform - T) * Eigen::Vector4d(0, 0, 0.8, 1)).norm(), 0.001);
  int true_inliers = 0, false_inliers = 0;
  for (int i : r.inliers) (i < inliers ? true_inliers : false_inliers)++;
  EXPECT_EQ(false_inliers, 0);
  EXPECT_GE(true_inliers, 0.95 * inliers);
  EXPECT_LT(r.inlier_rmse, 0.003);
}

TEST(RigidRansac, PerPairSigmasSetTheThreshold) {
  const Eigen::Matrix4d T = knownTransform();
  std::vector<Eigen::Vector3f> s, t;
  int inliers = 0;
  makeCorrespondences(100, 0.0, T, s, t, inliers);
  // Pair 0 displaced by 2 cm: an inlier with sigma 1 cm (threshold 3 cm), an outlier with 1 mm.
  t[0] += Eigen::Vector3f(0.02f, 0, 0);
  std::vector<double> sigma(100, 0.001);
  RigidRansacParameters p;
  p.min_threshold = 0.001;
  RigidRansacResult tight, loose;
  RigidRansac(p).compute(s, t, sigma, tight);
  sigma[0] = 0.01;
  RigidRansac(p).compute(s, t, sigma, loose);
  ASSERT_TRUE(tight.success && loose.success);
  EXPECT_EQ(std::count(tight.inliers.begin(), tight.inliers.end(), 0), 0);
  EXPECT_EQ(std::count(loose.inliers.begin(), loose.inliers.end(), 0), 1);
}

TEST(RigidRansac, FailsWithoutEnoughConsistentPairs) {
  std::vector<Eigen::Vector3f> s, t;
  int inliers = 0;
  makeCorrespondences(100, 1.0, knownTransform(), s, t, inliers);  // all random
  RigidRansacResult r;
  RigidRansac().compute(s, t, {}, r);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.status.find("inliers"), std::string::npos);
  std::vector<Eigen::Vector3f> few(s.begin(), s.begin() + 4), few_t(t.begin(), t.begin() + 4);
  RigidRansac().compute(few, few_t, {}, r);
  EXPECT_FALSE(r.success);
}

TEST(RigidRansac, UmeyamaFitIsExactOnNoiseFreePoints) {
  const Eigen::Matrix4d T = knownTransform();
  std::vector<Eigen::Vector3f> s, t;
  for (int i = 0; i < 5; ++i) {
    s.emplace_back(0.1f * i, 0.05f * (i % 2), 0.8f + 0.03f * (i % 3));
    t.push_back((T.topLeftCorner<3, 3>() * s.back().cast<double>() + T.topRightCorner<3, 1>()).cast<float>());
  }
  EXPECT_LT((fitRigidTransform(s, t, {0, 1, 2, 3, 4}) - T).norm(), 1e-5);
}
