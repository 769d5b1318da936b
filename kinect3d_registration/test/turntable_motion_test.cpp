#include "kinect3d_registration/turntable_motion.h"

#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

using namespace kinect3d;

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix4d perturb(const Eigen::Matrix4d& pose, std::mt19937& rng, double sigma_deg, double sigma_m) {
  std::normal_distribution<double> r(0.0, sigma_deg * kDeg), t(0.0, sigma_m);
  const Eigen::Vector3d w(r(rng), r(rng), r(rng));
  Eigen::Matrix4d d = Eigen::Matrix4d::Identity();
  d.topLeftCorner<3, 3>() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  d.topRightCorner<3, 1>() = Eigen::Vector3d(t(rng), t(rng), t(rng));
  return d * pose;
}

}  // namespace

TEST(TurntableMotion, RecoversTheAxisFromNoisyPoses) {
  TurntableAxis truth;
  truth.direction = Eigen::Vector3d(0.05, -0.93, -0.36).normalized();
  truth.point = Eigen::Vector3d(0.01, 0.05, 0.72);
  const Eigen::Vector3d centre(0.0, 0.0, 0.7);
  std::mt19937 rng(7);
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 30; ++i) poses.push_back(perturb(turntablePose(truth, i * 12.0 * kDeg), rng, 0.2, 0.0005));
  TurntableFit fit;
  TurntableFitter().compute(poses, centre, fit);
  ASSERT_TRUE(fit.valid) << fit.reason;
  EXPECT_TRUE(fit.is_turntable) << fit.reason;
  EXPECT_LT(std::acos(std::min(1.0, fit.axis.direction.dot(truth.direction))) / kDeg, 0.3);
  // The fitted line passes within a millimetre of the true axis at the object.
  const Eigen::Vector3d d = fit.axis.point - truth.point;
  EXPECT_LT((d - d.dot(truth.direction) * truth.direction).norm(), 0.001);
  for (int i = 0; i < 30; ++i) EXPECT_NEAR(fit.angles[i], i * 12.0 * kDeg, 0.5 * kDeg) << "view " << i;
  EXPECT_LT(fit.rotation_rms_deg, 0.5);
}

TEST(TurntableMotion, RefusesAHandHeldTrajectory) {
  // A camera carried round the object: it rises and falls, moves in and out and turns about changing axes.
  const Eigen::Vector3d centre(0.0, 0.0, 0.7);
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 20; ++i) {
    const double a = i * 15.0 * kDeg;
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3 * std::sin(3 * a), -1.0, 0.2 * std::cos(2 * a)).normalized();
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    pose.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, axis).toRotationMatrix();
    const Eigen::Vector3d wander(0.05 * std::sin(2 * a), 0.08 * std::sin(a), 0.06 * std::cos(3 * a));
    pose.topRightCorner<3, 1>() = centre - pose.topLeftCorner<3, 3>() * centre + wander;
    poses.push_back(pose);
  }
  TurntableFit fit;
  TurntableFitter().compute(poses, centre, fit);
  ASSERT_TRUE(fit.valid) << fit.reason;
  EXPECT_FALSE(fit.is_turntable) << fit.reason;
  EXPECT_NE(fit.reason.find("not a turntable"), std::string::npos);
}

namespace {

/// A turntable scan's pairwise poses: each step the true turn times a small error, chained; step
/// `wrong` (if >= 0) is off by `wrong_deg` about an axis across the turntable's.
std::vector<Eigen::Matrix4d> chainedTurntable(const TurntableAxis& truth, int views, double step_deg, int wrong,
                                              double wrong_deg, std::mt19937& rng, double noise_deg = 0.15) {
  std::vector<Eigen::Matrix4d> poses{Eigen::Matrix4d::Identity()};
  const Eigen::Vector3d across = truth.direction.unitOrthogonal();
  for (int k = 0; k + 1 < views; ++k) {
    // Registration errs about the object (here the axis point), not about the camera.
    Eigen::Matrix4d at_object = Eigen::Matrix4d::Identity(), back = Eigen::Matrix4d::Identity();
    at_object.topRightCorner<3, 1>() = truth.point;
    back.topRightCorner<3, 1>() = -truth.point;
    Eigen::Matrix4d z =
        at_object * perturb(back * turntablePose(truth, step_deg * kDeg) * at_object, rng, noise_deg, 0.0002) * back;
    if (k == wrong) {
      Eigen::Matrix4d e = Eigen::Matrix4d::Identity();
      e.topLeftCorner<3, 3>() = Eigen::AngleAxisd(wrong_deg * kDeg, across).toRotationMatrix();
      // about a line through the object (the axis point), as ICP errs
      e.topRightCorner<3, 1>() = truth.point - e.topLeftCorner<3, 3>() * truth.point;
      z = z * e;
    }
    poses.push_back(poses.back() * z);
  }
  return poses;
}

}  // namespace

