#pragma once
// Incremental pairwise registration of a scan (thesis 3.2.2, Figure 3-1 b): view 0 defines the
// `object` frame; view k is registered against the combined, downsampled cloud of the views merged
// so far (or, as an option, against the previous merged view) by a coarse step (SIFT + RANSAC, FPFH
// fallback) and the fine step (ICP with the SIFT term). A result whose plausibility checks fail is
// reported as failed: the view is kept (with its best pose guess) but not merged, and the scan goes on.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_registration/fpfh_registration.h"
#include "kinect3d_registration/partial_cloud.h"
#include "kinect3d_registration/predicted_view_warp.h"
#include "kinect3d_registration/rigid_ransac.h"
#include "kinect3d_registration/sift_icp.h"
#include "kinect3d_registration/sift_matcher.h"

namespace kinect3d {

enum class RegistrationTarget { kModel, kPrevious };
enum class CoarseMethod { kSift, kFpfh, kNone };
/// kIcpSift: our fine step (SIFT term on, metric from icp_sift_metric); kIcp: the same ICP without the
/// SIFT term, point-to-point (Eqs. 3.1-3.2); kPointToPlane: without the SIFT term, point-to-plane.
enum class FineMethod { kIcpSift, kIcp, kPointToPlane };

/// Parse the option / parameter spellings ("model"|"previous", "sift"|"fpfh"|"none",
/// "icp-sift"|"icp"|"point-to-plane", "point-to-point"|"point-to-plane"); throw InputError naming the value.
RegistrationTarget parseRegistrationTarget(const std::string& name);
CoarseMethod parseCoarseMethod(const std::string& name);
FineMethod parseFineMethod(const std::string& name);
IcpMetric parseIcpMetric(const std::string& name);
std::string toString(RegistrationTarget target);
std::string toString(CoarseMethod method);
std::string toString(FineMethod method);

struct IncrementalRegistrationParameters {
  RegistrationTarget target = RegistrationTarget::kModel;
  CoarseMethod coarse = CoarseMethod::kSift;
  FineMethod fine = FineMethod::kIcpSift;
  IcpMetric icp_sift_metric = IcpMetric::kPointToPlane;
  /// With coarse = sift, when the view has no colour or SIFT gives too few inliers: first the motion
  /// prediction (a turntable turns by the same step each view: the last one-view motion repeated,
  /// once two views are merged), then FPFH. A face seen at a new, grazing angle defeats SIFT but
  /// rarely the prediction; the plausibility checks below still decide.
  bool motion_fallback = true;
  bool fpfh_fallback = true;
  /// Second round of the SIFT coarse step, when the first (unguided matches with the recent views)
  /// gives too few RANSAC inliers and the motion prediction exists: add matches guided by the
  /// prediction (SiftFeatureMatcher::matchGuided) and matches with the warped_reference_views most
  /// recent views warped into the current camera at the predicted pose (predicted_view_warp.h), then
  /// run RANSAC again on all of them (coarse_method "sift-guided"). The same inlier minimum applies.
  bool guided_matching = true;
  bool warped_matching = true;
  int warped_reference_views = 2;
  PredictedViewWarpParameters warp;

  PartialCloudParameters cloud;
  SiftMatcherParameters sift;
  RigidRansacParameters ransac;
  FpfhRegistrationParameters fpfh;
  SiftIcpParameters icp;
  /// Voxel of the combined model, metres (it is re-downsampled after each merge).
  float model_voxel_size = 0.002f;
  /// SIFT matches are pooled from this many most recently merged views (their keypoints moved to the
  /// object frame): a face seen at a grazing angle in the last view may be seen well in the one before.
  int sift_reference_views = 3;

