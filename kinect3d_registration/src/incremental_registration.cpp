#include "kinect3d_registration/incremental_registration.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

#include <pcl/common/transforms.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "kinect3d_capture/error.h"

namespace kinect3d {

RegistrationTarget parseRegistrationTarget(const std::string& name) {
  if (name == "model") return RegistrationTarget::kModel;
  if (name == "previous") return RegistrationTarget::kPrevious;
  throw InputError("unknown registration target '" + name + "' (expected model or previous)");
}

CoarseMethod parseCoarseMethod(const std::string& name) {
  if (name == "sift") return CoarseMethod::kSift;
  if (name == "fpfh") return CoarseMethod::kFpfh;
  if (name == "none") return CoarseMethod::kNone;
  throw InputError("unknown coarse registration '" + name + "' (expected sift, fpfh or none)");
}

FineMethod parseFineMethod(const std::string& name) {
  if (name == "icp-sift") return FineMethod::kIcpSift;
  if (name == "icp") return FineMethod::kIcp;
  if (name == "point-to-plane") return FineMethod::kPointToPlane;
  throw InputError("unknown fine registration '" + name + "' (expected icp-sift, icp or point-to-plane)");
}

IcpMetric parseIcpMetric(const std::string& name) {
  if (name == "point-to-point") return IcpMetric::kPointToPoint;
  if (name == "point-to-plane") return IcpMetric::kPointToPlane;
  throw InputError("unknown ICP metric '" + name + "' (expected point-to-point or point-to-plane)");
}

std::string toString(RegistrationTarget target) { return target == RegistrationTarget::kModel ? "model" : "previous"; }

std::string toString(CoarseMethod method) {
  switch (method) {
    case CoarseMethod::kSift:
      return "sift";
    case CoarseMethod::kFpfh:
      return "fpfh";
    default:
      return "none";
  }
}

std::string toString(FineMethod method) {
  switch (method) {
    case FineMethod::kIcpSift:
      return "icp-sift";
    case FineMethod::kIcp:
      return "icp";
    default:
      return "point-to-plane";
  }
}

namespace {

std::string format(const char* fmt, double a, double b) {
  char buffer[128];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b);
  return buffer;
}

Eigen::Vector3f apply(const Eigen::Matrix4d& T, const Eigen::Vector3f& p) {
  return (T.topLeftCorner<3, 3>() * p.cast<double>() + T.topRightCorner<3, 1>()).cast<float>();
}

}  // namespace

IncrementalRegistration::IncrementalRegistration(const IncrementalRegistrationParameters& parameters)
    : parameters_(parameters),
      builder_(parameters.cloud),
      matcher_(parameters.sift),
      model_(pcl::make_shared<ViewCloud>()) {}

void IncrementalRegistration::reset() {
  previous_.reset();
  recent_.clear();
  has_step_ = false;
  model_ = pcl::make_shared<ViewCloud>();
  merged_ = 0;
  turn_sum_deg_ = 0.0;
  turn_count_ = 0;
}

Eigen::Matrix4d IncrementalRegistration::predictedPose(const Reference& ref, uint32_t view_id) const {
  Eigen::Matrix4d pose = ref.pose;
  for (uint32_t k = ref.view_id; k < view_id; ++k) pose = pose * step_;
  return pose;
}

