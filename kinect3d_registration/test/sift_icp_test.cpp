#include "kinect3d_registration/sift_icp.h"

#include <random>

#include <gtest/gtest.h>

#include "kinect3d_registration/incremental_registration.h"
#include "kinect3d_registration/rigid_ransac.h"
#include "kinect3d_registration/sift_matcher.h"
#include "synthetic_turntable.h"

using namespace kinect3d;
using kinect3d_test::Shape;
using kinect3d_test::TurntableScene;

namespace {

/// Two views 24 degrees apart: clouds, SIFT pairs cf (RANSAC inliers) and the ground truth view 1 -> view 0.
struct ViewPair {
  TurntableScene scene;
  ViewCloud::Ptr source = pcl::make_shared<ViewCloud>(), target = pcl::make_shared<ViewCloud>();
  std::vector<Eigen::Vector3f> pf, qf;
  std::vector<double> sf;  ///< Per-pair sigma (empty: equal weights).
  Eigen::Matrix4d truth;

  /// Target at turntable angle `start`, source 24 degrees further.
  explicit ViewPair(const TurntableScene& s, double start = 0.0)
      : scene(s), truth(s.pose(start).inverse() * s.pose(start + 24.0)) {
    const RGBDFrame a = kinect3d_test::renderTurntableView(scene, start, 0);
    const RGBDFrame b = kinect3d_test::renderTurntableView(scene, start + 24.0, 1);
    PartialCloudBuilder builder;
    builder.compute(b, *source);
    builder.compute(a, *target);
    SiftFeatureMatcher matcher;
    SiftFeatures fa, fb;
    matcher.extract(a, fa);
    matcher.extract(b, fb);
    FeatureMatches m;
    matcher.match(fb, fa, m);
    RigidRansacResult r;
    RigidRansac().compute(m.source, m.target, m.sigma, r);
    if (r.success) m.select(r.inliers);
    pf = m.source;
    qf = m.target;
  }
  /// The truth spun by `deg` about the turntable axis (the motion a cylinder cannot see); start 0 only.
  Eigen::Matrix4d spunTruth(double deg) const {
    Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
    S.topLeftCorner<3, 3>() = Eigen::AngleAxisd(deg * M_PI / 180.0, scene.axis()).toRotationMatrix();
    S.topRightCorner<3, 1>() = scene.centre() - S.topLeftCorner<3, 3>() * scene.centre();
    return S * truth;
  }
  SiftIcpResult run(SiftIcpParameters p, const Eigen::Matrix4d& initial, bool features = true) const {
    p.use_feature_term = features;
    SiftIcp icp(p);
    icp.setInputSource(source);
    icp.setInputTarget(target);
    icp.setFeaturePairs(pf, qf, sf);
    SiftIcpResult result;
    icp.compute(initial, result);
    return result;
  }
  void error(const Eigen::Matrix4d& T, double& deg, double& metres) const {
    kinect3d_test::poseError(T, truth, scene.centre(), deg, metres);
  }
};

SiftIcpParameters withMetric(IcpMetric metric) {
  SiftIcpParameters p;
  p.metric = metric;
  return p;
}

}  // namespace

class SiftIcpMetric : public ::testing::TestWithParam<IcpMetric> {};

TEST_P(SiftIcpMetric, SiftTermPullsSymmetricTexturedCylinderToTheRightRotation) {
  const ViewPair pair{TurntableScene{}};
  ASSERT_GE(pair.pf.size(), 20u);
  const Eigen::Matrix4d initial = pair.spunTruth(8.0);
  double plain_deg, plain_m, ours_deg, ours_m;
  const SiftIcpResult plain = pair.run(withMetric(GetParam()), initial, false);
  const SiftIcpResult ours = pair.run(withMetric(GetParam()), initial, true);
  pair.error(plain.transform, plain_deg, plain_m);
  pair.error(ours.transform, ours_deg, ours_m);
  // Plain ICP stays where it started along the symmetry; the SIFT term turns it back.
  EXPECT_GT(plain_deg, 4.0);
  EXPECT_LT(ours_deg, 0.5);
  EXPECT_LT(ours_m, 0.002);
  EXPECT_GT(ours.fitness, 0.8);
  EXPECT_GT(ours.feature_inliers, 0.8 * ours.feature_pairs);
}

