#include "kinect3d_registration/turntable_axis_refinement.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "synthetic_turntable.h"

using namespace kinect3d;

namespace {

constexpr int kViews = 12;
constexpr double kStepDeg = 360.0 / kViews;

struct Scan {
  kinect3d_test::TurntableScene scene;
  std::vector<ViewCloud::ConstPtr> clouds;
  std::vector<NearestNeighbourSearch::ConstPtr> searches;
  TurntableAxis axis;                     ///< The true axis (view 0's frame).
  std::vector<double> angles;             ///< The true angles (Eq. T1, radians).
  std::vector<std::pair<int, int>> wide;  ///< Each view against the ones 90 and 120 deg on.
};

/// A 12-view scan of a synthetic shape (30 deg steps) with its true turntable axis and angles.
const Scan& shapeScan(kinect3d_test::Shape shape, bool noise) {
  static Scan scans[2][2];
  Scan& scan = scans[shape == kinect3d_test::Shape::kBox ? 1 : 0][noise ? 1 : 0];
  if (!scan.clouds.empty()) return scan;
  scan.scene.shape = shape;
  scan.scene.noise = noise;
  scan.axis.direction = scan.scene.axis();
  scan.axis.point = scan.scene.centre();
  scan.clouds = kinect3d_test::turntableClouds(scan.scene, kViews);
  for (int i = 0; i < kViews; ++i) {
    scan.searches.push_back(std::make_shared<const NearestNeighbourSearch>(*scan.clouds[i]));
    scan.angles.push_back(-i * kStepDeg * M_PI / 180.0);  // the scene turns the object the other way
  }
  for (int i = 0; i < kViews; ++i)
    for (int gap : {3, 4}) scan.wide.emplace_back(i, (i + gap) % kViews);
  return scan;
}

/// The synthetic box's scan.
const Scan& boxScan(bool noise) { return shapeScan(kinect3d_test::Shape::kBox, noise); }

/// Distance (metres) of `axis` from the true axis line at the object's centre.
double offAxis(const TurntableAxis& axis, const Scan& scan) {
  const Eigen::Vector3d a = scan.axis.direction.normalized();
  const Eigen::Vector3d d = axis.point - scan.axis.point;
  return (d - d.dot(a) * a).norm();
}

TurntableAxis shifted(const Scan& scan, double du, double dv) {
  const Eigen::Vector3d a = scan.axis.direction.normalized();
  const Eigen::Vector3d u = a.unitOrthogonal(), v = a.cross(u);
  TurntableAxis axis = scan.axis;
  axis.point += du * u + dv * v;
  return axis;
}

}  // namespace

TEST(TurntableAxisRefinement, TheSceneTurnsAboutTheAxisItStates) {
  // The test's premise: Eq. T1 with these angles reproduces the scene's true poses.
  const Scan& scan = boxScan(false);
  for (int i = 0; i < kViews; ++i)
    EXPECT_TRUE(turntablePose(scan.axis, scan.angles[i]).isApprox(scan.scene.pose(i * kStepDeg), 1e-9)) << i;
}

TEST(TurntableAxisRefinement, RecoversAnAxisShiftedAcrossTheTurn) {
  // The error the step edges leave: the axis 1.2 mm off, perpendicular to it, every angle right.
  const Scan& scan = boxScan(false);
  const TurntableAxis start = shifted(scan, 0.0010, -0.0007);
  ASSERT_NEAR(offAxis(start, scan), 0.00122, 1e-5);
  TurntableAxisRefinement refinement;
  refinement.setInputViews(scan.clouds, scan.searches);
  TurntableAxisRefinementResult result;
  refinement.compute(start, scan.angles, scan.wide, result);
  ASSERT_TRUE(result.refined) << result.message;
  EXPECT_LT(offAxis(result.axis, scan), 0.0001) << result.message;
  EXPECT_LT(result.rms_after, result.rms_before);
  EXPECT_EQ(result.pairs, 2 * kViews);
  EXPECT_GT(result.turn_observability, 0.3);  // a box's faces see the turn
  EXPECT_GT(result.shift_sigmas, 10.0);  // 1.2 mm against a noise-free fit
  // The direction is held; the point moves across the axis only.
  EXPECT_TRUE(result.axis.direction.isApprox(start.direction));
  EXPECT_NEAR(result.shift.dot(start.direction.normalized()), 0.0, 1e-12);
}

