#include "kinect3d_registration/incremental_registration.h"

#include <gtest/gtest.h>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/turntable_simulator.h"
#include "synthetic_turntable.h"

using namespace kinect3d;
using kinect3d_test::Shape;
using kinect3d_test::TurntableScene;

namespace {

struct ScanOutcome {
  std::vector<RegisteredViewResult> views;
  std::vector<double> rotation_error_deg, translation_error_m;  ///< of each view's pose vs truth
};

ScanOutcome scan(const TurntableScene& scene, int views, double step_deg, const IncrementalRegistrationParameters& p,
                 bool drop_colour = false, double start_deg = 0.0) {
  IncrementalRegistration registration(p);
  ScanOutcome out;
  for (int k = 0; k < views; ++k) {
    RGBDFrame frame = kinect3d_test::renderTurntableView(scene, start_deg + k * step_deg, k);
    if (drop_colour) frame.rgb.release();
    RegisteredViewResult v;
    registration.addView(frame, v);
    double deg, m;
    const Eigen::Matrix4d truth = scene.pose(start_deg).inverse() * scene.pose(start_deg + k * step_deg);
    kinect3d_test::poseError(v.pose, truth, scene.centre(), deg, m);
    out.rotation_error_deg.push_back(deg);
    out.translation_error_m.push_back(m);
    out.views.push_back(std::move(v));
  }
  return out;
}

}  // namespace

TEST(IncrementalRegistration, FirstViewDefinesTheObjectFrame) {
  IncrementalRegistration registration;
  RegisteredViewResult v;
  registration.addView(kinect3d_test::renderTurntableView(TurntableScene{}, 0.0, 0), v);
  EXPECT_TRUE(v.result.success);
  EXPECT_TRUE(v.pose.isIdentity());
  EXPECT_EQ(registration.mergedViews(), 1u);
  EXPECT_GT(registration.model().size(), 500u);
}

TEST(IncrementalRegistration, TexturedCylinderAt24DegreesRegistersEveryView) {
  const ScanOutcome out = scan(TurntableScene{}, 6, 24.0, {});
  for (size_t k = 1; k < out.views.size(); ++k) {
    const auto& r = out.views[k].result;
    EXPECT_TRUE(r.success) << r.status;
    EXPECT_EQ(r.coarse_method, "sift");
    EXPECT_GT(r.feature_pairs, 12);
    EXPECT_LT(out.rotation_error_deg[k], 0.5 * k) << "view " << k;
    EXPECT_LT(out.translation_error_m[k], 0.002 * k) << "view " << k;
  }
  // Pairwise errors, not just the accumulated ones.
  for (size_t k = 2; k < out.views.size(); ++k) {
    const Eigen::Matrix4d rel = out.views[k - 1].pose.inverse() * out.views[k].pose;
    const TurntableScene s;
    const Eigen::Matrix4d truth = s.pose((k - 1) * 24.0).inverse() * s.pose(k * 24.0);
    double deg, m;
    kinect3d_test::poseError(rel, truth, s.centre(), deg, m);
    EXPECT_LT(deg, 0.3) << "pair " << k - 1 << "-" << k;
  }
}

TEST(IncrementalRegistration, TexturelessCylinderIsRegisteredOrReportedFailedNeverSilentlyWrong) {
  TurntableScene scene;
  scene.textured = false;
  const ScanOutcome out = scan(scene, 5, 24.0, {});
  int failed = 0;
  for (size_t k = 1; k < out.views.size(); ++k) {
    const auto& r = out.views[k].result;
    if (r.success) {
      EXPECT_LT(out.rotation_error_deg[k], 1.0) << "view " << k << " reported success with a wrong pose: " << r.status;
      EXPECT_LT(out.translation_error_m[k], 0.003) << "view " << k;
    } else {
      ++failed;
      EXPECT_NE(r.status.find("cannot register view " + std::to_string(k)), std::string::npos) << r.status;
    }
  }
  std::cout << failed << " of " << out.views.size() - 1 << " textureless cylinder views reported failed\n";
}

