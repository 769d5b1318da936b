#pragma once
// Global alignment of a pairwise-registered turntable scan (thesis 3.2.3.2): the loop closure pair
// <s, e> of Algorithm 3.1 (loop_closure_detector.h) is registered directly, the end view e against
// the start view s, with the fine step of 3.2.2.2 (SiftIcp, with the SIFT pairs of the two views when
// both have colour). Its correction
//   Delta X = T_s T_se T_e^-1        (T_se the measured e -> s transform, T_i view i -> object)
// is the error pairwise registration accumulated round the loop, and is distributed over the loop:
// Eq. 3.3:  w_i = d(v_s, v_i) / d(v_s, v_e), d the path length along the loop, each edge c_ij the
//           distance between the camera centres of consecutive views;
// Eq. 3.4:  T_i <- (Delta X . w_i) T_i, where Delta X . w is the SLERP of Delta X's rotation from the
//           identity by w (Eigen::Quaterniond::slerp) with w times its translation (the thesis' k = 4
//           sub-problems: three for the position, one for the quaternion).
// Views after e take the whole correction, views before s none. The process repeats until the
// correction is below the tolerances (the thesis: "until the convergence is achieved").
//
// That is method `elch` (GlobalMethod::kElch). Method `posegraph` (ours, beyond the thesis; pose_graph.h,
// turntable_motion.h) uses every overlap and the turntable:
//   1. the motion model: `auto` fits one turntable axis to the registered poses (Eqs. T2-T3) and takes
//      `turntable` when they fit it to registration noise, `free` otherwise (a hand-held camera);
//   2. edges: each registered view against its previous registered view and the loop pair of
//      Algorithm 3.1, registered with SiftIcp (the loop pair first by SIFT + RANSAC over all matches, or
//      FPFH, then ICP; checked by its geometry: mutual overlap, ICP fitness and RMSE, the SIFT consensus
//      or the Eq. D1 constraint, never by the size of its correction), each with the ICP's Gauss-Newton
//      matrix as information (a chain or neighbour edge whose SIFT pairs disagree with a surface that
//      fixes the pose by itself leaves that motion free, max_feature_surface_chi2); solved (Eq. G2) from the SLERP
//      distribution (eqs. 3.3-3.4) of the loop edge's correction; then each view against its k nearest registered views
//      in turn angle with enough overlap, each kept only when it agrees with the first solve's poses
//      (max_edge_disagreement_deg), and solved again, in turntable mode with every pose tied to one axis (Eq. G3) and,
//      with a known step, each angle to it (Eq. G4);
//   3. a second chance: every view that failed pairwise registration is registered against its
//      registered neighbours at the pose the graph predicts for it, and joins the graph when it now
//      registers; when its angle stays undetermined it is reported so (ViewPoseStatus::kUndetermined)
//      or, with a known step, takes its pose from the step (kFromStep);
//   4. (refine_views) a joint multi-view refinement: every pose re-estimated at once from the raw overlaps
//      (point-to-plane both ways, the SIFT pairs) of the pairs the graph kept, under the same motion model,
//      rounds of fresh correspondences (multiview_refinement.h);
//   5. (refine_axis, turntable mode) the axis' position from the surface shared by views 40-140 deg apart,
//      which the step edges leave almost free (Eq. A1, turntable_axis_refinement.h); every pose follows
//      the axis, the fixed view keeps its pose.
//
// Safeguards (ours, elch): a loop registration with implausible fitness or RMSE, or a correction larger than
// max_correction_deg (drift of a scan that registered is a few degrees; more means the loop pair was
// matched wrongly), leaves every pose as it was and says why. Views that failed pairwise registration
// are not loop vertices; their best-guess poses move with the correction at their place in the scan.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_registration/fpfh_registration.h"
#include "kinect3d_registration/loop_closure_detector.h"
#include "kinect3d_registration/multiview_refinement.h"
#include "kinect3d_registration/partial_cloud.h"
#include "kinect3d_registration/pose_graph.h"
#include "kinect3d_registration/rigid_ransac.h"
#include "kinect3d_registration/sift_icp.h"
#include "kinect3d_registration/sift_matcher.h"
#include "kinect3d_registration/turntable_axis_refinement.h"

