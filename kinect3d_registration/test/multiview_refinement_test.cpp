#include "kinect3d_registration/multiview_refinement.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "kinect3d_registration/turntable_motion.h"
#include "synthetic_turntable.h"

using namespace kinect3d;

namespace {

constexpr int kViews = 12;
constexpr double kStepDeg = 360.0 / kViews;

struct Scan {
  kinect3d_test::TurntableScene scene;
  std::vector<ViewCloud::ConstPtr> clouds;
  std::vector<Eigen::Matrix4d> truth;
  std::vector<MultiViewPair> pairs;  ///< each view against the next and the one after (round the turn)
};

/// A 12-view turntable scan of the synthetic box (geometry only: no SIFT pairs), with exact poses. Without
/// noise: the pairs' own optima are then the truth to a few hundredths of a degree (the voxel grid's
/// discretisation; SiftIcp lands as far off), so what the refinement leaves is its own error. With the
/// simulated Kinect v1 noise the box's pairs have optima 0.15-0.3 deg and millimetres off the truth (the
/// quantised faces slide), which would test the data, not the refinement.
const Scan& boxScan(bool noise) {
  static Scan scans[2];
  Scan& scan = scans[noise ? 1 : 0];
  if (!scan.clouds.empty()) return scan;
  scan.scene.shape = kinect3d_test::Shape::kBox;
  scan.scene.noise = noise;
  scan.clouds = kinect3d_test::turntableClouds(scan.scene, kViews);
  for (int i = 0; i < kViews; ++i) scan.truth.push_back(scan.scene.pose(i * kStepDeg));
  for (int i = 0; i < kViews; ++i)
    for (int gap : {1, 2}) {
      MultiViewPair pair;
      pair.source = (i + gap) % kViews;
      pair.target = i;
      scan.pairs.push_back(pair);
    }
  return scan;
}

/// The truth with the errors a chain of biased edges leaves: the turn off by a smooth pattern about the
/// axis (zero at view 0, which holds the gauge) and, with tilt_deg, about a horizontal axis too.
std::vector<Eigen::Matrix4d> biasedPoses(const Scan& scan, double turn_deg, double tilt_deg) {
  const Eigen::Vector3d centre = scan.scene.centre();
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < kViews; ++i) {
    const double phase = 2.0 * M_PI * i / kViews;
    const Eigen::Isometry3d error =
        Eigen::Translation3d(centre) * Eigen::AngleAxisd(turn_deg * std::sin(phase) * M_PI / 180.0, scan.scene.axis()) *
        Eigen::AngleAxisd(tilt_deg * std::sin(0.5 * phase) * M_PI / 180.0, Eigen::Vector3d::UnitX()) *
        Eigen::Translation3d(-centre);
    poses.push_back(error.matrix() * scan.truth[i]);
  }
  return poses;
}

double worstError(const Scan& scan, const std::vector<Eigen::Matrix4d>& poses) {
  double worst = 0.0;
  for (int i = 0; i < kViews; ++i) {
    double deg, m;
    kinect3d_test::poseError(poses[i], scan.truth[i], scan.scene.centre(), deg, m);
    worst = std::max(worst, deg);
  }
  return worst;
}

PoseGraphTurntable turntableOf(const Scan& scan, const std::vector<Eigen::Matrix4d>& poses) {
  TurntableFit fit;
  TurntableFitter().compute(poses, scan.scene.centre(), fit);
  PoseGraphTurntable turntable;
  turntable.enabled = fit.valid;
  turntable.axis = fit.axis;
  turntable.angles = fit.angles;
  turntable.centre = scan.scene.centre();
  return turntable;
}

}  // namespace

TEST(MultiViewRefinement, InjectedEdgeBiasesAreRefinedTowardsTheTruth) {
  const Scan& scan = boxScan(false);
  std::vector<Eigen::Matrix4d> poses = biasedPoses(scan, 0.8, 0.4);
  const double before = worstError(scan, poses);
  ASSERT_GT(before, 0.7);
  MultiViewRefinement refinement;
  refinement.setInputViews(scan.clouds);
  refinement.setPairs(scan.pairs);
  MultiViewRefinementResult result;
  refinement.compute(poses, std::vector<char>(kViews, 1), 0, nullptr, result);
  ASSERT_TRUE(result.refined) << result.status;
  EXPECT_EQ(result.pairs_used, 2 * kViews) << result.status;
  const double after = worstError(scan, poses);
  EXPECT_LT(after, 0.1 * before) << result.status;
  EXPECT_LT(after, 0.08) << result.status;
  // View 0 holds the gauge.
  EXPECT_TRUE(poses[0].isApprox(scan.truth[0], 1e-12));
}