TEST(TurntableMotion, OneWrongStepDoesNotHideATurntable) {
  // 15 views, step 4 off by 4.5 degrees across the axis: every pose after it is tilted, so the poses
  // miss one axis by ~3 degrees RMS, but 13 of the 14 steps turn about it (Eq. T4).
  TurntableAxis truth;
  truth.direction = Eigen::Vector3d(0.05, -0.93, -0.36).normalized();
  truth.point = Eigen::Vector3d(0.01, 0.05, 0.72);
  const Eigen::Vector3d centre(0.0, 0.0, 0.7);
  std::mt19937 rng(3);
  const std::vector<Eigen::Matrix4d> poses = chainedTurntable(truth, 15, 24.0, 4, 4.5, rng);
  TurntableFit fit;
  TurntableFitter().compute(poses, centre, fit);
  ASSERT_TRUE(fit.valid) << fit.reason;
  EXPECT_GT(fit.rotation_rms_deg, 1.5) << fit.reason;  // the poses alone would be refused
  EXPECT_TRUE(fit.is_turntable) << fit.reason;
  EXPECT_EQ(fit.steps, 14);
  EXPECT_EQ(fit.inlier_steps, 13) << fit.reason;
  EXPECT_NE(fit.reason.find("1 wrong step"), std::string::npos) << fit.reason;
  // The axis is the steps' (view 0's frame: the truth's), not the tilted poses' compromise.
  EXPECT_LT(std::acos(std::min(1.0, fit.axis.direction.dot(truth.direction))) / kDeg, 0.5) << fit.reason;
  const Eigen::Vector3d d = fit.axis.point - truth.point;
  EXPECT_LT((d - d.dot(truth.direction) * truth.direction).norm(), 0.002);
  // Too many wrong steps: refused.
  TurntableFitParameters strict;
  strict.min_step_inlier_fraction = 1.0;
  TurntableFitter(strict).compute(poses, centre, fit);
  EXPECT_FALSE(fit.is_turntable) << fit.reason;
}