void IncrementalRegistration::merge(const RGBDFrame& frame, const RegisteredViewResult& view, SiftFeatures&& features) {
  if (previous_ && view.view_id == previous_->view_id + 1) {
    step_ = previous_->pose.inverse() * view.pose;
    has_step_ = true;
  }
  Reference ref;
  ref.view_id = view.view_id;
  ref.pose = view.pose;
  ref.features = std::move(features);
  ref.cloud_in_object = pcl::make_shared<ViewCloud>();
  pcl::transformPointCloudWithNormals(*view.cloud, *ref.cloud_in_object, view.pose.cast<float>());
  ViewCloud combined = *model_;
  combined += *ref.cloud_in_object;
  voxelDownsample(combined, parameters_.model_voxel_size, *model_);
  if (parameters_.sift_reference_views > 0) {
    Reference light;  // features and pose only
    light.view_id = ref.view_id;
    light.pose = ref.pose;
    light.features = ref.features;
    if (parameters_.warped_matching && frame.hasColor()) {
      light.frame.rgb = frame.rgb.clone();
      light.frame.depth = frame.depth.clone();
      if (frame.hasMask()) light.frame.mask = frame.mask.clone();
      light.frame.intrinsics = frame.intrinsics;
      light.frame.view_id = frame.view_id;
    }
    recent_.push_back(std::move(light));
    while (static_cast<int>(recent_.size()) > parameters_.sift_reference_views) recent_.erase(recent_.begin());
  }
  previous_ = std::move(ref);
  ++merged_;
}

void IncrementalRegistration::restoreView(const RegisteredViewResult& view, const RGBDFrame* frame) {
  const std::string what = "restoring view " + std::to_string(view.view_id) + ": ";
  if (!view.cloud || view.cloud->empty()) throw InputError(what + "no cloud");
  if (previous_ && view.view_id <= previous_->view_id)
    throw InputError(what + "not after the last merged view " + std::to_string(previous_->view_id));
  if (previous_) {  // the turn prior, as addView accumulates it for an accepted view
    const Eigen::Matrix4d relative = previous_->pose.inverse() * view.pose;
    const double turn_deg = Eigen::AngleAxisd(Eigen::Matrix3d(relative.topLeftCorner<3, 3>())).angle() * 180.0 / M_PI;
    turn_sum_deg_ += turn_deg / static_cast<double>(view.view_id - previous_->view_id);
    ++turn_count_;
  }
  SiftFeatures features;
  const auto& P = parameters_;
  const bool want_sift = (P.coarse == CoarseMethod::kSift || P.fine == FineMethod::kIcpSift);
  if (view.features)
    features = *view.features;
  else if (frame && want_sift && frame->hasColor())
    matcher_.extract(*frame, features);
  merge(frame ? *frame : RGBDFrame{}, view, std::move(features));
}