TEST_P(SiftIcpMetric, ConvergesOnAnAsymmetricBoxWithoutFeatures) {
  TurntableScene scene;
  scene.shape = Shape::kBox;
  const ViewPair pair{scene, 30.0};  // both views see three faces (at 0 degrees only two)
  // 4 degrees about an oblique axis through the object centre, and 8 mm.
  Eigen::Matrix4d perturb = Eigen::Matrix4d::Identity();
  perturb.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(4.0 * M_PI / 180, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  perturb.topRightCorner<3, 1>() =
      scene.centre() - perturb.topLeftCorner<3, 3>() * scene.centre() + Eigen::Vector3d(0.006, -0.004, 0.004);
  const SiftIcpResult r = pair.run(withMetric(GetParam()), perturb * pair.truth, false);
  double deg, m;
  pair.error(r.transform, deg, m);
  EXPECT_LT(deg, 0.3);
  EXPECT_LT(m, 0.001);
  EXPECT_GT(r.fitness, 0.8);
  EXPECT_LT(r.rmse, 0.003);
}

INSTANTIATE_TEST_SUITE_P(Metrics, SiftIcpMetric, ::testing::Values(IcpMetric::kPointToPoint, IcpMetric::kPointToPlane));

TEST(SiftIcp, PlantedWrongSiftPairsAreRejectedAndDoNotMoveTheResult) {
  ViewPair pair{TurntableScene{}};
  const size_t good = pair.pf.size();
  ASSERT_GE(good, 20u);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> offset(-0.03f, 0.03f);
  for (size_t l = 0; l < 10; ++l) {
    pair.pf.push_back(pair.pf[l]);
    pair.qf.push_back(pair.qf[(l + 7) % good] + Eigen::Vector3f(offset(rng), offset(rng), 0.0f));
  }
  const SiftIcpResult r = pair.run(SiftIcpParameters{}, pair.spunTruth(5.0));
  double deg, m;
  pair.error(r.transform, deg, m);
  EXPECT_LT(deg, 0.5);
  ASSERT_EQ(r.feature_inlier.size(), good + 10);
  int planted_kept = 0, good_kept = 0;
  for (size_t l = 0; l < r.feature_inlier.size(); ++l) (l < good ? good_kept : planted_kept) += r.feature_inlier[l];
  EXPECT_LE(planted_kept, 1);
  EXPECT_GE(good_kept, 0.8 * good);
}

TEST(SiftIcp, NoisyPairsCountLessByTheirSigma) {
  // On a textured cylinder the SIFT pairs alone fix the turn. Every second pair's target is moved by
  // a 1 degree spin about the axis (0.7 mm at the surface: inside every gate) and given 5 times the
  // sigma of the others: weighted by 1 / sigma^2 it barely moves the result, unweighted it moves it
  // by half a degree.
  ViewPair pair{TurntableScene{}};
  ASSERT_GE(pair.pf.size(), 20u);
  const Eigen::Matrix3d spin = Eigen::AngleAxisd(M_PI / 180.0, pair.scene.axis()).toRotationMatrix();
  const Eigen::Vector3d c = pair.scene.centre();
  // The target view (turntable angle 0) is the frame of axis() and centre().
  for (size_t l = 0; l < pair.pf.size(); ++l) {
    const bool noisy = l % 2 == 1;
    pair.sf.push_back(noisy ? 0.005 : 0.001);
    if (noisy) pair.qf[l] = (spin * (pair.qf[l].cast<double>() - c) + c).cast<float>();
  }
  double weighted_deg, unweighted_deg, m;
  pair.error(pair.run(SiftIcpParameters{}, pair.truth).transform, weighted_deg, m);
  pair.sf.clear();
  pair.error(pair.run(SiftIcpParameters{}, pair.truth).transform, unweighted_deg, m);
  EXPECT_LT(weighted_deg, 0.25);
  EXPECT_GT(unweighted_deg, 0.35);
}

TEST(SiftIcp, FeatureSigmasMustMatchThePairsAndBePositive) {
  SiftIcp icp;
  const std::vector<Eigen::Vector3f> points(3, Eigen::Vector3f(0.f, 0.f, 0.8f));
  EXPECT_THROW(icp.setFeaturePairs(points, points, {0.001, 0.001}), std::invalid_argument);
  EXPECT_THROW(icp.setFeaturePairs(points, points, {0.001, 0.0, 0.001}), std::invalid_argument);
  EXPECT_NO_THROW(icp.setFeaturePairs(points, points, {0.001, 0.002, 0.001}));
  EXPECT_NO_THROW(icp.setFeaturePairs(points, points));
}

TEST(SiftIcp, DynamicWeightDecaysFromInitialToFloor) {
  SiftIcpParameters p;
  EXPECT_DOUBLE_EQ(SiftIcp::featureWeight(p, 1), p.initial_feature_weight);
  double previous = 1.0;
  for (int k = 1; k < 40; ++k) {
    const double w = SiftIcp::featureWeight(p, k);
    EXPECT_LE(w, previous);
    EXPECT_GE(w, p.min_feature_weight);
    previous = w;
  }
  EXPECT_NEAR(SiftIcp::featureWeight(p, 40), p.min_feature_weight, 1e-3);
  const ViewPair pair{TurntableScene{}};
  const SiftIcpResult r = pair.run(p, pair.spunTruth(3.0));
  ASSERT_FALSE(r.weights.empty());
  EXPECT_DOUBLE_EQ(r.weights.front(), p.initial_feature_weight);
  const SiftIcpResult plain = pair.run(p, pair.spunTruth(3.0), false);
  for (double w : plain.weights) EXPECT_EQ(w, 0.0);
}

TEST(SiftIcp, ConstraintFlagsAPlainCylinderButNotATexturedOneOrABox) {
  TurntableScene plain_scene;
  plain_scene.textured = false;
  const ViewPair cylinder{plain_scene};
  TurntableScene textured;
  const ViewPair textured_cylinder{textured};
  TurntableScene box_scene;
  box_scene.shape = Shape::kBox;
  const ViewPair box{box_scene, 30.0};
  const SiftIcpParameters p;
  const double cylinder_ratio = cylinder.run(p, cylinder.truth, false).constraint_ratio;
  const double textured_ratio = textured_cylinder.run(p, textured_cylinder.truth, true).constraint_ratio;
  const double box_ratio = box.run(p, box.truth, false).constraint_ratio;
  const double threshold = IncrementalRegistrationParameters().min_constraint_ratio;
  EXPECT_LT(cylinder_ratio, 0.1 * threshold);
  EXPECT_GT(textured_ratio, threshold);
  EXPECT_GT(box_ratio, threshold);
  std::cout << "constraint ratios: plain cylinder " << cylinder_ratio << ", textured cylinder with SIFT "
            << textured_ratio << ", box " << box_ratio << "\n";
}