TEST(TurntableMotion, RefusesASteadyHandHeldTrajectoryStepByStep) {
  // 60 views carried steadily round the object: every step is within a turn's noise (the camera rises by
  // 0.5 mm and tips by 0.04 degrees per step), so the steps are inliers, but the same way every time: over
  // the scan 3 cm and 2.4 degrees, far more than the steps' noise adds up to (Eq. T4's re-chained poses).
  const Eigen::Vector3d centre(0.0, 0.0, 0.7);
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 60; ++i) {
    const double a = i * 6.0 * kDeg;
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    pose.topLeftCorner<3, 3>() =
        (Eigen::AngleAxisd(i * 0.04 * kDeg, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(a, -Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
    pose.topRightCorner<3, 1>() = centre - pose.topLeftCorner<3, 3>() * centre + Eigen::Vector3d(0, 0.0005 * i, 0);
    poses.push_back(pose);
  }
  TurntableFit fit;
  TurntableFitter().compute(poses, centre, fit);
  ASSERT_TRUE(fit.valid) << fit.reason;
  EXPECT_FALSE(fit.is_turntable) << fit.reason;
  EXPECT_EQ(fit.steps, 59) << fit.reason;
  EXPECT_GT(fit.inlier_steps, 0.6 * fit.steps) << fit.reason;  // each step alone passes
  EXPECT_LE(fit.step_rotation_rms_deg, 0.75) << fit.reason;
  EXPECT_LE(fit.step_translation_rms, 0.0015) << fit.reason;
  EXPECT_NE(fit.reason.find("not a turntable"), std::string::npos);
  // The turntable of the test above with noisier steps (0.4 degrees, as a plain surface's edges) still is
  // one.
  TurntableAxis truth;
  truth.direction = Eigen::Vector3d(0.05, -0.93, -0.36).normalized();
  truth.point = Eigen::Vector3d(0.01, 0.05, 0.72);
  std::mt19937 rng(5);
  const std::vector<Eigen::Matrix4d> noisy = chainedTurntable(truth, 15, 24.0, 4, 4.5, rng, 0.4);
  TurntableFitter().compute(noisy, centre, fit);
  EXPECT_TRUE(fit.is_turntable) << fit.reason;
}

TEST(TurntableMotion, NeedsEnoughTurnForAnAxis) {
  std::vector<Eigen::Matrix4d> poses;
  TurntableAxis axis;
  axis.point = Eigen::Vector3d(0, 0, 0.7);
  for (int i = 0; i < 4; ++i) poses.push_back(turntablePose(axis, i * 1.0 * kDeg));
  TurntableFit fit;
  TurntableFitter().compute(poses, axis.point, fit);
  EXPECT_FALSE(fit.valid);
  EXPECT_NE(fit.reason.find("turn by"), std::string::npos) << fit.reason;
}

TEST(TurntableMotion, TwistAngleIsTheTurnAboutTheAxis) {
  TurntableAxis axis;
  axis.direction = Eigen::Vector3d(0.0, 1.0, 0.2).normalized();
  axis.point = Eigen::Vector3d(0.1, 0.0, 0.8);
  EXPECT_NEAR(twistAngle(turntablePose(axis, 0.7), axis.direction), 0.7, 1e-9);
  EXPECT_NEAR(twistAngle(turntablePose(axis, -2.0), axis.direction), -2.0, 1e-9);
  // The pose maps points of the axis to themselves.
  const Eigen::Vector3d q = axis.point + 0.3 * axis.direction;
  EXPECT_LT(((turntablePose(axis, 1.1) * q.homogeneous()).head<3>() - q).norm(), 1e-12);
}

TEST(TurntableMotion, SymmetryAxisOfACylinderAndNoneForABox) {
  // A cylinder of radius 4 cm about a tilted axis, seen half round; then a box corner.
  TurntableAxis truth;
  truth.direction = Eigen::Vector3d(0.1, -1.0, -0.2).normalized();
  truth.point = Eigen::Vector3d(0.0, 0.0, 0.7);
  const Eigen::Vector3d u = truth.direction.unitOrthogonal(), v = truth.direction.cross(u);
  ViewCloud cylinder;
  for (int h = 0; h < 40; ++h) {
    for (int k = 0; k < 60; ++k) {
      const double a = M_PI * k / 59.0, z = -0.05 + 0.1 * h / 39.0;
      const Eigen::Vector3d radial = std::cos(a) * u + std::sin(a) * v;
      ViewPoint p;
      p.getVector3fMap() = (truth.point + z * truth.direction + 0.04 * radial).cast<float>();
      p.getNormalVector3fMap() = radial.cast<float>();
      cylinder.push_back(p);
    }
  }
  TurntableAxis axis;
  double ratio = 1.0;
  ASSERT_TRUE(symmetryAxis(cylinder, axis, 0.02, &ratio)) << "ratio " << ratio;
  EXPECT_GT(std::abs(axis.direction.dot(truth.direction)), std::cos(0.5 * kDeg));
  const Eigen::Vector3d d = axis.point - truth.point;
  EXPECT_LT((d - d.dot(truth.direction) * truth.direction).norm(), 1e-4);

  ViewCloud box;
  for (int face = 0; face < 3; ++face) {
    for (int a = 0; a < 30; ++a) {
      for (int b = 0; b < 30; ++b) {
        Eigen::Vector3d x(a * 0.002, b * 0.002, 0.0), n(0, 0, 1);
        if (face == 1) x = Eigen::Vector3d(0.0, a * 0.002, b * 0.002), n = Eigen::Vector3d(1, 0, 0);
        if (face == 2) x = Eigen::Vector3d(a * 0.002, 0.0, b * 0.002), n = Eigen::Vector3d(0, 1, 0);
        ViewPoint p;
        p.getVector3fMap() = x.cast<float>();
        p.getNormalVector3fMap() = n.cast<float>();
        box.push_back(p);
      }
    }
  }
  EXPECT_FALSE(symmetryAxis(box, axis, 0.02, &ratio)) << "ratio " << ratio;
  // One face alone (a plain box seen front on) spins about its normal but slides too: no axis.
  ViewCloud face;
  for (int k = 0; k < 900; ++k) face.push_back(box[k]);
  EXPECT_FALSE(symmetryAxis(face, axis, 0.1, &ratio)) << "ratio " << ratio;
}
