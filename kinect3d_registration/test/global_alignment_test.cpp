#include "kinect3d_registration/global_alignment.h"

#include <gtest/gtest.h>
#include <pcl/common/transforms.h>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/turntable_simulator.h"
#include "kinect3d_test/shared_data.h"
#include "synthetic_turntable.h"

using namespace kinect3d;

namespace {

struct Scan {
  std::vector<AlignmentView> views;
  std::vector<Eigen::Matrix4d> truth;
  Eigen::Vector3d centre;
};

/// A simulated 15-view Kinect v1 scan whose poses carry the drift of pairwise registration: each view
/// turned a further `drift_deg` about a tilted axis through the object.
Scan driftingScan(const TriangleMesh& object, const std::string& up_axis, double drift_deg, bool with_frames = true) {
  TurntableSimulatorParams sim;
  sim.views = 15;
  sim.up_axis = up_axis;
  const TurntableSimulator simulator(object, sim);
  const PartialCloudBuilder builder;
  Scan scan;
  scan.centre = Eigen::Vector3d(0, 0, sim.distance);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, 0.2).normalized();
  for (int i = 0; i < 15; ++i) {
    SimulatedView view = simulator.renderView(i);
    view.frame.mask = view.gt_mask;
    view.frame.view_id = i;
    ViewCloud::Ptr cloud(new ViewCloud);
    builder.compute(view.frame, *cloud);
    const Eigen::Isometry3d drift = Eigen::Translation3d(scan.centre) *
                                    Eigen::AngleAxisd(i * drift_deg * M_PI / 180.0, axis) *
                                    Eigen::Translation3d(-scan.centre);
    AlignmentView v;
    v.view_id = i;
    v.pose = (drift * view.pose).matrix();
    v.cloud = cloud;
    if (with_frames) {
      auto features = std::make_shared<SiftFeatures>();
      SiftFeatureMatcher().extract(view.frame, *features);
      v.features = features;
    }
    scan.views.push_back(v);
    scan.truth.push_back(view.pose.matrix());
  }
  return scan;
}

Scan driftingScan(const std::string& object, double drift_deg, bool with_frames = true) {
  return driftingScan(makeBuiltinObject(object), TurntableSimulatorParams{}.up_axis, drift_deg, with_frames);
}

GlobalAlignmentParameters elch() {
  GlobalAlignmentParameters p;
  p.method = GlobalMethod::kElch;
  return p;
}

/// A 15-view scan whose pairwise poses under-estimate the turn by `drift_deg` per view about the
/// turntable's own axis (the bias of a near-symmetric object), or are exact when drift_deg is 0.
Scan turntableDriftScan(const std::string& object, double drift_deg, bool with_frames = true) {
  Scan scan = driftingScan(object, 0.0, with_frames);
  TurntableFit fit;
  TurntableFitter().compute(scan.truth, scan.centre, fit);
  for (size_t i = 0; i < scan.views.size(); ++i)
    scan.views[i].pose = turntablePose(fit.axis, -drift_deg * M_PI / 180.0 * i) * scan.truth[i];
  return scan;
}

double error(const Eigen::Matrix4d& pose, const Scan& scan, int i) {
  double deg, m;
  kinect3d_test::poseError(pose, scan.truth[i], scan.centre, deg, m);
  return deg;
}

Eigen::Vector3d cloudCentre(const ViewCloud& cloud) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const ViewPoint& p : cloud.points) c += p.getVector3fMap().cast<double>();
  return c / static_cast<double>(cloud.size());
}

}  // namespace

TEST(GlobalAlignment, InterpolationRunsFromIdentityToTheCorrection) {
  Eigen::Matrix4d delta = Eigen::Matrix4d::Identity();
  delta.block<3, 3>(0, 0) = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  delta.block<3, 1>(0, 3) = Eigen::Vector3d(0.01, -0.02, 0.004);
  EXPECT_TRUE((GlobalAlignment::interpolate(delta, 0.0).isIdentity(1e-12)));
  EXPECT_TRUE((GlobalAlignment::interpolate(delta, 1.0).isApprox(delta, 1e-12)));
  const Eigen::Matrix4d half = GlobalAlignment::interpolate(delta, 0.5);
  EXPECT_NEAR(Eigen::AngleAxisd(Eigen::Matrix3d(half.block<3, 3>(0, 0))).angle(), 0.05, 1e-12);
  EXPECT_TRUE((half.block<3, 1>(0, 3).isApprox(0.5 * delta.block<3, 1>(0, 3))));
}