TEST(IncrementalRegistration, ViewsWithoutColourFallBackToFpfh) {
  TurntableScene scene;
  scene.shape = Shape::kBox;
  const ScanOutcome out = scan(scene, 2, 12.0, {}, true, 30.0);
  const auto& r = out.views[1].result;
  EXPECT_TRUE(r.success) << r.status;
  EXPECT_EQ(r.coarse_method, "fpfh");
  EXPECT_NE(r.status.find("FPFH fallback (no colour for SIFT"), std::string::npos) << r.status;
  EXPECT_LT(out.rotation_error_deg[1], 0.5);
}

TEST(IncrementalRegistration, TexturelessBoxIsRegisteredOrReportedFailedNeverSilentlyWrong) {
  // Three faces of a box fit each other 120 or 180 degrees round: FPFH alone can pick such a pose.
  TurntableScene scene;
  scene.shape = Shape::kBox;
  scene.textured = false;
  const ScanOutcome out = scan(scene, 5, 24.0, {}, false, 30.0);
  for (size_t k = 1; k < out.views.size(); ++k) {
    const auto& r = out.views[k].result;
    if (r.success) {
      EXPECT_LT(out.rotation_error_deg[k], 1.0) << "view " << k << " reported success with a wrong pose: " << r.status;
    } else {
      EXPECT_NE(r.status.find("cannot register view " + std::to_string(k)), std::string::npos) << r.status;
    }
  }
}

TEST(IncrementalRegistration, PreviousViewTargetGivesRelativeTransforms) {
  IncrementalRegistrationParameters p;
  p.target = RegistrationTarget::kPrevious;
  const TurntableScene scene;
  const ScanOutcome out = scan(scene, 3, 24.0, p);
  for (size_t k = 1; k < out.views.size(); ++k) {
    const auto& r = out.views[k].result;
    ASSERT_TRUE(r.success) << r.status;
    EXPECT_FALSE(r.target_is_model);
    EXPECT_EQ(r.target_view, k - 1);
    const Eigen::Matrix4d relative = out.views[k - 1].pose.inverse() * out.views[k].pose;
    EXPECT_LT((relative - r.transform).norm(), 1e-6);
    EXPECT_LT(out.rotation_error_deg[k], 0.5 * k);
  }
}

TEST(IncrementalRegistration, FailedViewIsKeptButNotMerged) {
  IncrementalRegistrationParameters p;
  p.fpfh_fallback = false;
  IncrementalRegistration registration(p);
  TurntableScene textured;
  TurntableScene plain;
  plain.textured = false;
  RegisteredViewResult v0, v1;
  registration.addView(kinect3d_test::renderTurntableView(textured, 0.0, 0), v0);
  const size_t model_points = registration.model().size();
  registration.addView(kinect3d_test::renderTurntableView(plain, 24.0, 1), v1);  // texture vanished
  EXPECT_FALSE(v1.result.success);
  EXPECT_NE(v1.result.status.find("cannot register view 1"), std::string::npos) << v1.result.status;
  EXPECT_EQ(registration.mergedViews(), 1u);
  EXPECT_EQ(registration.model().size(), model_points);
  ASSERT_TRUE(v1.cloud);
  EXPECT_GT(v1.cloud->size(), 500u);
}

TEST(IncrementalRegistration, OptionNamesParseAndBadOnesThrow) {
  EXPECT_EQ(parseRegistrationTarget("previous"), RegistrationTarget::kPrevious);
  EXPECT_EQ(parseCoarseMethod("fpfh"), CoarseMethod::kFpfh);
  EXPECT_EQ(parseFineMethod("point-to-plane"), FineMethod::kPointToPlane);
  EXPECT_EQ(parseIcpMetric("point-to-point"), IcpMetric::kPointToPoint);
  EXPECT_EQ(toString(parseFineMethod("icp-sift")), "icp-sift");
  EXPECT_THROW(parseCoarseMethod("orb"), InputError);
}

namespace {

/// Registers the first `count` views of a simulated 15-view (24 degree) Kinect v1 scan at 0.8 m with
/// the simulator's ground-truth masks; returns each view's result and pose error.
ScanOutcome simulatedScan(const std::string& object, size_t count, int views = 15) {
  TurntableSimulatorParams sim;
  sim.views = views;
  sim.distance = 0.8;
  const TurntableSimulator simulator(makeBuiltinObject(object), sim);
  IncrementalRegistration registration;
  ScanOutcome out;
  for (size_t k = 0; k < count; ++k) {
    SimulatedView view = simulator.renderView(k);
    view.frame.mask = view.gt_mask;
    view.frame.view_id = static_cast<uint32_t>(k);
    RegisteredViewResult v;
    registration.addView(view.frame, v);
    double deg, m;
    kinect3d_test::poseError(v.pose, view.pose.matrix(), Eigen::Vector3d(0, 0, sim.distance), deg, m);
    out.rotation_error_deg.push_back(deg);
    out.translation_error_m.push_back(m);
    out.views.push_back(std::move(v));
  }
  return out;
}

}  // namespace

