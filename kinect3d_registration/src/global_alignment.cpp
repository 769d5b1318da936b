#include "kinect3d_registration/global_alignment.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include <pcl/common/centroid.h>
#include <pcl/common/transforms.h>
#include <Eigen/Geometry>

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

void GlobalAlignment::compute(const std::vector<AlignmentView>& views, GlobalAlignmentResult& result) const {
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

}  // namespace kinect3d