TEST(GlobalAlignment, LoopWeightsFollowThePathLength) {
  // Cameras 0..4 on a line, unevenly spaced (0, 1, 3, 6, 10): Eq. 3.3 gives the path fraction.
  std::vector<Eigen::Matrix4d> poses(6, Eigen::Matrix4d::Identity());
  const double x[] = {0, 1, 3, 6, 10, 11};
  for (int i = 0; i < 6; ++i) poses[i](0, 3) = x[i];
  std::vector<bool> registered(6, true);
  std::vector<double> w = GlobalAlignment::loopWeights(poses, registered, 0, 4);
  EXPECT_DOUBLE_EQ(w[0], 0.0);
  EXPECT_DOUBLE_EQ(w[1], 0.1);
  EXPECT_DOUBLE_EQ(w[2], 0.3);
  EXPECT_DOUBLE_EQ(w[3], 0.6);
  EXPECT_DOUBLE_EQ(w[4], 1.0);
  EXPECT_DOUBLE_EQ(w[5], 1.0);  // after the loop's end: the whole correction
  // A view that failed pairwise registration is no vertex: it keeps the place of the view before it.
  registered[2] = false;
  w = GlobalAlignment::loopWeights(poses, registered, 1, 4);
  EXPECT_DOUBLE_EQ(w[0], 0.0);
  EXPECT_DOUBLE_EQ(w[2], 0.0);
  EXPECT_DOUBLE_EQ(w[3], 5.0 / 9.0);
}

TEST(GlobalAlignment, DriftingTexturedCylinderIsCorrectedByItsLoopClosure) {
  // A textured cylinder: the surface alone cannot fix the turn about its axis, the SIFT pairs of the
  // loop edge must.
  const Scan scan = driftingScan("cylinder", 0.2);
  const double before = error(scan.views[14].pose, scan, 14);
  ASSERT_GT(before, 2.5);
  GlobalAlignmentResult result;
  GlobalAlignment(elch()).compute(scan.views, result);
  ASSERT_TRUE(result.aligned) << result.status;
  EXPECT_EQ(result.start_view, 0u);
  EXPECT_EQ(result.end_view, 14u);
  EXPECT_GT(result.sift_inliers, 12);
  double worst = 0.0;
  for (int i = 0; i < 15; ++i) worst = std::max(worst, error(result.poses[i], scan, i));
  EXPECT_LT(error(result.poses[14], scan, 14), 0.4) << result.status;
  EXPECT_LT(worst, 0.4 * before) << result.status;
  EXPECT_TRUE(result.poses[0].isApprox(scan.views[0].pose));  // view 0 is the object frame
}

TEST(GlobalAlignment, DriftingBoxIsCorrectedWithAndWithoutColour) {
  for (const bool colour : {true, false}) {
    const Scan scan = driftingScan("box", 0.2, colour);
    const double before = error(scan.views[14].pose, scan, 14);
    GlobalAlignmentResult result;
    GlobalAlignment(elch()).compute(scan.views, result);
    ASSERT_TRUE(result.aligned) << result.status;
    EXPECT_EQ(result.sift_inliers > 0, colour) << result.status;
    // Geometry alone (the box's faces, Kinect v1 noise) registers the loop pair less precisely than
    // with its SIFT pairs.
    EXPECT_LT(error(result.poses[14], scan, 14), colour ? 0.4 : 0.4 * before) << result.status;
    EXPECT_LT(error(result.poses[7], scan, 7), 0.5 * error(scan.views[7].pose, scan, 7)) << result.status;
  }
}

TEST(GlobalAlignment, ACorrectionTooLargeForDriftLeavesThePosesAndSaysWhy) {
  GlobalAlignmentParameters p = elch();
  p.max_correction_deg = 1.0;  // the drift below closes the loop with ~2.8 degrees
  const Scan scan = driftingScan("box", 0.2, false);
  GlobalAlignmentResult result;
  GlobalAlignment(p).compute(scan.views, result);
  EXPECT_FALSE(result.aligned);
  EXPECT_NE(result.status.find("not drift"), std::string::npos) << result.status;
  for (int i = 0; i < 15; ++i) EXPECT_TRUE(result.poses[i].isApprox(scan.views[i].pose));
}