TEST(MultiViewRefinement, PerfectDataAtTheTruePosesIsLeftUnchanged) {
  const Scan& scan = boxScan(false);
  std::vector<Eigen::Matrix4d> poses = scan.truth;
  MultiViewRefinement refinement;
  refinement.setInputViews(scan.clouds);
  refinement.setPairs(scan.pairs);
  MultiViewRefinementResult result;
  refinement.compute(poses, std::vector<char>(kViews, 1), 0, nullptr, result);
  EXPECT_TRUE(result.refined) << result.status;
  // Within the data's discretisation (one pairwise SiftIcp from the truth lands 0.03 deg off).
  EXPECT_LT(result.max_change_deg, 0.06) << result.status;
  EXPECT_LT(worstError(scan, poses), 0.06) << result.status;
}

TEST(MultiViewRefinement, TurntableModeKeepsThePosesOnOneAxis) {
  const Scan& scan = boxScan(false);
  // The turn off about the axis and the views tilted off it: the axis fitted to them is off too.
  std::vector<Eigen::Matrix4d> poses = biasedPoses(scan, 0.8, 0.4);
  const double before = worstError(scan, poses);
  PoseGraphTurntable turntable = turntableOf(scan, poses);
  ASSERT_TRUE(turntable.enabled);
  MultiViewRefinement refinement;
  refinement.setInputViews(scan.clouds);
  refinement.setPairs(scan.pairs);
  MultiViewRefinementResult result;
  refinement.compute(poses, std::vector<char>(kViews, 1), 0, &turntable, result);
  ASSERT_TRUE(result.refined) << result.status;
  EXPECT_LT(worstError(scan, poses), 0.1 * before) << result.status;
  // Every pose within the prior's hundredths of a degree of one rotation about the refined axis.
  for (int i = 0; i < kViews; ++i) {
    const Eigen::Matrix4d off = turntablePose(turntable.axis, turntable.angles[i]).inverse() * poses[i];
    EXPECT_LT(Eigen::AngleAxisd(Eigen::Matrix3d(off.topLeftCorner<3, 3>())).angle() * 180.0 / M_PI, 0.1)
        << "view " << i;
  }
  const double axis_error =
      std::acos(std::min(1.0, std::abs(turntable.axis.direction.dot(scan.scene.axis())))) * 180.0 / M_PI;
  EXPECT_LT(axis_error, 0.2);
}

TEST(MultiViewRefinement, APairsFreeMotionStaysFree) {
  // One pair whose surface is said to leave the turn about the axis free: the refinement must not turn
  // the source view about it, whatever the surface says.
  const Scan& scan = boxScan(false);
  std::vector<Eigen::Matrix4d> poses = scan.truth;
  const Eigen::Vector3d centre = scan.scene.centre();
  poses[1] = (Eigen::Translation3d(centre) * Eigen::AngleAxisd(1.0 * M_PI / 180.0, scan.scene.axis()) *
              Eigen::Translation3d(-centre))
                 .matrix() *
             scan.truth[1];
  MultiViewPair pair;
  pair.source = 1;
  pair.target = 0;
  // The spin about the axis as a motion (w, v) about the axis point, in view 0's frame (the object frame).
  pair.free_motion.head<3>() = scan.scene.axis();
  pair.free_centre = centre;
  MultiViewRefinement refinement;
  refinement.setInputViews(scan.clouds);
  MultiViewRefinementResult result;
  std::vector<char> active(kViews, 0);
  active[0] = active[1] = 1;
  refinement.setPairs({pair});
  std::vector<Eigen::Matrix4d> free_poses = poses;
  refinement.compute(free_poses, active, 0, nullptr, result);
  double deg, m;
  kinect3d_test::poseError(free_poses[1], scan.truth[1], centre, deg, m);
  EXPECT_GT(deg, 0.9) << result.status;
  // Without the free motion the same pair turns the view back.
  pair.free_motion.setZero();
  refinement.setPairs({pair});
  refinement.compute(poses, active, 0, nullptr, result);
  ASSERT_TRUE(result.refined) << result.status;
  kinect3d_test::poseError(poses[1], scan.truth[1], centre, deg, m);
  EXPECT_LT(deg, 0.08) << result.status;
}

TEST(MultiViewRefinement, RejectsViewsAndPosesOfDifferentCounts) {
  const Scan& scan = boxScan(false);
  MultiViewRefinement refinement;
  refinement.setInputViews(scan.clouds);
  refinement.setPairs(scan.pairs);
  std::vector<Eigen::Matrix4d> poses(kViews - 1, Eigen::Matrix4d::Identity());
  MultiViewRefinementResult result;
  EXPECT_THROW(refinement.compute(poses, std::vector<char>(kViews - 1, 1), 0, nullptr, result), std::invalid_argument);
  // No pairs: the poses stay and the status says why.
  refinement.setPairs({});
  std::vector<Eigen::Matrix4d> truth = scan.truth;
  refinement.compute(truth, std::vector<char>(kViews, 1), 0, nullptr, result);
  EXPECT_FALSE(result.refined);
  EXPECT_NE(result.status.find("no pairs"), std::string::npos) << result.status;
}