void IncrementalRegistration::addView(const RGBDFrame& frame, RegisteredViewResult& view) {
  const auto start = std::chrono::steady_clock::now();
  const auto& P = parameters_;
  view = RegisteredViewResult{};
  view.view_id = frame.view_id;
  view.stamp = frame.stamp;
  view.cloud = pcl::make_shared<ViewCloud>();
  builder_.compute(frame, *view.cloud);
  PairwiseResult& r = view.result;
  r.source_view = frame.view_id;
  r.target_is_model = P.target == RegistrationTarget::kModel;
  const std::string cannot = "cannot register view " + std::to_string(frame.view_id) + ": ";
  auto finish = [&] {
    r.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };

  const bool want_sift = (P.coarse == CoarseMethod::kSift || P.fine == FineMethod::kIcpSift) && frame.hasColor();
  SiftFeatures features;
  if (want_sift) {
    matcher_.extract(frame, features);
    view.features = std::make_shared<const SiftFeatures>(features);
  }

  if (view.cloud->size() < 50) {
    r.status = cannot + "only " + std::to_string(view.cloud->size()) + " object points (mask or depth empty)";
    finish();
    return;
  }
  if (!previous_) {
    r.target_view = frame.view_id;
    r.success = r.converged = true;
    r.fitness = 1.0;
    r.status = "ok: view " + std::to_string(frame.view_id) + " defines the object frame";
    merge(frame, view, std::move(features));
    finish();
    return;
  }

  const Reference& ref = *previous_;
  r.target_view = ref.view_id;
  const ViewCloud::ConstPtr target = r.target_is_model ? ViewCloud::ConstPtr(model_) : ref.cloud_in_object;
  // Without a coarse step the guess is the previous view's pose (no motion): "ICP from identity".
  Eigen::Matrix4d initial = ref.pose;

  // SIFT matches with the recently merged views, target points moved into the object frame.
  FeatureMatches matches;
  auto append = [&](const FeatureMatches& f, const Eigen::Matrix4d& target_pose, std::set<std::pair<int, int>>* seen) {
    for (size_t i = 0; i < f.size(); ++i) {
      if (seen && !seen->insert({f.source_keypoint[i], f.target_keypoint[i]}).second) continue;
      matches.source.push_back(f.source[i]);
      matches.target.push_back(apply(target_pose, f.target[i]));
      matches.sigma.push_back(f.sigma[i]);
      matches.source_keypoint.push_back(f.source_keypoint[i]);
      matches.target_keypoint.push_back(f.target_keypoint[i]);
    }
  };
  std::vector<FeatureMatches> unguided(recent_.size());
  if (want_sift) {
    for (size_t j = 0; j < recent_.size(); ++j) {
      matcher_.match(features, recent_[j].features, unguided[j]);
      append(unguided[j], recent_[j].pose, nullptr);
    }
  }
  r.sift_matches = static_cast<int>(matches.size());

  std::string coarse_note;
  bool coarse_ok = true;
  bool run_fpfh = P.coarse == CoarseMethod::kFpfh;
  const Eigen::Matrix4d predicted_pose = has_step_ ? predictedPose(ref, frame.view_id) : ref.pose;
  if (P.coarse == CoarseMethod::kSift) {
    RigidRansacResult ransac;
    auto accepted = [&] {
      RigidRansac(P.ransac).compute(matches.source, matches.target, matches.sigma, ransac);
      const int inliers = static_cast<int>(ransac.inliers.size());
      const double ratio = matches.size() ? static_cast<double>(inliers) / matches.size() : 0.0;
      return ransac.success && inliers >= P.min_sift_inliers && ratio >= P.min_sift_inlier_ratio;
    };
    bool sift_ok = accepted();
    // Too few: a face turned to or from a grazing angle. With a motion prediction, the second round
    // adds matches guided by it (sift_matcher.h) and matches with the recent views warped into this
    // camera at the predicted pose (predicted_view_warp.h), then RANSAC decides again: the prediction
    // only chooses candidates, the pose comes from the measured pairs. Only when the first round
    // fails: guided candidates pass a looser test than the global one and add less precise pairs.
    if (!sift_ok && want_sift && has_step_ && (P.guided_matching || P.warped_matching)) {
      if (P.guided_matching) {
        for (size_t j = 0; j < recent_.size(); ++j) {
          std::set<std::pair<int, int>> seen;
          for (size_t i = 0; i < unguided[j].size(); ++i)
            seen.insert({unguided[j].source_keypoint[i], unguided[j].target_keypoint[i]});
          FeatureMatches m;
          matcher_.matchGuided(features, recent_[j].features, recent_[j].pose.inverse() * predicted_pose, m);
          append(m, recent_[j].pose, &seen);
        }
      }
      if (P.warped_matching) {
        const PredictedViewWarp warp(P.warp);
        int used = 0;
        for (auto it = recent_.rbegin(); it != recent_.rend() && used < P.warped_reference_views; ++it) {
          if (!it->frame.hasColor()) continue;
          ++used;
          RGBDFrame warped;
          cv::Mat reference_pixel;
          warp.compute(frame, it->frame, it->pose.inverse() * predicted_pose, warped, reference_pixel);
          SiftFeatures warped_features;
          matcher_.extractWarped(warped, reference_pixel, it->frame, warped_features);
          FeatureMatches m;
          matcher_.match(features, warped_features, m);
          append(m, it->pose, nullptr);
        }
      }
      r.sift_matches = static_cast<int>(matches.size());
      sift_ok = accepted();
      if (sift_ok) r.coarse_method = "sift-guided";
    }
    const int inliers = static_cast<int>(ransac.inliers.size());
    if (sift_ok) {
      initial = ransac.transform;
      r.ransac_inliers = inliers;
      if (r.coarse_method == "none") r.coarse_method = "sift";
    } else {
      coarse_note = frame.hasColor() ? std::to_string(matches.size()) + " SIFT matches, " + std::to_string(inliers) +
                                           " RANSAC inliers (need " + std::to_string(P.min_sift_inliers) + ")"
                                     : "no colour for SIFT";
      if (P.motion_fallback && has_step_) {
        initial = predicted_pose;
        r.coarse_method = "motion";
      } else {
        run_fpfh = P.fpfh_fallback;
        coarse_ok = P.fpfh_fallback;
      }
    }
  }
  if (run_fpfh) {
    FpfhRegistrationResult fpfh;
    FpfhRegistration(P.fpfh).compute(*view.cloud, *target, fpfh);
    if (fpfh.success) {
      initial = fpfh.transform;
      r.ransac_inliers = fpfh.inliers;
      r.coarse_method = "fpfh";
    } else {
      coarse_ok = false;
    }
    coarse_note += (coarse_note.empty() ? "" : "; ") + fpfh.status;
  }
  if (!coarse_ok) {
    r.status = cannot + coarse_note;
    view.pose = initial;
    finish();
    return;
  }

  // The pairs cf: matches consistent with the coarse pose (for SIFT coarse, its RANSAC inliers).
  std::vector<Eigen::Vector3f> pf, qf;
  std::vector<double> sf;  // their sigmas: omega_l of Eq. F1
  // A predicted pose is off by more than the sensor noise: there the SIFT gate of the fine step sorts them.
  const bool predicted = r.coarse_method == "motion";
  for (size_t i = 0; i < matches.size(); ++i) {
    const double tau = predicted ? P.icp.rejection.max_feature_distance
                                 : std::max(P.ransac.min_threshold, P.ransac.inlier_sigmas * matches.sigma[i]);
    if ((apply(initial, matches.source[i]) - matches.target[i]).norm() < tau) {
      pf.push_back(matches.source[i]);
      qf.push_back(matches.target[i]);
      sf.push_back(matches.sigma[i]);
    }
  }
  // After a geometric or predicted coarse step, a handful of pairs near the pose are no consensus (a
  // plain surface's few spurious keypoints land there by chance) and would fake a constraint that
  // the texture does not give: the SIFT term needs as many pairs as the SIFT coarse step does.
  const bool sift_coarse = r.coarse_method == "sift" || r.coarse_method == "sift-guided";
  if (!sift_coarse && static_cast<int>(pf.size()) < P.min_sift_inliers) {
    pf.clear();
    qf.clear();
    sf.clear();
  }

  SiftIcpParameters icp_parameters = P.icp;
  icp_parameters.use_feature_term = P.fine == FineMethod::kIcpSift;
  icp_parameters.metric = P.fine == FineMethod::kIcp            ? IcpMetric::kPointToPoint
                          : P.fine == FineMethod::kPointToPlane ? IcpMetric::kPointToPlane
                                                                : P.icp_sift_metric;
  SiftIcp icp(icp_parameters);
  icp.setInputSource(view.cloud);
  icp.setInputTarget(target);
  icp.setFeaturePairs(pf, qf, sf);
  SiftIcpResult fine;
  icp.compute(initial, fine);

  view.pose = fine.transform;
  r.transform = r.target_is_model ? fine.transform : Eigen::Matrix4d(ref.pose.inverse() * fine.transform);
  r.icp_iterations = fine.iterations;
  r.fitness = fine.fitness;
  r.rmse = fine.rmse;
  r.converged = fine.converged;
  r.feature_pairs = fine.feature_pairs;
  r.feature_inliers = fine.feature_inliers;
  r.constraint_ratio = fine.constraint_ratio;

  std::string failures;
  auto fail = [&](const std::string& why) { failures += (failures.empty() ? "" : "; ") + why; };
  if (fine.fitness < P.min_fitness) fail(format("fitness %.2f < %.2f", fine.fitness, P.min_fitness));
  if (fine.rmse > P.max_rmse) fail(format("RMSE %.1f mm > %.1f mm", fine.rmse * 1e3, P.max_rmse * 1e3));
  // Without a SIFT consensus the pose comes from the data alone once ICP has run: it must be a minimum
  // (ICP converged: a pose still sliding after max_iterations follows a motion the data leave free)
  // and as well constrained as any other; the prediction itself is never taken as the answer.
  if (!sift_coarse && !fine.converged) {
    fail("ICP from the " + r.coarse_method + " guess did not converge in " + std::to_string(fine.iterations) +
         " iterations (the data leave the pose free)");
  }
  // A SIFT consensus that ICP kept, spread over an area (not along a line), fixes all six degrees of
  // freedom by itself: three non-collinear pairs already do. Eq. D1 then only adds noise: on a box
  // showing one face frontally, its fresh nearest neighbours change the structural mean by as much as
  // the SIFT term's increase, and such views (correct to 0.2 deg) were refused.
  bool texture_fixes_pose = false;
  if (sift_coarse && fine.feature_inliers >= P.min_sift_inliers) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t l = 0; l < pf.size() && l < fine.feature_inlier.size(); ++l)
      if (fine.feature_inlier[l]) mean += pf[l].cast<double>(), ++n;
    if (n >= P.min_sift_inliers) {
      mean /= n;
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      for (size_t l = 0; l < pf.size() && l < fine.feature_inlier.size(); ++l)
        if (fine.feature_inlier[l]) C += (pf[l].cast<double>() - mean) * (pf[l].cast<double>() - mean).transpose();
      const Eigen::Vector3d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C / n).eigenvalues();  // ascending
      texture_fixes_pose = std::sqrt(std::max(0.0, spread(1))) >= P.min_feature_spread;
    }
  }
  if (fine.constraint_ratio < P.min_constraint_ratio && !texture_fixes_pose) {
    fail(
        format("geometry and texture leave the pose undetermined (constraint %.3f < %.3f; symmetric or "
               "textureless object)",
               fine.constraint_ratio, P.min_constraint_ratio));
  }
  const Eigen::Matrix4d relative = ref.pose.inverse() * fine.transform;
  const double turn_deg = Eigen::AngleAxisd(Eigen::Matrix3d(relative.topLeftCorner<3, 3>())).angle() * 180.0 / M_PI;
  const double gap = std::max<double>(1.0, static_cast<double>(frame.view_id) - ref.view_id);
  if (turn_count_ == 0 && turn_deg > P.max_view_rotation_deg) {
    fail(format("the view turned %.0f deg from view %.0f, more than a scan step can (symmetric mismatch?)", turn_deg,
                ref.view_id));
  } else if (turn_count_ == 0 && gap > 1 && r.coarse_method == "fpfh") {
    fail(format("geometry-only registration across %.0f views with no motion prior yet (view %.0f is the reference)",
                gap, ref.view_id));
  } else if (turn_count_ > 0) {
    const double expected = gap * turn_sum_deg_ / turn_count_;
    if (std::abs(turn_deg - expected) > std::max(P.min_turn_tolerance_deg, 0.5 * expected)) {
      fail(format("the view turned %.0f deg where the scan so far predicts %.0f deg (symmetric mismatch?)", turn_deg,
                  expected));
    }
  }
  if (fine.feature_pairs >= P.min_sift_inliers &&
      fine.feature_inliers < P.min_feature_inlier_fraction * fine.feature_pairs) {
    fail(format("ICP moved away from the SIFT pairs (%.0f of %.0f kept)", fine.feature_inliers, fine.feature_pairs));
  }
  if (!failures.empty()) {
    r.status = cannot + failures;
    finish();
    return;
  }
  r.success = true;
  turn_sum_deg_ += turn_deg / gap;
  ++turn_count_;
  r.status = fine.converged ? "ok" : "ok (ICP stopped at the iteration limit)";
  if (r.coarse_method == "fpfh" && P.coarse == CoarseMethod::kSift)
    r.status += " via FPFH fallback (" + coarse_note + ")";
  merge(frame, view, std::move(features));
  finish();
}

}  // namespace kinect3d