TEST(GlobalAlignment, NoLoopClosureLeavesThePoses) {
  Scan scan = driftingScan("box", 0.2, false);
  scan.views.resize(8);
  GlobalAlignmentResult result;
  GlobalAlignment(elch()).compute(scan.views, result);
  EXPECT_FALSE(result.aligned);
  EXPECT_NE(result.status.find("no loop closure"), std::string::npos) << result.status;
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(result.poses[i].isApprox(scan.views[i].pose));
}

TEST(GlobalAlignment, PoseGraphClosesADriftTheSlerpStepRefuses) {
  // 1.5 degrees per view short: 21 degrees at the last view, beyond the SLERP step's 10 degree cap.
  const Scan scan = turntableDriftScan("cylinder", 1.5);
  ASSERT_GT(error(scan.views[14].pose, scan, 14), 20.0);
  GlobalAlignmentResult graph;
  GlobalAlignment().compute(scan.views, graph);
  ASSERT_TRUE(graph.aligned) << graph.status;
  EXPECT_EQ(graph.motion_used, MotionModel::kTurntable) << graph.motion_reason;
  EXPECT_GE(graph.loop_edges, 1) << graph.status;
  double worst = 0.0;
  for (int i = 0; i < 15; ++i) {
    worst = std::max(worst, error(graph.poses[i], scan, i));
    EXPECT_EQ(graph.view_status[i], ViewPoseStatus::kRegistered);
  }
  EXPECT_LT(worst, 0.5) << graph.status;
  EXPECT_LT(error(graph.poses[14], scan, 14), 0.3) << graph.status;
}

TEST(GlobalAlignment, PoseGraphCorrectsADriftingBoxInFreeMotion) {
  // Drift about a tilted axis (not a turntable's), free motion.
  const Scan scan = driftingScan("box", 0.3);
  const double before = error(scan.views[14].pose, scan, 14);
  GlobalAlignmentParameters p;
  p.motion = MotionModel::kFree;
  GlobalAlignmentResult result;
  GlobalAlignment(p).compute(scan.views, result);
  ASSERT_TRUE(result.aligned) << result.status;
  EXPECT_EQ(result.motion_used, MotionModel::kFree);
  double worst = 0.0;
  for (int i = 0; i < 15; ++i) worst = std::max(worst, error(result.poses[i], scan, i));
  EXPECT_LT(worst, 0.25 * before) << result.status;
  EXPECT_LT(worst, 1.0) << result.status;
}

TEST(GlobalAlignment, PoseGraphGivesAFailedViewASecondChance) {
  Scan scan = turntableDriftScan("box", 0.2);
  // View 6 failed pairwise registration with a pose 20 degrees off.
  scan.views[6].registered = false;
  scan.views[6].pose = turntablePose(TurntableAxis{Eigen::Vector3d::UnitY(), scan.centre}, 0.35) * scan.truth[6];
  GlobalAlignmentResult result;
  GlobalAlignment().compute(scan.views, result);
  ASSERT_TRUE(result.aligned) << result.status;
  EXPECT_EQ(result.view_status[6], ViewPoseStatus::kRecovered) << result.view_message[6];
  EXPECT_EQ(result.recovered_views, 1);
  EXPECT_LT(error(result.poses[6], scan, 6), 0.5) << result.status;
}

TEST(GlobalAlignment, FreeMotionPredictsAFailedViewOnlyNearItsRegisteredViews) {
  // The last five views failed pairwise; free motion has no model to carry the scan past view 9, so only the
  // views within max_free_extrapolation_views (2) of it get a second chance, at view 9's pose.
  Scan scan = driftingScan("box", 0.0);
  for (int i = 10; i < 15; ++i) scan.views[i].registered = false;
  GlobalAlignmentParameters p;
  p.motion = MotionModel::kFree;
  ASSERT_EQ(p.posegraph.max_free_extrapolation_views, 2);
  GlobalAlignmentResult result;
  GlobalAlignment(p).compute(scan.views, result);
  ASSERT_TRUE(result.aligned) << result.status;
  for (int i = 12; i < 15; ++i) {
    EXPECT_EQ(result.view_status[i], ViewPoseStatus::kFailed) << i << ": " << result.view_message[i];
    EXPECT_NE(result.view_message[i].find("free motion: no registered view"), std::string::npos)
        << result.view_message[i];
  }
  for (int i = 10; i < 12; ++i)
    EXPECT_EQ(result.view_message[i].find("free motion: no registered view"), std::string::npos)
        << i << ": " << result.view_message[i];
  for (int i = 0; i < 10; ++i) EXPECT_EQ(result.view_status[i], ViewPoseStatus::kRegistered) << i;
}