namespace kinect3d {

enum class GlobalMethod { kNone, kElch, kPoseGraph };
enum class MotionModel { kAuto, kTurntable, kFree };
/// What a view's output pose is.
enum class ViewPoseStatus {
  kRegistered,    ///< Registered pairwise; the pose is the global step's.
  kRecovered,     ///< Failed pairwise, registered by the second chance.
  kFromStep,      ///< Not registered; pose from the known turntable step (trust it as far as the step).
  kUndetermined,  ///< Not registered: its angle is undetermined (untextured, symmetric); pose a guess.
  kFailed,        ///< Not registered; pose a guess.
};
/// "none" | "elch" | "posegraph", "auto" | "turntable" | "free"; throw InputError naming the value.
GlobalMethod parseGlobalMethod(const std::string& name);
MotionModel parseMotionModel(const std::string& name);
std::string toString(GlobalMethod method);
std::string toString(MotionModel motion);
std::string toString(ViewPoseStatus status);

struct PoseGraphAlignmentParameters {
  PoseGraphParameters graph;
  TurntableFitParameters turntable;
  /// Each registered view gets edges to this many nearest registered views in turn angle ...
  int neighbours = 4;
  /// ... that turned at most this much against it and overlap it at least this much (f of Algorithm 3.1).
  double max_neighbour_angle_deg = 50.0;
  double min_neighbour_overlap = 0.3;
  /// An edge's information is its ICP Gauss-Newton matrix times effective_samples / sigma^2, sigma its
  /// RMSE (at least the sensor's): the surface's errors are correlated (camera-fixed), so its thousand
  /// pairs count as this many independent ones.
  double effective_samples = 100.0;
  double min_sigma = 0.001;
  /// A loop edge is accepted by its geometry: both ways at least this overlap at the registered pose ...
  double min_loop_overlap = 0.3;
  /// ... and at least min_sift_inliers kept SIFT pairs, or the Eq. D1 constraint of an edge.
  double min_constraint_ratio = 0.01;
  /// The first solve (least squares, chain and loop edges) may bend no edge by more than this (degrees):
  /// drift spreads over many edges, a wrong loop match bends a few far.
  double max_edge_bend_deg = 3.0;
  /// ... unless the chain edges it bends are bent as far without it (by the turntable prior: a chain edge
  /// off the axis by more than that is wrong, not the loop): their information is scaled by this and
  /// the loop is kept when no other edge then bends beyond max_edge_bend_deg.
  double wrong_edge_weight = 0.01;
  /// A neighbour edge is registered at the poses of the first solve (chain and loop edges, whose errors
  /// are the chain's drift spread round the loop, a fraction of a degree between near views); one that
  /// disagrees with them by more than this rotation (degrees) converged to another minimum (a small
  /// overlap, a repeated texture) and is refused: the robust loss bounds a wrong edge's cost, but a dozen
  /// of them still pull the turn.
  double max_edge_disagreement_deg = 2.0;
  /// An edge's SIFT pairs must agree with its surface where the surface fixes the pose by itself (chain and
  /// neighbour edges). The edge is registered again from its result without them; when that surface-only
  /// ICP is constrained (Eq. D1 at least min_constraint_ratio) and moves the pose by a chi^2 x^T Lambda x
  /// above this (x the move, Lambda the surface-only information, as an edge's), the pairs and the surface
  /// are two measurements that do not agree: the edge is the surface's, with the motion x left free (as a
  /// degenerate edge's) for the other edges to fix; a neighbour edge spanning it may disagree with the first
  /// solve by that turn more (max_edge_disagreement_deg), and without a loop edge the first solve starts
  /// from the chain edges instead of the pairwise poses. Why: on an untextured object the pairs are
  /// shading, fixed to the light, not to the surface, and a dozen that agree pull a step short and make it
  /// look certain, past every gate: untextured obj_000005, Kinect v2, 45 views, the chain edges with 12-16
  /// SIFT pairs turned 1.2-3.3 deg short at chi^2 37-113 (the surface alone 0.0-0.9 deg from the truth),
  /// and the wrong chain refused the right neighbour edges and the closing edge as disagreeing with it: 29
  /// views 2-15 deg off, none flagged. On 24 textured scans (README "Benchmark: global alignment") 1 of 739
  /// constrained edges went above 22.5 (mug, Kinect v2, 15 views, chi^2 59, where the SIFT pairs were
  /// right and the surface 1.5 deg off: hence the motion is left free rather than given to the surface).
  /// 22.5 is chi^2 of 6 degrees of freedom at p = 0.001; 0 = off.
  double max_feature_surface_chi2 = 22.5;
  /// Edge ICP: source points per iteration (evenly subsampled), and iterations (the edges start from
  /// registered poses, a few steps from their optimum).
  int max_source_points = 800;
  int max_edge_iterations = 15;
  /// Second chance: the result must stay within this many turntable steps (or degrees in free mode,
  /// whichever is larger) of the predicted pose.
  double max_recovery_deviation_deg = 10.0;
  /// Second chance, free motion: a failed view with registered views on one side only is predicted at the
  /// nearest one's pose only when it is at most this many views away; farther, free motion predicts
  /// nothing and the view stays failed. Why: that prediction assumes no motion, and a view registered from
  /// it against a view far along the scan lands wherever the surfaces happen to fit (simulated untextured
  /// mug, Kinect v1, 45 views, only view 0 registered: views 35 and 38 "recovered" 76 and 48 deg off).
  int max_free_extrapolation_views = 2;
  /// 4. Joint multi-view refinement (multiview_refinement.h) of the solved graph's poses from the raw
  /// overlaps of every pair it joined (the edges the robust loss kept), with their SIFT pairs. Off by
  /// default: on `bench alignment` (Kinect v1, 11 textured objects) it moved the pooled errors both ways
  /// (15 views: median 0.247 -> 0.259 deg, max 1.196 -> 1.231; 45 views: max 1.580 -> 1.496, last 0.391 ->
  /// 0.281, the box's max 0.171 -> 0.217; Kinect v2 15 views last 1.711 -> 2.601), README "Benchmark:
  /// global alignment".
  bool refine_views = false;
  MultiViewRefinementParameters refinement;
  /// 5. The turntable axis' position from wide-baseline pairs (Eq. A1, turntable_axis_refinement.h), in
  /// turntable mode: each registered view against up to axis_pairs_per_view registered views that turned
  /// axis_pair_min_angle_deg - axis_pair_max_angle_deg against it (those nearest 90 deg first) and overlap it
  /// at least axis_pair_min_overlap (f of Algorithm 3.1 both ways, at the solved poses). On by default: in
  /// the default pipeline (denoised views, `kinect3d bench reconstruct`, 45 views, model RMSE off -> on)
  /// bunny 0.478 -> 0.299 mm (Kinect v1), 0.502 -> 0.395 (Kinect v2), obj_000009 0.394 -> 0.229 / 0.557 ->
  /// 0.357, obj_000001 0.428 -> 0.249 / 0.592 -> 0.287; on raw views (`bench alignment`, no denoising) it
  /// hurts on Kinect v1 (bunny 45 views 0.595 -> 0.737), whose axial noise biases the geometry-only fit:
  /// README "Benchmark: global alignment".
  bool refine_axis = true;
  int axis_pairs_per_view = 2;
  double axis_pair_min_angle_deg = 40.0;
  double axis_pair_max_angle_deg = 140.0;
  double axis_pair_min_overlap = 0.15;
  TurntableAxisRefinementParameters axis_refinement;
};

struct GlobalAlignmentParameters {
  GlobalMethod method = GlobalMethod::kPoseGraph;
  MotionModel motion = MotionModel::kAuto;
  /// A motorised turntable's known step (degrees per view, unsigned; 0 = unknown).
  double turntable_step_deg = 0.0;
  PoseGraphAlignmentParameters posegraph;
  LoopClosureDetectorParameters loop;
  SiftMatcherParameters sift;
  RigidRansacParameters ransac;
  SiftIcpParameters icp;
  /// posegraph: the loop pair's start when SIFT gives no consensus (an untextured object).
  FpfhRegistrationParameters fpfh;
  /// Rounds of loop registration and distribution at most.
  int max_iterations = 5;
  /// Converged when a round's correction turns by less than this (degrees) and moves less (m).
  double rotation_tolerance_deg = 0.02;
  double translation_tolerance = 0.0002;
  /// Plausibility of the loop registration (as for a pairwise step, incremental_registration.h).
  double min_fitness = 0.25;
  double max_rmse = 0.004;
  double max_correction_deg = 10.0;
  /// ... and a displacement of the object (at the end view's centroid) larger than this (m).
  double max_correction_translation = 0.03;
  /// SIFT pairs of the loop views are used when RANSAC finds at least this many inliers.
  int min_sift_inliers = 12;
};

/// One view of the scan, in scanning order.
struct AlignmentView {
  uint32_t view_id = 0;
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();  ///< View -> object, from pairwise registration.
  ViewCloud::ConstPtr cloud;                           ///< The view's cloud in its own optical frame.
  bool registered = true;                              ///< False: pairwise registration failed.
  /// The view's SIFT features (SiftFeatureMatcher::extract on the processed frame), for the SIFT pairs
  /// of the loop edge; null or empty = geometry only. Features, not frames: a few hundred keypoints
  /// instead of ~10 MB of images per view kept until the scan ends.
  std::shared_ptr<const SiftFeatures> features;
};

struct GlobalAlignmentResult {
  std::vector<Eigen::Matrix4d> poses;  ///< Corrected, one per input view (input poses if not aligned).
  LoopClosureCandidate loop;           ///< Indices into the input.
  uint32_t start_view = 0, end_view = 0;
  bool aligned = false;    ///< The poses were corrected.
  bool converged = false;  ///< The last round's correction was below the tolerances.
  int iterations = 0;
  Eigen::Matrix4d correction = Eigen::Matrix4d::Identity();  ///< Product of the rounds' Delta X.
  std::vector<double> correction_deg;                        ///< Rotation of each round's Delta X.
  int sift_inliers = 0;                                      ///< SIFT pairs of the loop edge (first round).
  double fitness = 0.0, rmse = 0.0;
  std::string status;  ///< "ok" or why the poses were left as they were.
  double milliseconds = 0.0;
  /// One per input view: what its pose is (kRegistered / kFailed for none and elch).
  std::vector<ViewPoseStatus> view_status;
  std::vector<std::string> view_message;  ///< Why a view is not kRegistered ("" otherwise).
  /// posegraph: the motion model used and why, the turntable axis (object frame) and the graph.
  MotionModel motion_used = MotionModel::kFree;
  std::string motion_reason;
  TurntableAxis axis;
  std::vector<double> angles_deg;  ///< Turntable angle per view (turntable mode).
  int edges = 0, loop_edges = 0, outlier_edges = 0, recovered_views = 0;
  /// posegraph: edges registered by their surface alone because their SIFT pairs disagreed with it
  /// (max_feature_surface_chi2).
  int feature_conflict_edges = 0;
  /// posegraph: the graph's edges as last solved (indices into the input), with each edge's chi^2 at the
  /// solution and whether the robust loss took it for an outlier (PoseGraphSummary), for reports.
  std::vector<PoseGraphEdge> graph_edges;
  std::vector<double> edge_chi2;
  std::vector<char> edge_outlier;
  /// posegraph: the joint multi-view refinement (refine_views), when it ran.
  MultiViewRefinementResult refinement;
  /// posegraph, turntable mode: the axis refinement (refine_axis), when it ran.
  TurntableAxisRefinementResult axis_refinement;
  /// posegraph: wall milliseconds of each phase (loop detection, edges, solves, second chance).
  std::map<std::string, double> phase_milliseconds;
};

class GlobalAlignment {
 public:
  GlobalAlignment() = default;
  explicit GlobalAlignment(const GlobalAlignmentParameters& parameters) : parameters_(parameters) {}
  const GlobalAlignmentParameters& parameters() const { return parameters_; }
  void setParameters(const GlobalAlignmentParameters& parameters) { parameters_ = parameters; }

  /// Runs parameters().method on the views (in scanning order; the first is the object frame's view).
  void compute(const std::vector<AlignmentView>& views, GlobalAlignmentResult& result) const;

  /// Eq. 3.4's Delta X . w: the rotation slerped from the identity by w, the translation scaled by w.
  static Eigen::Matrix4d interpolate(const Eigen::Matrix4d& correction, double w);
  /// Eq. 3.3 for every view (0 before s, 1 after e); only registered views are loop vertices.
  static std::vector<double> loopWeights(const std::vector<Eigen::Matrix4d>& poses, const std::vector<bool>& registered,
                                         int start, int end);

 private:
  void computeElch(const std::vector<AlignmentView>& views, GlobalAlignmentResult& result) const;
  void computePoseGraph(const std::vector<AlignmentView>& views, GlobalAlignmentResult& result) const;
  GlobalAlignmentParameters parameters_;
};

}  // namespace kinect3d