  /// Plausibility (after a motion-prediction coarse step the constraint threshold is a tenth). SIFT coarse is accepted
  /// with at least min_sift_inliers RANSAC inliers making at least min_sift_inlier_ratio of the matches (else the
  /// fallback runs).
  int min_sift_inliers = 12;
  double min_sift_inlier_ratio = 0.15;
  /// The fine result is accepted when: fitness >= min_fitness (a box turned 24 deg can show a new face,
  /// so a third of the view may be new; random poses overlap far less), rmse <= max_rmse (a few sigma of the sensor at
  /// 1 m), constraint (Eq. D1) >= min_constraint_ratio (the surface and the SIFT pairs fix all six degrees of freedom:
  /// a plain cylinder gives ~0, a textured one ~0.05, a box showing three faces ~0.1), and, when there were SIFT pairs,
  /// at least min_feature_inlier_fraction of them still pass Eq. R2 (ICP did not slide away from what the texture
  /// says).
  double min_fitness = 0.25;
  double max_rmse = 0.004;
  double min_constraint_ratio = 0.01;
  double min_feature_inlier_fraction = 0.3;
  /// After a SIFT coarse step, at least min_sift_inliers SIFT pairs kept by ICP whose points spread at
  /// least this much (metres, RMS along their second principal axis: not along a line) fix the pose by
  /// themselves, and the constraint test is waived.
  double min_feature_spread = 0.01;
  /// A turntable scan of 15 or more views turns by at most 24 degrees between views; until the motion
  /// prior below exists, a result turning the view by more than this against its reference is a
  /// symmetric mismatch (a box matched 120 or
  /// 180 degrees round, which fits as well as the truth) and is reported failed.
  double max_view_rotation_deg = 60.0;
  /// Motion prior: once views have been registered, the scan's mean turn per view m is known; a
  /// result for a view g views after its reference must turn g m +- max(min_turn_tolerance_deg, g m / 2).
  /// Catches the symmetric mismatches that land near the reference after a run of failed views.
  double min_turn_tolerance_deg = 10.0;
};

/// One view's registration, the fields of kinect3d_msgs/PairwiseRegistration plus diagnostics.
struct PairwiseResult {
  uint32_t source_view = 0;
  uint32_t target_view = 0;
  bool target_is_model = true;
  /// Source -> target: the view -> object pose with the model as target; with the previous view as
  /// target, view k -> view r (the previous merged view).
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  int sift_matches = 0;
  int ransac_inliers = 0;
  std::string coarse_method = "none";
  int icp_iterations = 0;
  double fitness = 0.0;
  double rmse = 0.0;
  bool converged = false;
  bool success = false;
  std::string status;
  double milliseconds = 0.0;
  int feature_pairs = 0;    ///< |cf| given to the fine step
  int feature_inliers = 0;  ///< SIFT pairs kept by Eq. R2 at the end
  double constraint_ratio = 0.0;
};

struct RegisteredViewResult {
  uint32_t view_id = 0;
  double stamp = 0.0;
  /// View -> object. For a failed view, the best guess (not merged, not to be trusted).
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  ViewCloud::Ptr cloud;  ///< The view's partial cloud in its own optical frame.
  /// The view's SIFT features as the coarse step extracted them (null when SIFT was not used or the
  /// view had no colour), for the loop edge of global alignment.
  std::shared_ptr<const SiftFeatures> features;
  PairwiseResult result;
};

class IncrementalRegistration {
 public:
  IncrementalRegistration() : IncrementalRegistration(IncrementalRegistrationParameters{}) {}
  explicit IncrementalRegistration(const IncrementalRegistrationParameters& parameters);
  const IncrementalRegistrationParameters& parameters() const { return parameters_; }

  /// Registers the next view of the scan (views in capture order). Throws InputError on an invalid frame.
  void addView(const RGBDFrame& frame, RegisteredViewResult& view);
  /// Merges a view registered earlier in this scan (`cloud` in its own frame, `pose`), as addView
  /// merges a view it registered: the model, the motion prediction and the turn prior follow, so a
  /// process started mid-scan (a respawned pairwise_registration node) continues the same object frame
  /// from the registered views another holds. With the view's `frame` (colour), its SIFT features are
  /// extracted (or `view.features` used) and the frame kept for the predicted-view warp, as for a view
  /// addView merged: the SIFT coarse step of the next views needs them (a symmetric object registers
  /// by its texture only). Views in capture order. Throws InputError on a view without a cloud or not
  /// after the last one merged.
  void restoreView(const RegisteredViewResult& view, const RGBDFrame* frame = nullptr);
  /// Id of the last merged view (meaningful when mergedViews() > 0).
  uint32_t lastViewId() const { return previous_ ? previous_->view_id : 0; }
  /// The combined, downsampled cloud of the merged views, in the object frame.
  const ViewCloud& model() const { return *model_; }
  size_t mergedViews() const { return merged_; }
  void reset();

 private:
  struct Reference {
    uint32_t view_id = 0;
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    SiftFeatures features;
    ViewCloud::Ptr cloud_in_object;
    RGBDFrame frame;  ///< Kept (recent_ only, with colour) for the predicted-view warp.
  };
  void merge(const RGBDFrame& frame, const RegisteredViewResult& view, SiftFeatures&& features);
  Eigen::Matrix4d predictedPose(const Reference& ref, uint32_t view_id) const;

  IncrementalRegistrationParameters parameters_;
  PartialCloudBuilder builder_;
  SiftFeatureMatcher matcher_;
  std::optional<Reference> previous_;
  std::vector<Reference> recent_;  ///< The last sift_reference_views merged views (features and poses).
  ViewCloud::Ptr model_;
  size_t merged_ = 0;
  Eigen::Matrix4d step_ = Eigen::Matrix4d::Identity();  ///< Last one-view motion (view k-1 -> view k).
  bool has_step_ = false;
  double turn_sum_deg_ = 0.0;  ///< Sum over merged views of turn / view gap (the motion prior).
  int turn_count_ = 0;
};

}  // namespace kinect3d