TEST(GlobalAlignment, RegisteredViewsNoEdgeJoinsToTheFixedViewAreFlagged) {
  // Views 3-7 and 10-14 have no data; views 8-9 registered pairwise, 25 deg off, and join each other but
  // nothing joins them to views 0-2 (144 deg on): their poses must not be reported as registered.
  Scan scan = driftingScan("box", 0.0);
  const Eigen::Matrix4d wrong = turntablePose(TurntableAxis{}, 25.0 * M_PI / 180.0);
  for (int i = 0; i < 15; ++i) {
    if ((i >= 3 && i <= 7) || i >= 10) scan.views[i].cloud.reset(new ViewCloud);
    if (i == 8 || i == 9) scan.views[i].pose = wrong * scan.views[i].pose;
  }
  GlobalAlignmentParameters p;
  p.motion = MotionModel::kFree;
  GlobalAlignmentResult result;
  GlobalAlignment(p).compute(scan.views, result);
  ASSERT_TRUE(result.aligned) << result.status;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(result.view_status[i], ViewPoseStatus::kRegistered) << i;
  for (int i = 8; i < 10; ++i) {
    EXPECT_EQ(result.view_status[i], ViewPoseStatus::kFailed) << i << ": " << result.view_message[i];
    EXPECT_NE(result.view_message[i].find("joins it to view"), std::string::npos) << result.view_message[i];
  }
}

TEST(GlobalAlignment, PlainCylinderIsUndeterminedAndPlacedByAKnownStep) {
  // Nothing registers but view 0: every other view's angle is undetermined, and no pose is reported as
  // registered; with the known step (24 degrees) the poses come from it, about the object's own axis.
  Scan scan = driftingScan("plain-cylinder", 0.0, true);
  for (int i = 1; i < 15; ++i) {
    scan.views[i].registered = false;
    scan.views[i].pose = Eigen::Matrix4d::Identity();
  }
  GlobalAlignmentParameters p;
  p.motion = MotionModel::kTurntable;
  GlobalAlignmentResult result;
  GlobalAlignment(p).compute(scan.views, result);
  for (int i = 1; i < 15; ++i)
    EXPECT_TRUE(result.view_status[i] == ViewPoseStatus::kUndetermined ||
                result.view_status[i] == ViewPoseStatus::kFailed)
        << i << ": " << result.view_message[i];
  p.turntable_step_deg = 24.0;
  GlobalAlignment(p).compute(scan.views, result);
  ASSERT_TRUE(result.aligned) << result.status << " / " << result.motion_reason;
  for (int i = 1; i < 15; ++i) {
    EXPECT_EQ(result.view_status[i], ViewPoseStatus::kFromStep) << result.view_message[i];
    // A surface of revolution: right up to the spin about its axis, so compare where the pose puts the
    // object's centre and its axis (the view's own cloud centroid moved into the object frame).
    const Eigen::Vector3d c = (scan.truth[i] * cloudCentre(*scan.views[i].cloud).homogeneous()).head<3>();
    const Eigen::Vector3d e = (result.poses[i] * cloudCentre(*scan.views[i].cloud).homogeneous()).head<3>();
    EXPECT_LT((c - e).norm(), 0.003) << "view " << i;
  }
}