TEST(IncrementalRegistration, SimulatedPrintedBoxRegistersEveryView) {
  const ScanOutcome out = simulatedScan("box", 5);
  for (size_t k = 1; k < out.views.size(); ++k) {
    EXPECT_TRUE(out.views[k].result.success) << out.views[k].result.status;
    EXPECT_LT(out.rotation_error_deg[k], 0.5 * k) << "view " << k;
  }
}

TEST(IncrementalRegistration, SimulatedPlainCylinderIsRegisteredOrReportedFailedNeverSilentlyWrong) {
  const ScanOutcome out = simulatedScan("plain-cylinder", 6);
  for (size_t k = 1; k < out.views.size(); ++k) {
    const auto& r = out.views[k].result;
    if (r.success) {
      EXPECT_LT(out.rotation_error_deg[k], 1.0) << "view " << k << " reported success with a wrong pose: " << r.status;
    } else {
      EXPECT_NE(r.status.find("cannot register view " + std::to_string(k)), std::string::npos) << r.status;
    }
  }
}

TEST(IncrementalRegistration, MotionPredictionTheDataCannotConfirmIsReportedFailed) {
  // Three textured views 24 degrees apart give the motion prediction; then the turntable jumps 40
  // degrees and the view has no colour, so only the prediction (72 degrees, truth 88) and the
  // cylinder's geometry, which cannot tell turns about its axis apart, are left. The predicted pose
  // must not be passed off as a registration.
  TurntableScene scene;
  IncrementalRegistration registration;
  for (int k = 0; k < 3; ++k) {
    RegisteredViewResult v;
    registration.addView(kinect3d_test::renderTurntableView(scene, 24.0 * k, k), v);
    ASSERT_TRUE(v.result.success) << v.result.status;
  }
  RGBDFrame jumped = kinect3d_test::renderTurntableView(scene, 88.0, 3);
  jumped.rgb.release();
  RegisteredViewResult v;
  registration.addView(jumped, v);
  EXPECT_EQ(v.result.coarse_method, "motion");
  EXPECT_FALSE(v.result.success) << "pose from the motion prediction reported as registered";
  EXPECT_NE(v.result.status.find("cannot register view 3"), std::string::npos) << v.result.status;
  EXPECT_EQ(registration.mergedViews(), 3u);
}

TEST(IncrementalRegistration, MotionPredictedBoxIsRegisteredByItsGeometryOrReportedFailed) {
  // The same jump on a box: its faces can fix the pose from the predicted guess, or the view is
  // reported failed; never a wrong pose reported as registered.
  TurntableScene scene;
  scene.shape = Shape::kBox;
  IncrementalRegistration registration;
  for (int k = 0; k < 3; ++k) {
    RegisteredViewResult v;
    registration.addView(kinect3d_test::renderTurntableView(scene, 30.0 + 24.0 * k, k), v);
    ASSERT_TRUE(v.result.success) << v.result.status;
  }
  for (double jump : {6.0, 20.0}) {
    IncrementalRegistration copy = registration;
    RGBDFrame jumped = kinect3d_test::renderTurntableView(scene, 30.0 + 48.0 + 24.0 + jump, 3);
    jumped.rgb.release();
    RegisteredViewResult v;
    copy.addView(jumped, v);
    EXPECT_EQ(v.result.coarse_method, "motion");
    double deg, m;
    kinect3d_test::poseError(v.pose, scene.pose(30.0).inverse() * scene.pose(30.0 + 72.0 + jump), scene.centre(), deg,
                             m);
    if (v.result.success) {
      EXPECT_LT(deg, 1.0) << "jump " << jump << ": " << v.result.status;
    } else {
      EXPECT_NE(v.result.status.find("cannot register view 3"), std::string::npos) << v.result.status;
    }
  }
}

