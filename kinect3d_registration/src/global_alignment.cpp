#include "kinect3d_registration/global_alignment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include <pcl/common/centroid.h>
#include <pcl/common/transforms.h>
#include <Eigen/Geometry>

#include "kinect3d_capture/error.h"
#include "kinect3d_registration/fpfh_registration.h"
#include "kinect3d_registration/nearest_neighbour_search.h"

namespace kinect3d {

namespace {

double rotationDeg(const Eigen::Matrix4d& t) {
  return Eigen::AngleAxisd(Eigen::Matrix3d(t.block<3, 3>(0, 0))).angle() * 180.0 / M_PI;
}

}  // namespace

Eigen::Matrix4d GlobalAlignment::interpolate(const Eigen::Matrix4d& correction, double w) {
  const Eigen::Quaterniond q(Eigen::Matrix3d(correction.block<3, 3>(0, 0)));
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.block<3, 3>(0, 0) = Eigen::Quaterniond::Identity().slerp(w, q.normalized()).toRotationMatrix();
  out.block<3, 1>(0, 3) = w * correction.block<3, 1>(0, 3);
  return out;
}

std::vector<double> GlobalAlignment::loopWeights(const std::vector<Eigen::Matrix4d>& poses,
                                                 const std::vector<bool>& registered, int start, int end) {
  const int n = static_cast<int>(poses.size());
  std::vector<double> path(n, 0.0);  // d(v_s, v_i), carried over views that are not vertices
  int last = start;
  for (int i = start + 1; i <= end && i < n; ++i) {
    path[i] = path[i - 1];
    if (!registered[i] && i != end) continue;
    path[i] = path[last] + (poses[i].block<3, 1>(0, 3) - poses[last].block<3, 1>(0, 3)).norm();  // c_last,i
    last = i;
  }
  std::vector<double> w(n, 0.0);
  const double total = end < n ? path[end] : 0.0;
  for (int i = 0; i < n; ++i) {
    if (i <= start) continue;
    if (i >= end) {
      w[i] = 1.0;
    } else {
      // Cameras that did not move (a degenerate loop) share the correction by their place in the scan.
      w[i] = total > 1e-9 ? path[i] / total : static_cast<double>(i - start) / (end - start);
    }
  }
  return w;
}

void GlobalAlignment::computeElch(const std::vector<AlignmentView>& views, GlobalAlignmentResult& result) const {
  const auto t0 = std::chrono::steady_clock::now();
  result = GlobalAlignmentResult();
  const int n = static_cast<int>(views.size());
  std::vector<Eigen::Matrix4d> poses(n);
  std::vector<bool> registered(n);
  std::vector<ViewCloud::ConstPtr> in_object(n);
  for (int i = 0; i < n; ++i) {
    poses[i] = views[i].pose;
    registered[i] = views[i].registered && views[i].cloud && !views[i].cloud->empty();
    if (!registered[i]) continue;
    ViewCloud::Ptr moved(new ViewCloud);
    pcl::transformPointCloudWithNormals(*views[i].cloud, *moved, Eigen::Matrix4f(poses[i].cast<float>()));
    in_object[i] = moved;
  }
  result.poses = poses;
  auto finish = [&](const std::string& status) {
    result.status = status;
    result.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };

  Eigen::MatrixXd fractions;
  LoopClosureDetector(parameters_.loop).detect(in_object, result.loop, &fractions);
  if (!result.loop.found) {
    std::ostringstream why;
    why << "no loop closure among " << n << " views (no pair at least "
        << std::ceil(parameters_.loop.min_loop_fraction * n) << " views apart overlaps more than "
        << parameters_.loop.min_overlap << " with a rising overlap); poses left as registered";
    return finish(why.str());
  }
  const int s = result.loop.start, e = result.loop.end;
  result.start_view = views[s].view_id;
  result.end_view = views[e].view_id;

  // The SIFT pairs of the loop edge (end -> start, each in its own optical frame), when both views have colour.
  std::vector<Eigen::Vector3f> feature_source, feature_target;
  std::vector<double> feature_sigma;
  const auto& fs = views[s].features;
  const auto& fe = views[e].features;
  if (fs && fe && fs->size() > 0 && fe->size() > 0) {
    const SiftFeatureMatcher matcher(parameters_.sift);
    FeatureMatches matches;
    matcher.match(*fe, *fs, matches);
    RigidRansacResult ransac;
    if (matches.size() >= 3)
      RigidRansac(parameters_.ransac).compute(matches.source, matches.target, matches.sigma, ransac);
    const Eigen::Matrix4d current = poses[s].inverse() * poses[e];
    // Only pairs that agree with the registered poses to within the correction bound: the loop pair of a
    // symmetric object can match its mirror image as well as the truth.
    if (ransac.success && static_cast<int>(ransac.inliers.size()) >= parameters_.min_sift_inliers &&
        rotationDeg(ransac.transform.inverse() * current) <= parameters_.max_correction_deg) {
      for (int k : ransac.inliers) {
        feature_source.push_back(matches.source[k]);
        feature_target.push_back(matches.target[k]);
        feature_sigma.push_back(matches.sigma[k]);
      }
      result.sift_inliers = static_cast<int>(ransac.inliers.size());
    }
  }

  SiftIcpParameters icp_parameters = parameters_.icp;
  icp_parameters.use_feature_term = !feature_source.empty();
  SiftIcp icp(icp_parameters);
  icp.setInputSource(views[e].cloud);
  icp.setInputTarget(views[s].cloud);
  if (!feature_source.empty()) icp.setFeaturePairs(feature_source, feature_target, feature_sigma);

  Eigen::Vector4d end_centroid;
  pcl::compute3DCentroid(*in_object[e], end_centroid);
  end_centroid(3) = 1.0;
  Eigen::Matrix4d total = Eigen::Matrix4d::Identity();
  for (int round = 1; round <= parameters_.max_iterations; ++round) {
    SiftIcpResult fine;
    icp.compute(poses[s].inverse() * poses[e], fine);
    if (round == 1) result.fitness = fine.fitness, result.rmse = fine.rmse;
    if (fine.fitness < parameters_.min_fitness || fine.rmse > parameters_.max_rmse) {
      std::ostringstream why;
      why << "loop closure " << result.start_view << " <-> " << result.end_view << " (overlap " << result.loop.overlap
          << ") did not register: fitness " << fine.fitness << " (min " << parameters_.min_fitness << "), rmse "
          << fine.rmse * 1000 << " mm (max " << parameters_.max_rmse * 1000 << ")";
      if (round == 1) return finish(why.str() + "; poses left as registered");
      break;  // later rounds: keep what the earlier rounds corrected
    }
    const Eigen::Matrix4d delta = poses[s] * fine.transform * poses[e].inverse();  // Delta X
    const Eigen::Matrix4d candidate = delta * total;
    // The displacement the correction gives the object (at the end view's centroid), not its translation,
    // which a turn about the object frame's origin - the first camera, ~1 m away - inflates.
    const double displacement = (candidate * end_centroid - end_centroid).head<3>().norm();
    if (rotationDeg(candidate) > parameters_.max_correction_deg ||
        displacement > parameters_.max_correction_translation) {
      std::ostringstream why;
      why << "loop closure " << result.start_view << " <-> " << result.end_view << " asks for a correction of "
          << rotationDeg(candidate) << " deg, " << displacement * 1000 << " mm (max " << parameters_.max_correction_deg
          << " deg, " << parameters_.max_correction_translation * 1000 << " mm): not drift, a wrong loop match";
      if (round == 1) return finish(why.str() + "; poses left as registered");
      break;
    }
    // Each round re-registers the loop from the corrected poses; a round asking for more than the one
    // before is ICP wandering between near-equal minima, not convergence: stop with what was corrected.
    if (!result.correction_deg.empty() && rotationDeg(delta) > result.correction_deg.back()) break;
    const std::vector<double> w = loopWeights(poses, registered, s, e);
    for (int i = 0; i < n; ++i) poses[i] = interpolate(delta, w[i]) * poses[i];  // Eq. 3.4
    total = candidate;
    result.iterations = round;
    result.aligned = true;
    result.correction_deg.push_back(rotationDeg(delta));
    if (rotationDeg(delta) < parameters_.rotation_tolerance_deg &&
        delta.block<3, 1>(0, 3).norm() < parameters_.translation_tolerance) {
      result.converged = true;
      break;
    }
  }
  result.poses = poses;
  result.correction = total;
  std::ostringstream status;
  status << "ok: loop " << result.start_view << " <-> " << result.end_view << " (overlap " << result.loop.overlap
         << ", " << result.sift_inliers << " SIFT pairs), correction " << rotationDeg(total) << " deg, "
         << (total * end_centroid - end_centroid).head<3>().norm() * 1000 << " mm at the object in "
         << result.iterations << " rounds" << (result.converged ? "" : " (not converged)");
  finish(status.str());
}

GlobalMethod parseGlobalMethod(const std::string& name) {
  if (name == "none") return GlobalMethod::kNone;
  if (name == "elch") return GlobalMethod::kElch;
  if (name == "posegraph") return GlobalMethod::kPoseGraph;
  throw InputError("global alignment method '" + name + "' is not one of none, elch, posegraph");
}

MotionModel parseMotionModel(const std::string& name) {
  if (name == "auto") return MotionModel::kAuto;
  if (name == "turntable") return MotionModel::kTurntable;
  if (name == "free") return MotionModel::kFree;
  throw InputError("motion model '" + name + "' is not one of auto, turntable, free");
}

std::string toString(GlobalMethod method) {
  switch (method) {
    case GlobalMethod::kNone:
      return "none";
    case GlobalMethod::kElch:
      return "elch";
    case GlobalMethod::kPoseGraph:
      return "posegraph";
  }
  return "?";
}

std::string toString(MotionModel motion) {
  switch (motion) {
    case MotionModel::kAuto:
      return "auto";
    case MotionModel::kTurntable:
      return "turntable";
    case MotionModel::kFree:
      return "free";
  }
  return "?";
}

std::string toString(ViewPoseStatus status) {
  switch (status) {
    case ViewPoseStatus::kRegistered:
      return "registered";
    case ViewPoseStatus::kRecovered:
      return "recovered";
    case ViewPoseStatus::kFromStep:
      return "from step";
    case ViewPoseStatus::kUndetermined:
      return "angle undetermined";
    case ViewPoseStatus::kFailed:
      return "failed";
  }
  return "?";
}

void GlobalAlignment::compute(const std::vector<AlignmentView>& views, GlobalAlignmentResult& result) const {
  if (parameters_.method == GlobalMethod::kPoseGraph) return computePoseGraph(views, result);
  if (parameters_.method == GlobalMethod::kElch) {
    computeElch(views, result);
  } else {
    result = GlobalAlignmentResult();
    for (const AlignmentView& v : views) result.poses.push_back(v.pose);
    result.status = "global alignment off (method none): poses left as registered";
  }
  for (const AlignmentView& v : views) {
    const bool ok = v.registered && v.cloud && !v.cloud->empty();
    result.view_status.push_back(ok ? ViewPoseStatus::kRegistered : ViewPoseStatus::kFailed);
    result.view_message.push_back(ok ? "" : "failed pairwise registration");
  }
}

namespace {

/// One registered pair of the graph, or why it is not one.
struct PairOutcome {
  bool ok = false;
  bool degenerate = false;  ///< Registered, but one motion is left free (Eq. D1 below the minimum).
  /// The SIFT pairs disagreed with a surface that fixes the pose by itself (max_feature_surface_chi2):
  /// the surface's result, without information along the motion they disagree on (conflict_motion).
  bool feature_conflict = false;
  double feature_surface_chi2 = 0.0;
  Eigen::Matrix<double, 6, 1> conflict_motion = Eigen::Matrix<double, 6, 1>::Zero();
  PoseGraphEdge edge;
  MultiViewPair pair;  ///< The pair with its SIFT pairs, for the multi-view refinement.
  SiftIcpResult icp;
  int sift_inliers = 0;
  std::string why;
};

Eigen::Vector3d cloudCentroid(const ViewCloud& cloud) {
  Eigen::Vector4d c;
  pcl::compute3DCentroid(cloud, c);
  return c.head<3>();
}

double relativeAngleDeg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) { return rotationDeg(a.inverse() * b); }

}  // namespace