TEST(GlobalAlignment, PoseGraphRefusesNeighbourEdgesThatDisagreeWithTheFirstSolve) {
  // A drifting textured box: the neighbour edges registered at the first solve's poses agree with them
  // (and with the truth) and are kept; with no disagreement allowed every one of them is refused, and
  // the graph is the chain and the loop alone.
  const Scan scan = turntableDriftScan("box", 0.3);
  GlobalAlignmentResult result;
  GlobalAlignment().compute(scan.views, result);
  ASSERT_TRUE(result.aligned) << result.status;
  ASSERT_EQ(result.graph_edges.size(), result.edge_chi2.size());
  auto chainOrLoop = [](const PoseGraphEdge& e, const GlobalAlignmentResult& r) {
    return std::abs(e.source - e.target) == 1 ||
           (e.loop && e.source == static_cast<int>(r.loop.end) && e.target == static_cast<int>(r.loop.start));
  };
  int neighbour_edges = 0;
  for (const PoseGraphEdge& e : result.graph_edges) {
    if (chainOrLoop(e, result)) continue;
    ++neighbour_edges;
    const Eigen::Matrix4d truth = scan.truth[e.target].inverse() * scan.truth[e.source];
    EXPECT_LT(Eigen::AngleAxisd(Eigen::Matrix3d((e.transform * truth.inverse()).topLeftCorner<3, 3>())).angle() *
                  180.0 / M_PI,
              2.0)
        << e.source << " -> " << e.target;
  }
  EXPECT_GE(neighbour_edges, 5) << result.status;
  EXPECT_EQ(result.status.find("disagrees with the graph"), std::string::npos) << result.status;

  GlobalAlignmentParameters strict;
  strict.posegraph.max_edge_disagreement_deg = 0.0;
  GlobalAlignmentResult chain;
  GlobalAlignment(strict).compute(scan.views, chain);
  ASSERT_TRUE(chain.aligned) << chain.status;
  for (const PoseGraphEdge& e : chain.graph_edges)
    EXPECT_TRUE(chainOrLoop(e, chain)) << e.source << " -> " << e.target << " kept: " << chain.status;
  EXPECT_NE(chain.status.find("disagrees with the graph"), std::string::npos) << chain.status;
  EXPECT_LT(error(chain.poses[14], scan, 14), 0.5) << chain.status;
}

TEST(GlobalAlignment, PoseGraphBlamesTheChainEdgesTheTurntableBendsNotTheLoop) {
  // A drifting box whose view 4 is inconsistent with the turntable: its cloud (and keypoints) tilted by 5 degrees about
  // a line through the object, as ICP in another minimum leaves a view. The turntable prior bends its
  // two chain edges by ~5 degrees with or without the loop edge, so the loop is not to blame: those
  // edges are down-weighted and the loop edge 14 -> 0 is kept (dropping it, as a wrong loop match,
  // would leave the first solve with the chain's drift).
  Scan scan = turntableDriftScan("box", 0.3);
  const Eigen::Vector3d c4 = cloudCentre(*scan.views[4].cloud);
  const Eigen::Isometry3d tilt = Eigen::Translation3d(c4) *
                                 Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()) *
                                 Eigen::Translation3d(-c4);
  ViewCloud::Ptr tilted(new ViewCloud);
  pcl::transformPointCloudWithNormals(*scan.views[4].cloud, *tilted, Eigen::Matrix4f(tilt.matrix().cast<float>()));
  scan.views[4].cloud = tilted;
  auto features = std::make_shared<SiftFeatures>(*scan.views[4].features);  // its keypoints with it
  for (Eigen::Vector3f& x : features->points) x = (tilt.cast<float>() * x).eval();
  scan.views[4].features = features;
  scan.views[4].pose = scan.views[4].pose * tilt.inverse().matrix();
  GlobalAlignmentParameters p;
  p.motion = MotionModel::kTurntable;
  GlobalAlignmentResult result;
  GlobalAlignment(p).compute(scan.views, result);
  ASSERT_TRUE(result.aligned) << result.status;
  EXPECT_NE(result.motion_reason.find("the loop kept"), std::string::npos) << result.motion_reason;
  EXPECT_EQ(result.motion_reason.find("wrong loop match"), std::string::npos) << result.motion_reason;
  bool loop_edge = false;
  for (const PoseGraphEdge& e : result.graph_edges) loop_edge |= e.loop && e.source == 14 && e.target == 0;
  EXPECT_TRUE(loop_edge) << result.status;
  for (int i = 0; i < 15; ++i)
    if (i != 4) EXPECT_LT(error(result.poses[i], scan, i), 0.5) << "view " << i << ": " << result.status;
}