TEST(IncrementalRegistration, SiftConsensusOnABoxShowingOneFaceIsNotRefusedAsUnconstrained) {
  // 45 views (8 deg apart): around views 9-13 the printed box shows its wide face almost frontally.
  // The surface leaves the in-plane motions to the SIFT pairs, which fix them; Eq. D1 alone measured
  // ~0.009 there and such views were refused although correct to 0.2 deg.
  const ScanOutcome out = simulatedScan("box", 14, 45);
  for (size_t k = 1; k < out.views.size(); ++k) {
    EXPECT_TRUE(out.views[k].result.success) << "view " << k << ": " << out.views[k].result.status;
    EXPECT_LT(out.rotation_error_deg[k], 1.0) << "view " << k;
  }
}

// A process started mid-scan continues the object frame from the views registered before it: view 3
// registered after restoring views 0-2 (their clouds and poses, and their frames for the SIFT step)
// lands where the uninterrupted scan puts it, near the truth.
TEST(IncrementalRegistration, RestoredViewsContinueTheSameObjectFrame) {
  const TurntableScene scene;
  const ScanOutcome full = scan(scene, 4, 24.0, {});
  ASSERT_TRUE(full.views[3].result.success) << full.views[3].result.status;
  IncrementalRegistration restarted;
  for (int k = 0; k < 3; ++k) {
    RegisteredViewResult kept;
    kept.view_id = full.views[k].view_id;
    kept.pose = full.views[k].pose;
    kept.cloud = full.views[k].cloud;                                                // what modeling holds: no features
    const RGBDFrame frame = kinect3d_test::renderTurntableView(scene, k * 24.0, k);  // the node's saved input
    restarted.restoreView(kept, &frame);
  }
  EXPECT_EQ(restarted.mergedViews(), 3u);
  EXPECT_EQ(restarted.lastViewId(), 2u);
  RegisteredViewResult v;
  restarted.addView(kinect3d_test::renderTurntableView(scene, 3 * 24.0, 3), v);
  ASSERT_TRUE(v.result.success) << v.result.status;
  double deg, m;
  kinect3d_test::poseError(v.pose, full.views[3].pose, scene.centre(), deg, m);
  EXPECT_LT(deg, 0.5);
  EXPECT_LT(m, 0.002);
  const Eigen::Matrix4d truth = scene.pose(0.0).inverse() * scene.pose(3 * 24.0);
  kinect3d_test::poseError(v.pose, truth, scene.centre(), deg, m);
  EXPECT_LT(deg, 1.5);
  // Without the restore, the same view would define a new object frame (identity pose).
  IncrementalRegistration fresh;
  RegisteredViewResult first;
  fresh.addView(kinect3d_test::renderTurntableView(scene, 3 * 24.0, 3), first);
  EXPECT_TRUE(first.pose.isIdentity());
  kinect3d_test::poseError(first.pose, truth, scene.centre(), deg, m);
  EXPECT_GT(deg, 60.0);
}

TEST(IncrementalRegistration, RestoreRejectsViewsOutOfOrder) {
  const ScanOutcome full = scan(TurntableScene{}, 2, 24.0, {});
  IncrementalRegistration restarted;
  RegisteredViewResult kept = full.views[1];
  restarted.restoreView(kept);
  EXPECT_THROW(restarted.restoreView(kept), InputError);
  RegisteredViewResult empty;
  empty.view_id = 5;
  EXPECT_THROW(restarted.restoreView(empty), InputError);
}

// Without the frames (clouds and poses only), the textured cylinder's next view has no SIFT reference and
// geometry cannot fix its pose: registration says so rather than guessing.
TEST(IncrementalRegistration, RestoredCloudsAloneLeaveASymmetricObjectUnregistered) {
  const TurntableScene scene;
  const ScanOutcome full = scan(scene, 3, 24.0, {});
  IncrementalRegistration restarted;
  for (int k = 0; k < 3; ++k) {
    RegisteredViewResult kept;
    kept.view_id = full.views[k].view_id;
    kept.pose = full.views[k].pose;
    kept.cloud = full.views[k].cloud;
    restarted.restoreView(kept);
  }
  RegisteredViewResult v;
  restarted.addView(kinect3d_test::renderTurntableView(scene, 3 * 24.0, 3), v);
  EXPECT_FALSE(v.result.success) << "registered without texture references: " << v.result.status;
}