TEST(TurntableAxisRefinement, RecoversTheAxisThroughKinectNoise) {
  const Scan& scan = boxScan(true);
  const TurntableAxis start = shifted(scan, -0.0008, 0.0008);
  TurntableAxisRefinement refinement;
  refinement.setInputViews(scan.clouds, scan.searches);
  TurntableAxisRefinementResult result;
  refinement.compute(start, scan.angles, scan.wide, result);
  ASSERT_TRUE(result.refined) << result.message;
  EXPECT_LT(offAxis(result.axis, scan), 0.3 * offAxis(start, scan)) << result.message;
}

TEST(TurntableAxisRefinement, TheTrueAxisStays) {
  const Scan& scan = boxScan(false);
  TurntableAxisRefinement refinement;
  refinement.setInputViews(scan.clouds, scan.searches);
  TurntableAxisRefinementResult result;
  refinement.compute(scan.axis, scan.angles, scan.wide, result);
  ASSERT_TRUE(result.refined) << result.message;
  EXPECT_LT(result.shift.norm(), 0.0001) << result.message;
}

TEST(TurntableAxisRefinement, KeepsTheAxisWhenThePairsDoNotOverlapAtIt) {
  // 3 cm off: the views no longer meet within max_distance, so there is nothing to refine from; the axis
  // must come back unchanged, with the reason, rather than moved by a handful of accidental neighbours.
  const Scan& scan = boxScan(false);
  const TurntableAxis start = shifted(scan, 0.03, 0.0);
  TurntableAxisRefinement refinement;
  refinement.setInputViews(scan.clouds, scan.searches);
  TurntableAxisRefinementResult result;
  refinement.compute(start, scan.angles, scan.wide, result);
  EXPECT_FALSE(result.refined) << result.message << " off " << offAxis(result.axis, scan);
  EXPECT_FALSE(result.message.empty());
  EXPECT_TRUE(result.axis.point.isApprox(start.point));
}

TEST(TurntableAxisRefinement, KeepsTheAxisOfASurfaceOfRevolutionAboutIt) {
  // A cylinder standing on the axis: its normals are radial, so a turn moves no point off the surface and
  // the fit would hang on the views' radial profiles (the guard's reason, min_turn_observability).
  const Scan& scan = shapeScan(kinect3d_test::Shape::kCylinder, false);
  const TurntableAxis start = shifted(scan, 0.0010, -0.0007);
  TurntableAxisRefinement refinement;
  refinement.setInputViews(scan.clouds, scan.searches);
  TurntableAxisRefinementResult result;
  refinement.compute(start, scan.angles, scan.wide, result);
  EXPECT_FALSE(result.refined) << result.message;
  EXPECT_LT(result.turn_observability, 0.05) << result.message;
  EXPECT_NE(result.message.find("revolution"), std::string::npos) << result.message;
  EXPECT_TRUE(result.axis.point.isApprox(start.point));
  EXPECT_GT(result.correspondences, 0);
}

TEST(TurntableAxisRefinement, WithoutPairsTheAxisIsKept) {
  const Scan& scan = boxScan(false);
  TurntableAxisRefinement refinement;
  refinement.setInputViews(scan.clouds, scan.searches);
  TurntableAxisRefinementResult result;
  refinement.compute(scan.axis, scan.angles, {{0, 0 + kViews}, {-1, 2}}, result);  // out of range: ignored
  EXPECT_FALSE(result.refined);
  EXPECT_EQ(result.pairs, 0);
  EXPECT_NE(result.message.find("no pair"), std::string::npos) << result.message;
}