TEST(GlobalAlignment, SiftPairsThatDisagreeWithASurfaceThatFixesThePoseDoNotDecideIt) {
  // A bunny scan with exact poses. The chain edge whose surface fixes the pose best by itself gets SIFT pairs
  // that are not on the surface: 16 keypoints of its target view that, as shading fixed to the light does,
  // turned 3 degrees less than the bunny in its source view. They agree with each other (a RANSAC
  // consensus), so they pull the edge's turn short and make it look certain; the surface-only ICP from that
  // result moves it back far beyond the surface's own uncertainty, so the edge is the surface's, with the
  // turn they disagree on left to the other edges.
  KINECT3D_REQUIRE_SHARED_DATA("meshes/bun_zipper.ply");
  Scan scan = driftingScan(loadMesh(kinect3d_test::sharedData("meshes/bun_zipper.ply")), "y", 0.0);
  int source = -1;
  double best = 0.0;
  for (int i = 1; i < 15; ++i) {
    SiftIcpParameters surface_only;
    surface_only.use_feature_term = false;
    SiftIcp icp(surface_only);
    icp.setInputSource(scan.views[i].cloud);
    icp.setInputTarget(scan.views[i - 1].cloud);
    SiftIcpResult r;
    icp.compute(scan.truth[i - 1].inverse() * scan.truth[i], r);
    if (r.constraint_ratio > best) best = r.constraint_ratio, source = i;
  }
  ASSERT_GE(best, 0.02) << "no pair of views whose surface fixes the pose by itself";
  const int target = source - 1;
  TurntableFit fit;
  TurntableFitter().compute(scan.truth, scan.centre, fit);
  ASSERT_TRUE(fit.valid);
  const SiftFeatures& all = *scan.views[target].features;
  ASSERT_GE(all.size(), 16u);
  auto target_features = std::make_shared<SiftFeatures>();
  target_features->descriptors = cv::Mat(0, all.descriptors.cols, all.descriptors.type());
  target_features->focal_px = all.focal_px;
  for (size_t k = 0; k < all.size() && target_features->size() < 16; k += all.size() / 16) {
    target_features->keypoints.push_back(all.keypoints[k]);
    target_features->descriptors.push_back(all.descriptors.row(static_cast<int>(k)));
    target_features->points.push_back(all.points[k]);
    target_features->incidence.push_back(all.incidence[k]);
  }
  auto source_features = std::make_shared<SiftFeatures>(*target_features);
  source_features->descriptors = target_features->descriptors.clone();
  // target view -> object, turned back by 3 of the turntable's 24 degrees, -> source view
  const Eigen::Matrix4d short_turn =
      scan.truth[source].inverse() * turntablePose(fit.axis, -3.0 * M_PI / 180.0).matrix() * scan.truth[target];
  for (Eigen::Vector3f& x : source_features->points) x = (short_turn.cast<float>() * x.homogeneous()).head<3>();
  scan.views[target].features = target_features;
  scan.views[source].features = source_features;

  auto edgeError = [&](const GlobalAlignmentResult& result) {
    for (const PoseGraphEdge& e : result.graph_edges)
      if (e.source == source && e.target == target) {
        const Eigen::Matrix4d truth = scan.truth[target].inverse() * scan.truth[source];
        return Eigen::AngleAxisd(Eigen::Matrix3d((e.transform * truth.inverse()).topLeftCorner<3, 3>())).angle() *
               180.0 / M_PI;
      }
    return -1.0;
  };
  auto worst = [&](const GlobalAlignmentResult& result) {
    double w = 0.0;
    for (int i = 0; i < 15; ++i) w = std::max(w, error(result.poses[i], scan, i));
    return w;
  };
  GlobalAlignmentParameters off;
  off.posegraph.max_feature_surface_chi2 = 0.0;
  GlobalAlignmentResult kept;
  GlobalAlignment(off).compute(scan.views, kept);
  ASSERT_TRUE(kept.aligned) << kept.status;
  EXPECT_EQ(kept.feature_conflict_edges, 0);
  // Without the check the edge keeps the pairs' short turn (measured: 2.9 deg) and so do the poses (2.2).
  EXPECT_GT(edgeError(kept), 2.0) << "edge " << source << " -> " << target << ": " << kept.status;
  EXPECT_GT(worst(kept), 1.5) << kept.status;

  GlobalAlignmentResult result;
  GlobalAlignment().compute(scan.views, result);
  ASSERT_TRUE(result.aligned) << result.status;
  EXPECT_EQ(result.feature_conflict_edges, 1) << result.status;
  EXPECT_NE(result.status.find("SIFT pairs disagree with their surface"), std::string::npos) << result.status;
  const double edge = edgeError(result);
  EXPECT_GE(edge, 0.0) << "no edge " << source << " -> " << target << ": " << result.status;
  EXPECT_LT(edge, 1.0) << result.status;
  EXPECT_LT(worst(result), 1.0) << result.status;  // measured 0.77
}