void GlobalAlignment::computePoseGraph(const std::vector<AlignmentView>& views, GlobalAlignmentResult& result) const {
  const auto t0 = std::chrono::steady_clock::now();
  const GlobalAlignmentParameters& P = parameters_;
  const PoseGraphAlignmentParameters& G = P.posegraph;
  const int n = static_cast<int>(views.size());

  auto mark = t0;
  auto phase = [&](const std::string& name) {
    const auto now = std::chrono::steady_clock::now();
    result.phase_milliseconds[name] += std::chrono::duration<double, std::milli>(now - mark).count();
    mark = now;
  };
  result = GlobalAlignmentResult();
  std::vector<Eigen::Matrix4d> poses;
  for (const AlignmentView& v : views) poses.push_back(v.pose);
  {
    // Algorithm 3.1's loop pair, at the pairwise poses.
    std::vector<ViewCloud::ConstPtr> in_object(n);
    for (int i = 0; i < n; ++i) {
      if (!views[i].registered || !views[i].cloud || views[i].cloud->empty()) continue;
      ViewCloud::Ptr moved(new ViewCloud);
      pcl::transformPointCloudWithNormals(*views[i].cloud, *moved, Eigen::Matrix4f(poses[i].cast<float>()));
      in_object[i] = moved;
    }
    LoopClosureDetector(P.loop).detect(in_object, result.loop);
    if (result.loop.found) {
      result.start_view = views[result.loop.start].view_id;
      result.end_view = views[result.loop.end].view_id;
    }
  }
  result.poses = poses;
  phase("loop detection");
  result.view_status.assign(n, ViewPoseStatus::kFailed);
  result.view_message.assign(n, "failed pairwise registration");
  auto finish = [&](const std::string& status) {
    result.poses = poses;
    result.status = status;
    result.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };

  std::vector<char> active(n, 0);
  std::vector<ViewCloud::Ptr> sampled(n);  // for overlaps: each view's cloud, downsampled, own frame
  // KD-trees built once per view and shared by every edge and overlap that touches it (each view is in
  // up to 2 (k + 1) edges and as many overlap tests): over the view's cloud (the ICP's target) and over
  // its downsampled cloud (overlaps).
  std::vector<NearestNeighbourSearch::ConstPtr> cloud_search(n), sampled_search(n);
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < n; ++i) {
    if (!views[i].cloud || views[i].cloud->empty()) continue;
    sampled[i].reset(new ViewCloud);
    voxelDownsample(*views[i].cloud, P.loop.voxel_size, *sampled[i]);
    sampled_search[i] = std::make_shared<const NearestNeighbourSearch>(*sampled[i]);
    cloud_search[i] = std::make_shared<const NearestNeighbourSearch>(*views[i].cloud);
  }
  int fixed = -1;
  for (int i = 0; i < n; ++i) {
    if (!views[i].cloud || views[i].cloud->empty()) continue;
    if (!views[i].registered) continue;
    active[i] = 1;
    result.view_status[i] = ViewPoseStatus::kRegistered;
    result.view_message[i].clear();
    if (fixed < 0) fixed = i;
  }
  if (fixed < 0) {
    for (int i = 0; i < n; ++i) result.view_message[i] = "failed pairwise registration; no view of the scan registered";
    return finish("no registered view: poses left as they were");
  }
  // The object's centre: the mean of the registered views' centroids in the object frame.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int registered_count = 0;
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    centre += (poses[i] * cloudCentroid(*views[i].cloud).homogeneous()).head<3>();
    ++registered_count;
  }
  centre /= registered_count;

  // 1. The motion model.
  TurntableFit fit;
  std::vector<int> fit_index;
  {
    std::vector<Eigen::Matrix4d> registered_poses;
    for (int i = 0; i < n; ++i)
      if (active[i]) registered_poses.push_back(poses[i]), fit_index.push_back(i);
    if (P.motion != MotionModel::kFree) TurntableFitter(G.turntable).compute(registered_poses, centre, fit);
  }
  PoseGraphTurntable turntable;
  turntable.centre = centre;
  turntable.angles.assign(n, 0.0);
  turntable.scan_index.resize(n);
  for (int i = 0; i < n; ++i) turntable.scan_index[i] = static_cast<int>(views[i].view_id);
  const double step = P.turntable_step_deg * M_PI / 180.0;
  bool step_axis_only = false;  // the axis came from the object's symmetry, not from registered poses
  if (P.motion == MotionModel::kFree) {
    result.motion_reason = "free (as asked)";
  } else if (fit.valid && (fit.is_turntable || P.motion == MotionModel::kTurntable)) {
    turntable.enabled = true;
    turntable.axis = fit.axis;
    for (size_t k = 0; k < fit_index.size(); ++k) turntable.angles[fit_index[k]] = fit.angles[k];
    result.motion_reason = (P.motion == MotionModel::kAuto ? "auto -> " : "") + fit.reason;
  } else if (P.motion == MotionModel::kTurntable && step > 0) {
    // Too few registered views for an axis (an untextured object): a surface of revolution turns about
    // its own axis; with a known step that fixes every pose the geometry can tell.
    TurntableAxis axis;
    double ratio = 1.0;
    ViewCloud::Ptr moved(new ViewCloud);
    pcl::transformPointCloudWithNormals(*views[fixed].cloud, *moved, Eigen::Matrix4f(poses[fixed].cast<float>()));
    if (symmetryAxis(*moved, axis, 0.1, &ratio)) {
      turntable.enabled = true;
      step_axis_only = true;
      turntable.axis = axis;
      std::ostringstream why;
      why << "turntable: " << fit.reason << "; the axis is the object's axis of symmetry (eigenvalue ratio " << ratio
          << ")";
      result.motion_reason = why.str();
    } else {
      std::ostringstream why;
      why << "free: " << fit.reason << ", and the object has no axis of symmetry to turn about (eigenvalue ratio "
          << ratio << ")";
      result.motion_reason = why.str();
    }
  } else {
    result.motion_reason = std::string(P.motion == MotionModel::kAuto ? "auto -> free: " : "free: ") + fit.reason;
  }
  result.motion_used = turntable.enabled ? MotionModel::kTurntable : MotionModel::kFree;
  if (turntable.enabled && step > 0) {
    turntable.known_step = true;
    turntable.step = step;
  }

  // 2. Edges.
  SiftIcpParameters icp_parameters = P.icp;
  icp_parameters.max_source_points = G.max_source_points;
  icp_parameters.max_iterations = G.max_edge_iterations;
  const SiftFeatureMatcher matcher(P.sift);
  const LoopClosureDetector overlap(P.loop);
  // Registers view i (source) against view j (target) from `initial` (i -> j). `global`: the pair may be
  // far from `initial` (the loop pair after drift), so SIFT + RANSAC over all matches, or FPFH, give the
  // start; otherwise matches are guided by `initial`.
  // allow_degenerate: an edge between two registered views that leaves one motion free (the spin of a
  // symmetric surface) still fixes the other five; its information loses that motion (below).
  auto registerPair = [&](int i, int j, const Eigen::Matrix4d& initial, bool global, bool allow_degenerate) {
    PairOutcome out;
    std::vector<Eigen::Matrix4d> starts;
    std::vector<Eigen::Vector3f> fs, ft;
    std::vector<double> fsigma;
    const auto& fi = views[i].features;
    const auto& fj = views[j].features;
    if (fi && fj && fi->size() > 0 && fj->size() > 0) {
      FeatureMatches matches;
      if (global)
        matcher.match(*fi, *fj, matches);
      else
        matcher.matchGuided(*fi, *fj, initial, matches);
      RigidRansacResult ransac;
      if (matches.size() >= 3) RigidRansac(P.ransac).compute(matches.source, matches.target, matches.sigma, ransac);
      if (ransac.success && static_cast<int>(ransac.inliers.size()) >= P.min_sift_inliers) {
        for (int k : ransac.inliers) {
          fs.push_back(matches.source[k]);
          ft.push_back(matches.target[k]);
          fsigma.push_back(matches.sigma[k]);
        }
        out.sift_inliers = static_cast<int>(ransac.inliers.size());
        starts.push_back(ransac.transform);
      }
    }
    if (starts.empty() || !global) starts.push_back(initial);
    if (global && out.sift_inliers == 0) {
      FpfhRegistrationResult fpfh;
      FpfhRegistration(P.fpfh).compute(*views[i].cloud, *views[j].cloud, fpfh);
      if (fpfh.success) starts.push_back(fpfh.transform);
    }
    SiftIcpParameters ip = icp_parameters;
    ip.use_feature_term = !fs.empty();
    SiftIcp icp(ip);
    icp.setInputSource(views[i].cloud);
    icp.setInputTarget(views[j].cloud, cloud_search[j]);
    if (!fs.empty()) icp.setFeaturePairs(fs, ft, fsigma);
    bool have = false;
    for (const Eigen::Matrix4d& start : starts) {
      SiftIcpResult r;
      icp.compute(start, r);
      if (!have || r.fitness > out.icp.fitness + 0.02 ||
          (r.fitness > out.icp.fitness - 0.02 && r.rmse < out.icp.rmse)) {
        out.icp = r;
        have = true;
      }
    }
    // The SIFT pairs against the surface alone (max_feature_surface_chi2): the surface-only ICP from the
    // result, its move x (about its Hessian's centre, as an edge's residual) weighed by its information.
    // Edges that may leave a motion free only (chain and neighbour edges): a loop or second-chance edge has no
    // such fallback, and refusing it would cost the loop closure on a surface whose spin is nearly free (a
    // textured cylinder's loop pair: its surface-only ICP spun it to chi^2 199 at a constraint just above
    // the minimum).
    if (allow_degenerate && !fs.empty() && G.max_feature_surface_chi2 > 0.0) {
      SiftIcpParameters sp = icp_parameters;
      sp.use_feature_term = false;
      SiftIcp surface_icp(sp);
      surface_icp.setInputSource(views[i].cloud);
      surface_icp.setInputTarget(views[j].cloud, cloud_search[j]);
      SiftIcpResult surface;
      surface_icp.compute(out.icp.transform, surface);
      if (surface.constraint_ratio >= G.min_constraint_ratio && surface.fitness >= P.min_fitness &&
          surface.rmse <= P.max_rmse) {
        const Eigen::Matrix4d move = surface.transform * out.icp.transform.inverse();
        const Eigen::Matrix3d rotation = move.topLeftCorner<3, 3>();
        const Eigen::AngleAxisd turn(rotation);
        const Eigen::Vector3d& c = surface.hessian_centre;
        Eigen::Matrix<double, 6, 1> x;
        x << turn.angle() * turn.axis(), rotation * c + move.block<3, 1>(0, 3) - c;
        const double sigma = std::max(G.min_sigma, surface.rmse);
        out.feature_surface_chi2 = x.dot(surface.hessian * x) * G.effective_samples / (sigma * sigma);
        if (out.feature_surface_chi2 > G.max_feature_surface_chi2) {
          out.feature_conflict = true;
          out.conflict_motion = x;
          out.icp = surface;
          out.sift_inliers = 0;
          fs.clear();
          ft.clear();
          fsigma.clear();
        }
      }
    }
    const SiftIcpResult& r = out.icp;
    std::ostringstream why;
    const bool constrained = r.constraint_ratio >= G.min_constraint_ratio || r.feature_inliers >= P.min_sift_inliers;
    if (r.fitness < P.min_fitness || r.rmse > P.max_rmse) {
      why << "fitness " << r.fitness << " (min " << P.min_fitness << "), rmse " << r.rmse * 1000 << " mm (max "
          << P.max_rmse * 1000 << ")";
    } else if (!constrained && allow_degenerate) {
      out.ok = true;
      out.degenerate = true;
    } else if (!constrained) {
      why << "constraint " << r.constraint_ratio << " < " << G.min_constraint_ratio << " with " << r.feature_inliers
          << " SIFT pairs: the angle is undetermined (a symmetric, untextured surface)";
    } else {
      out.ok = true;
    }
    out.why = why.str();
    if (!out.ok) return out;
    out.edge.source = i;
    out.edge.target = j;
    out.edge.transform = r.transform;
    out.edge.centre = r.hessian_centre;
    const double sigma = std::max(G.min_sigma, r.rmse);
    out.edge.information = r.hessian * (G.effective_samples / (sigma * sigma));
    // Lambda' = Lambda - (Lambda m)(Lambda m)^T / (m^T Lambda m): motion m becomes free, the rest keeps its
    // information.
    auto leaveFree = [&out](const Eigen::Matrix<double, 6, 1>& m) {
      const Eigen::Matrix<double, 6, 1> lm = out.edge.information * m;
      const double mlm = m.dot(lm);
      if (mlm > 0) out.edge.information -= lm * lm.transpose() / mlm;
    };
    out.pair.source = i;
    out.pair.target = j;
    out.pair.feature_source = fs;
    out.pair.feature_target = ft;
    out.pair.feature_sigma = fsigma;
    if (out.degenerate) {
      out.pair.free_motion = r.weakest_motion;
      out.pair.free_centre = r.hessian_centre;
      leaveFree(r.weakest_motion);  // Eq. D1's motion
    }
    if (out.feature_conflict) {
      // Which of the two measurements is right along the motion they disagree on is for the other edges to
      // say: that motion is left free, as a degenerate edge's (the surface keeps the rest).
      leaveFree(out.conflict_motion);
    }
    return out;
  };
  // Mutual overlap of two views at the relative pose `source_to_target` (f of Algorithm 3.1 both ways).
  // Each way against the view's own tree: j's points are moved into i's frame instead of building a tree
  // over i's moved points (the fraction compares distances and normals, which the motion keeps).
  auto mutualOverlap = [&](int i, int j, const Eigen::Matrix4d& source_to_target) {
    ViewCloud i_in_j, j_in_i;
    pcl::transformPointCloudWithNormals(*sampled[i], i_in_j, Eigen::Matrix4f(source_to_target.cast<float>()));
    pcl::transformPointCloudWithNormals(*sampled[j], j_in_i, Eigen::Matrix4f(source_to_target.inverse().cast<float>()));
    return std::min(overlap.overlapFraction(i_in_j, *sampled[j], *sampled_search[j]),
                    overlap.overlapFraction(j_in_i, *sampled[i], *sampled_search[i]));
  };

  std::vector<PoseGraphEdge> edges;
  // (source, target) -> the pair with its SIFT pairs, kept only when the refinement will use it.
  std::map<std::pair<int, int>, MultiViewPair> edge_pairs;
  std::set<std::pair<int, int>> joined;
  int rejected_pairs = 0;
  std::string first_rejection, first_conflict;
  // Edges whose SIFT pairs disagreed with their surface (max_feature_surface_chi2), with the turn (degrees)
  // between the two.
  std::vector<std::pair<PoseGraphEdge, double>> conflicts;
  auto noteConflict = [&](const PairOutcome& o) {
    if (!o.ok || !o.feature_conflict) return;
    conflicts.emplace_back(o.edge, o.conflict_motion.head<3>().norm() * 180.0 / M_PI);
    ++result.feature_conflict_edges;
    if (first_conflict.empty()) {
      std::ostringstream what;
      what << "view " << views[o.edge.source].view_id << " against " << views[o.edge.target].view_id << ", chi^2 "
           << o.feature_surface_chi2;
      first_conflict = what.str();
    }
  };
  // verify: the pair must agree with the current poses to within max_edge_disagreement_deg, plus, when it
  // spans (in scanning order) edges whose SIFT pairs disagreed with their surface, the turns they disagreed
  // by: the current poses know those edges' turns no better.
  auto allowedDisagreement = [&](int i, int j) {
    double allowed = G.max_edge_disagreement_deg;
    for (const auto& [e, turn] : conflicts)
      if (std::min(i, j) <= std::min(e.source, e.target) && std::max(i, j) >= std::max(e.source, e.target))
        allowed += turn;
    return allowed;
  };
  auto addEdges = [&](const std::vector<std::pair<int, int>>& pairs, bool global, bool loop, bool verify) {
    std::vector<PairOutcome> outcomes(pairs.size());
#pragma omp parallel for schedule(dynamic)
    for (int k = 0; k < static_cast<int>(pairs.size()); ++k) {
      const int i = pairs[k].first, j = pairs[k].second;
      const Eigen::Matrix4d current = poses[j].inverse() * poses[i];
      outcomes[k] = registerPair(i, j, current, global, !loop);
      if (outcomes[k].ok && loop && mutualOverlap(i, j, outcomes[k].icp.transform) < G.min_loop_overlap) {
        outcomes[k].ok = false;
        outcomes[k].why = "mutual overlap below the loop edge's minimum";
      }
      const double disagreement = rotationDeg(outcomes[k].icp.transform.inverse() * current);
      const double allowed = verify ? allowedDisagreement(i, j) : 0.0;
      if (outcomes[k].ok && verify && disagreement > allowed) {
        outcomes[k].ok = false;
        std::ostringstream why;
        why << "disagrees with the graph by " << disagreement << " deg (max " << allowed << ")";
        outcomes[k].why = why.str();
      }
    }
    int added = 0;
    for (size_t k = 0; k < pairs.size(); ++k) {
      joined.insert(std::minmax(pairs[k].first, pairs[k].second));
      noteConflict(outcomes[k]);
      if (!outcomes[k].ok) {
        ++rejected_pairs;
        if (first_rejection.empty())
          first_rejection = "view " + std::to_string(views[pairs[k].first].view_id) + " against " +
                            std::to_string(views[pairs[k].second].view_id) + ": " + outcomes[k].why;
        continue;
      }
      outcomes[k].edge.loop = loop;
      edges.push_back(outcomes[k].edge);
      if (G.refine_views) edge_pairs[{outcomes[k].edge.source, outcomes[k].edge.target}] = outcomes[k].pair;
      ++added;
    }
    return added;
  };
  PoseGraphSummary summary;
  // robust = false: least squares. The first solve closes the loop from drifted poses, where the robust
  // loss would take the (verified) loop edge for the outlier: the chain's bias is in every edge, and a
  // loss that caps each edge's cost prefers leaving one edge far off to moving every edge a little.
  auto solve = [&](bool robust) {
    if (edges.empty() && !turntable.enabled) return;
    PoseGraphParameters gp = G.graph;
    if (!robust) gp.loss = RobustLoss::kNone;
    PoseGraphOptimizer(gp).optimize(poses, active, edges, fixed, turntable.enabled ? &turntable : nullptr, summary);
  };

  // Nothing registered but the first view, the axis from the object's symmetry and a known step: every
  // view is placed by the step and joins the graph, whose edges (each view against the one before, and
  // the last against the first) fix what the surface can tell - all but the spin about the axis, which
  // their information leaves free - so the axis is refined by the whole scan and the step sets the spin.
  std::vector<char> placed_by_step(n, 0);
  if (step_axis_only) {
    for (int i = 0; i < n; ++i) {
      if (active[i] || !views[i].cloud || views[i].cloud->empty()) continue;
      turntable.angles[i] = turntable.angles[fixed] + step * (turntable.scan_index[i] - turntable.scan_index[fixed]);
      poses[i] = turntablePose(turntable.axis, turntable.angles[i]);
      active[i] = 1;
      placed_by_step[i] = 1;
    }
  }
  // Chain edges: each registered view against the registered view before it.
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0, previous = -1; i < n; ++i) {
    if (!active[i]) continue;
    if (previous >= 0) pairs.emplace_back(i, previous);
    previous = i;
  }
  phase("setup");
  if (step_axis_only) {
    int first = -1, last = -1;
    for (int i = 0; i < n; ++i)
      if (active[i]) {
        if (first < 0) first = i;
        last = i;
      }
    if (last > first + 1) pairs.emplace_back(last, first);
  }
  addEdges(pairs, false, false, false);
  phase("chain edges");
  // The loop edge of Algorithm 3.1, registered from scratch and checked by its geometry.
  if (result.loop.found && active[result.loop.start] && active[result.loop.end] &&
      !joined.count(std::minmax(result.loop.start, result.loop.end)))
    result.loop_edges += addEdges({{result.loop.end, result.loop.start}}, true, true, false);
  phase("loop edge");
  // A chain edge whose SIFT pairs disagreed with its surface leaves the motion they disagree on free. With a
  // loop edge the loop fixes it; without one the first solve would take it from the pairwise poses, the very
  // ones the SIFT pairs made: the graph starts from the chain edges instead (each view where its chain edge
  // puts it against the one before, the surface's word where they disagreed), and the neighbour edges,
  // verified against that start, have the last word.
  if (!conflicts.empty() && result.loop_edges == 0 && !step_axis_only) {
    std::map<int, const PoseGraphEdge*> chain;
    for (const PoseGraphEdge& e : edges) chain[e.source] = &e;  // only chain edges so far
    const std::vector<Eigen::Matrix4d> pairwise = poses;
    for (int i = 0, previous = -1; i < n; ++i) {
      if (!active[i]) continue;
      if (previous >= 0) {
        const auto it = chain.find(i);
        poses[i] = it != chain.end() && it->second->target == previous
                       ? Eigen::Matrix4d(poses[previous] * it->second->transform)
                       : Eigen::Matrix4d(poses[previous] * pairwise[previous].inverse() * pairwise[i]);
      }
      previous = i;
    }
    if (turntable.enabled) {
      TurntableFit refit;
      std::vector<Eigen::Matrix4d> registered_poses;
      for (int i : fit_index) registered_poses.push_back(poses[i]);
      TurntableFitter(G.turntable).compute(registered_poses, centre, refit);
      if (refit.valid) {
        turntable.axis = refit.axis;
        for (size_t k = 0; k < fit_index.size(); ++k) turntable.angles[fit_index[k]] = refit.angles[k];
      }
    }
  }
  // The thesis' SLERP distribution (eqs. 3.3-3.4) of the loop edge's correction is the graph's start.
  if (result.loop_edges > 0) {
    const PoseGraphEdge& loop = edges.back();
    const int s = loop.target, e = loop.source;
    const Eigen::Matrix4d delta = poses[s] * loop.transform * poses[e].inverse();  // Delta X
    std::vector<bool> registered(n);
    for (int i = 0; i < n; ++i) registered[i] = active[i];
    const std::vector<double> w = loopWeights(poses, registered, s, e);
    for (int i = 0; i < n; ++i) poses[i] = interpolate(delta, w[i]) * poses[i];
    if (turntable.enabled) {
      TurntableFit refit;
      std::vector<Eigen::Matrix4d> registered_poses;
      for (int i : fit_index) registered_poses.push_back(poses[i]);
      TurntableFitter(G.turntable).compute(registered_poses, centre, refit);
      if (refit.valid && !step_axis_only) {
        turntable.axis = refit.axis;
        for (size_t k = 0; k < fit_index.size(); ++k) turntable.angles[fit_index[k]] = refit.angles[k];
      }
    }
    result.correction = delta;
    result.correction_deg.push_back(rotationDeg(delta));
  }
  {
    const std::vector<Eigen::Matrix4d> before = poses;
    const PoseGraphTurntable turntable_before = turntable;
    // How far the solved poses bend each edge (rotation, degrees; loop edges 0).
    auto bends = [&]() {
      std::vector<double> bend(edges.size(), 0.0);
      for (size_t k = 0; k < edges.size(); ++k)
        if (!edges[k].loop)
          bend[k] = PoseGraphOptimizer::edgeResidual(edges[k], poses[edges[k].source], poses[edges[k].target])
                        .head<3>()
                        .norm() *
                    180.0 / M_PI;
      return bend;
    };
    auto worstOf = [&](const std::vector<double>& bend, const std::vector<char>& skip) {
      double worst = 0.0;
      for (size_t k = 0; k < bend.size(); ++k)
        if (skip.empty() || !skip[k]) worst = std::max(worst, bend[k]);
      return worst;
    };
    solve(false);
    // Drift is spread over many edges; a loop edge that needs one edge bent beyond any registration
    // error is a wrong loop match (a symmetric object matched round): drop it and solve without. But a
    // wrong chain edge (ICP in another minimum, the SIFT pairs agreeing) is bent as well, by the
    // turntable prior rather than by the loop: whether the loop is to blame is asked by solving
    // without it. Chain edges bent beyond the limit without the loop are the wrong ones: they are
    // down-weighted (kept, so the graph stays connected) and the loop stays when the others then bend
    // less than the limit.
    const std::vector<double> bend = bends();
    if (result.loop_edges > 0 && worstOf(bend, {}) > G.max_edge_bend_deg) {
      std::vector<PoseGraphEdge> all_edges = edges;
      std::ostringstream why;
      why << "loop edge " << result.start_view << " <-> " << result.end_view << " bends an edge by "
          << worstOf(bend, {}) << " deg (max " << G.max_edge_bend_deg << ")";
      edges.erase(std::remove_if(edges.begin(), edges.end(), [](const PoseGraphEdge& e) { return e.loop; }),
                  edges.end());
      poses = before;
      turntable = turntable_before;
      solve(false);
      const std::vector<double> bend_without = bends();
      const std::vector<Eigen::Matrix4d> without_loop = poses;
      const PoseGraphTurntable turntable_without = turntable;
      const PoseGraphSummary summary_without = summary;
      // Chain edges (all_edges minus the loop, in the same order as edges now) bent without the loop.
      std::vector<char> wrong(all_edges.size(), 0);
      std::ostringstream wrong_list;
      int wrong_count = 0;
      for (size_t k = 0, m = 0; k < all_edges.size(); ++k) {
        if (all_edges[k].loop) continue;
        if (bend_without[m] > G.max_edge_bend_deg) {
          wrong[k] = 1;
          wrong_list << (wrong_count++ ? ", " : "") << views[all_edges[k].source].view_id << " -> "
                     << views[all_edges[k].target].view_id << " (" << bend_without[m] << " deg)";
        }
        ++m;
      }
      bool keep_loop = false;
      if (wrong_count > 0) {
        edges = all_edges;
        for (size_t k = 0; k < edges.size(); ++k)
          if (wrong[k]) edges[k].information *= G.wrong_edge_weight;
        poses = before;
        turntable = turntable_before;
        solve(false);
        keep_loop = worstOf(bends(), wrong) <= G.max_edge_bend_deg;
      }
      if (keep_loop) {
        why << ", but without it the chain edge" << (wrong_count > 1 ? "s " : " ") << wrong_list.str() << " still bend"
            << (wrong_count > 1 ? "" : "s") << " beyond it: the chain edge" << (wrong_count > 1 ? "s are" : " is")
            << " wrong and down-weighted, the loop kept";
      } else {
        why << ": a wrong loop match, dropped";
        edges = all_edges;
        edges.erase(std::remove_if(edges.begin(), edges.end(), [](const PoseGraphEdge& e) { return e.loop; }),
                    edges.end());
        result.loop_edges = 0;
        poses = without_loop;
        turntable = turntable_without;
        summary = summary_without;
      }
      result.motion_reason += "; " + why.str();
    }
  }

  // Neighbour edges at the corrected poses: the k nearest registered views in turn angle that overlap.
  pairs.clear();
  const int min_loop_gap = std::max(2, static_cast<int>(std::ceil(P.loop.min_loop_fraction * n)));
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    std::vector<std::pair<double, int>> candidates;
    for (int j = 0; j < n; ++j) {
      if (j == i || !active[j]) continue;
      const double angle = relativeAngleDeg(poses[i], poses[j]);
      if (angle <= G.max_neighbour_angle_deg) candidates.emplace_back(angle, j);
    }
    std::sort(candidates.begin(), candidates.end());
    int taken = 0;
    for (const auto& [angle, j] : candidates) {
      if (taken >= G.neighbours) break;
      if (joined.count(std::minmax(i, j))) {
        ++taken;
        continue;
      }
      if (mutualOverlap(i, j, poses[j].inverse() * poses[i]) < G.min_neighbour_overlap) continue;
      pairs.emplace_back(i, j);
      joined.insert(std::minmax(i, j));
      ++taken;
    }
  }
  phase("first solve, neighbour search");
  {
    std::vector<std::pair<int, int>> near, across;
    for (const auto& pr : pairs) (std::abs(pr.first - pr.second) >= min_loop_gap ? across : near).push_back(pr);
    addEdges(near, false, false, true);
    result.loop_edges += addEdges(across, false, true, true);
  }
  phase("neighbour edges");
  solve(true);
  phase("robust solve");

  // 3. Second chance for the views that failed pairwise registration.
  auto predictedPose = [&](int f) -> Eigen::Matrix4d {
    int before = -1, after = -1;
    for (int i = f - 1; i >= 0 && before < 0; --i)
      if (active[i]) before = i;
    for (int i = f + 1; i < n && after < 0; ++i)
      if (active[i]) after = i;
    if (turntable.enabled) {
      double angle;
      if (turntable.known_step)
        angle = turntable.angles[fixed] + step * (turntable.scan_index[f] - turntable.scan_index[fixed]);
      else if (before >= 0 && after >= 0)
        angle = turntable.angles[before] + (turntable.angles[after] - turntable.angles[before]) *
                                               (turntable.scan_index[f] - turntable.scan_index[before]) /
                                               std::max(1, turntable.scan_index[after] - turntable.scan_index[before]);
      else {
        // Extrapolate with the mean turn per view of the registered views.
        const int a = before >= 0 ? before : after;
        double turn = 0.0;
        int first = -1, last = -1;
        for (int i = 0; i < n; ++i)
          if (active[i]) {
            if (first < 0) first = i;
            last = i;
          }
        if (first >= 0 && last > first)
          turn = (turntable.angles[last] - turntable.angles[first]) /
                 std::max(1, turntable.scan_index[last] - turntable.scan_index[first]);
        angle = turntable.angles[a] + turn * (turntable.scan_index[f] - turntable.scan_index[a]);
      }
      turntable.angles[f] = angle;
      return turntablePose(turntable.axis, angle);
    }
    if (before >= 0 && after >= 0) {
      const double w = static_cast<double>(f - before) / (after - before);
      return interpolate(poses[after] * poses[before].inverse(), w) * poses[before];
    }
    return poses[before >= 0 ? before : after];
  };
  std::vector<int> failed;
  for (int i = 0; i < n; ++i)
    if (!active[i] && views[i].cloud && !views[i].cloud->empty()) failed.push_back(i);
  std::vector<std::vector<PairOutcome>> second(failed.size());
  std::vector<Eigen::Matrix4d> predicted(failed.size());
  for (size_t k = 0; k < failed.size(); ++k) predicted[k] = predictedPose(failed[k]);
  // Free motion predicts a view from registered views on both sides, or from one within
  // max_free_extrapolation_views; otherwise it has no prediction to give the second chance.
  std::vector<char> predictable(failed.size(), 1);
  if (!turntable.enabled) {
    for (size_t k = 0; k < failed.size(); ++k) {
      const int f = failed[k];
      bool before = false, after = false;
      int nearest = n;
      for (int i = 0; i < n; ++i)
        if (active[i]) {
          (i < f ? before : after) = true;
          nearest = std::min(nearest, std::abs(i - f));
        }
      predictable[k] = (before && after) || nearest <= G.max_free_extrapolation_views;
    }
  }
  if (!step_axis_only) {
#pragma omp parallel for schedule(dynamic)
    for (int k = 0; k < static_cast<int>(failed.size()); ++k) {
      if (!predictable[k]) continue;
      const int f = failed[k];
      // Its nearest registered views at the predicted pose.
      std::vector<std::pair<double, int>> near;
      for (int j = 0; j < n; ++j)
        if (active[j]) near.emplace_back(relativeAngleDeg(predicted[k], poses[j]), j);
      std::sort(near.begin(), near.end());
      for (size_t m = 0; m < near.size() && m < 2; ++m) {
        if (near[m].first > G.max_neighbour_angle_deg) break;
        const int j = near[m].second;
        PairOutcome o = registerPair(f, j, poses[j].inverse() * predicted[k], false, false);
        if (o.ok && rotationDeg((poses[j].inverse() * predicted[k]).inverse() * o.icp.transform) >
                        G.max_recovery_deviation_deg) {
          o.ok = false;
          o.why = "the registration turned it away from the predicted pose";
        }
        second[k].push_back(o);
      }
    }
  }
  int undetermined = 0, from_step = 0;
  for (size_t k = 0; k < failed.size(); ++k) {
    const int f = failed[k];
    poses[f] = predicted[k];
    bool joined_graph = false;
    std::string why = step_axis_only ? "no registered neighbour to register against"
                      : predictable[k]
                          ? "no registered neighbour near its predicted pose"
                          : "free motion: no registered view on both sides or within " +
                                std::to_string(G.max_free_extrapolation_views) + " views to predict its pose from";
    bool angle_undetermined = step_axis_only;
    for (const PairOutcome& o : second[k]) {
      if (o.ok) {
        noteConflict(o);
        edges.push_back(o.edge);
        if (G.refine_views) edge_pairs[{o.edge.source, o.edge.target}] = o.pair;
        joined_graph = true;
      } else {
        why = o.why;
        if (o.why.find("undetermined") != std::string::npos) angle_undetermined = true;
      }
    }
    if (joined_graph) {
      active[f] = 1;
      result.view_status[f] = ViewPoseStatus::kRecovered;
      result.view_message[f] = "failed pairwise registration, registered against its neighbours at the predicted pose";
      ++result.recovered_views;
    } else if (turntable.known_step) {
      result.view_status[f] = ViewPoseStatus::kFromStep;
      result.view_message[f] = "not registered (" + why + "): pose from the known turntable step";
      ++from_step;
    } else if (angle_undetermined) {
      result.view_status[f] = ViewPoseStatus::kUndetermined;
      result.view_message[f] = "angle undetermined: " + why;
      ++undetermined;
    } else {
      result.view_status[f] = ViewPoseStatus::kFailed;
      result.view_message[f] = "failed pairwise registration and the second chance: " + why;
    }
  }
  phase("second chance");
  if (result.recovered_views > 0) solve(true);
  phase("robust solve");
  // A registered view that no edge the graph kept joins, through other views, to the fixed view has a pose
  // that nothing but its pairwise step relates to the scan: its group's place is a guess, and reporting it as
  // registered would be a silent wrong pose (simulated LINEMOD obj_000009 at 1.0 m, Kinect v2, 15 views:
  // views 3-11 failed, and views 12-14, registered pairwise against a model of views 0-2, joined each other
  // but no edge to views 0-2; reported registered, 25-28 deg off).
  int disconnected = 0;
  if (summary.solved) {
    std::vector<std::vector<int>> adjacent(n);
    for (size_t k = 0; k < edges.size(); ++k) {
      if (k < summary.edge_outlier.size() && summary.edge_outlier[k]) continue;
      adjacent[edges[k].source].push_back(edges[k].target);
      adjacent[edges[k].target].push_back(edges[k].source);
    }
    std::vector<char> reached(n, 0);
    std::vector<int> queue{fixed};
    reached[fixed] = 1;
    while (!queue.empty()) {
      const int v = queue.back();
      queue.pop_back();
      for (int w : adjacent[v])
        if (!reached[w]) {
          reached[w] = 1;
          queue.push_back(w);
        }
    }
    for (int i = 0; i < n; ++i) {
      if (!active[i] || reached[i]) continue;
      active[i] = 0;
      result.view_status[i] = ViewPoseStatus::kFailed;
      result.view_message[i] = "registered pairwise, but no pair the graph registered joins it to view " +
                               std::to_string(views[fixed].view_id) + ": its place in the scan is a guess";
      ++disconnected;
    }
  }
  // 4. The joint multi-view refinement from the raw overlaps of the pairs the solved graph kept.
  if (G.refine_views && summary.solved) {
    std::vector<MultiViewPair> refine_pairs;
    for (size_t k = 0; k < edges.size(); ++k) {
      if (k < summary.edge_outlier.size() && summary.edge_outlier[k]) continue;
      const auto it = edge_pairs.find({edges[k].source, edges[k].target});
      if (it != edge_pairs.end()) refine_pairs.push_back(it->second);
    }
    MultiViewRefinementParameters rp = G.refinement;
    rp.noise = P.sift.noise;
    rp.graph = G.graph;
    for (const AlignmentView& v : views)
      if (v.features && v.features->focal_px > 0) {
        rp.focal_px = v.features->focal_px;
        break;
      }
    std::vector<ViewCloud::ConstPtr> clouds(n);
    for (int i = 0; i < n; ++i) clouds[i] = views[i].cloud;
    MultiViewRefinement refinement(rp);
    refinement.setInputViews(clouds, cloud_search);
    refinement.setPairs(refine_pairs);
    refinement.compute(poses, active, fixed, turntable.enabled ? &turntable : nullptr, result.refinement);
  }
  phase("refinement");
  // Views outside the graph follow it: their predicted poses from the solved graph.
  for (size_t k = 0; k < failed.size(); ++k)
    if (!active[failed[k]]) poses[failed[k]] = predictedPose(failed[k]);

  // 5. The axis' position from the views far apart (Eq. A1).
  if (turntable.enabled && G.refine_axis) {
    // Registered views only: a view placed by the known step (an untextured surface of revolution) was not
    // registered, and its surface cannot tell the axis' position from a tilt of the symmetry axis.
    std::vector<std::pair<int, int>> wide;
    for (int i = 0; i < n; ++i) {
      if (!active[i] || placed_by_step[i]) continue;
      std::vector<std::pair<double, int>> candidates;  // (|angle - 90 deg|, view)
      for (int j = 0; j < n; ++j) {
        if (j == i || !active[j] || placed_by_step[j]) continue;
        const double angle = relativeAngleDeg(poses[i], poses[j]);
        if (angle >= G.axis_pair_min_angle_deg && angle <= G.axis_pair_max_angle_deg)
          candidates.emplace_back(std::abs(angle - 90.0), j);
      }
      std::sort(candidates.begin(), candidates.end());
      int taken = 0;
      for (const auto& candidate : candidates) {
        if (taken >= G.axis_pairs_per_view) break;
        const int j = candidate.second;
        if (mutualOverlap(i, j, poses[j].inverse() * poses[i]) < G.axis_pair_min_overlap) continue;
        wide.emplace_back(i, j);
        ++taken;
      }
    }
    std::vector<ViewCloud::ConstPtr> clouds(n);
    for (int i = 0; i < n; ++i) clouds[i] = views[i].cloud;
    TurntableAxisRefinement axis_refinement(G.axis_refinement);
    axis_refinement.setInputViews(clouds, cloud_search);
    axis_refinement.compute(turntable.axis, turntable.angles, wide, result.axis_refinement);
    if (result.axis_refinement.refined) {
      // Every pose follows the axis (its own small deviation from the turntable kept), then the whole scan
      // moves rigidly so that the fixed view keeps its pose (the object frame).
      const TurntableAxis& moved = result.axis_refinement.axis;
      auto follow = [&](int i) {
        return Eigen::Matrix4d(turntablePose(moved, turntable.angles[i]) *
                               turntablePose(turntable.axis, turntable.angles[i]).inverse());
      };
      const Eigen::Matrix4d gauge = follow(fixed).inverse();
      for (int i = 0; i < n; ++i) poses[i] = gauge * follow(i) * poses[i];
      turntable.axis.point = (gauge * moved.point.homogeneous()).head<3>();
      turntable.axis.direction = gauge.topLeftCorner<3, 3>() * moved.direction;
    }
    result.motion_reason += "; " + result.axis_refinement.message;
  }
  phase("axis refinement");

  for (int i = 0; i < n; ++i) {
    if (!placed_by_step[i]) continue;
    ++from_step;
    result.view_status[i] = ViewPoseStatus::kFromStep;
    result.view_message[i] =
        "not registered (an untextured surface of revolution): pose from the known turntable step about its axis";
  }
  result.edges = static_cast<int>(edges.size());
  result.graph_edges = edges;
  result.edge_chi2 = summary.edge_chi2;
  result.edge_outlier = summary.edge_outlier;
  for (char o : summary.edge_outlier) result.outlier_edges += o ? 1 : 0;
  result.axis = turntable.axis;
  if (turntable.enabled)
    for (double a : turntable.angles) result.angles_deg.push_back(a * 180.0 / M_PI);
  result.aligned = summary.solved;
  result.converged = summary.solved;
  result.iterations = summary.iterations;
  std::ostringstream status;
  status << "ok: posegraph, " << toString(result.motion_used) << " motion, ";
  if (result.loop.found)
    status << "loop " << result.start_view << " <-> " << result.end_view << " (overlap " << result.loop.overlap
           << "), ";
  status << result.edges << " edges (" << result.loop_edges << " loop, " << result.outlier_edges
         << " down-weighted by the robust loss), " << result.recovered_views << " of " << failed.size()
         << " failed views recovered";
  if (undetermined) status << ", " << undetermined << " with the angle undetermined";
  if (disconnected) status << ", " << disconnected << " not joined to the fixed view by the graph";
  if (from_step) status << ", " << from_step << " placed by the known step";
  if (result.feature_conflict_edges > 0)
    status << "; " << result.feature_conflict_edges << " edges whose SIFT pairs disagree with their surface, the "
           << "motion they disagree on left to the other edges (first: " << first_conflict << ", max "
           << G.max_feature_surface_chi2 << ")";
  if (rejected_pairs > 0)
    status << "; " << rejected_pairs << " pairs did not register (first: " << first_rejection << ")";
  if (!result.refinement.status.empty()) status << "; multi-view refinement " << result.refinement.status;
  if (!summary.solved)
    status.str("posegraph: the graph was not solved (" +
               (summary.message.empty() ? std::string("no edge registered") : summary.message) + "); " +
               std::to_string(rejected_pairs) + " pairs did not register" +
               (first_rejection.empty() ? "" : " (first: " + first_rejection + ")") + "; poses left as before");
  finish(status.str());
}

}  // namespace kinect3d
