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
// Safeguards (ours): a loop registration with implausible fitness or RMSE, or a correction larger than
// max_correction_deg (drift of a scan that registered is a few degrees; more means the loop pair was
// matched wrongly), leaves every pose as it was and says why. Views that failed pairwise registration
// are not loop vertices; their best-guess poses move with the correction at their place in the scan.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_registration/loop_closure_detector.h"
#include "kinect3d_registration/partial_cloud.h"
#include "kinect3d_registration/rigid_ransac.h"
#include "kinect3d_registration/sift_icp.h"
#include "kinect3d_registration/sift_matcher.h"

namespace kinect3d {

struct GlobalAlignmentParameters {
  LoopClosureDetectorParameters loop;
  SiftMatcherParameters sift;
  RigidRansacParameters ransac;
  SiftIcpParameters icp;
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
};

class GlobalAlignment {
 public:
  GlobalAlignment() = default;
  explicit GlobalAlignment(const GlobalAlignmentParameters& parameters) : parameters_(parameters) {}
  const GlobalAlignmentParameters& parameters() const { return parameters_; }
  void setParameters(const GlobalAlignmentParameters& parameters) { parameters_ = parameters; }

  void compute(const std::vector<AlignmentView>& views, GlobalAlignmentResult& result) const;

  /// Eq. 3.4's Delta X . w: the rotation slerped from the identity by w, the translation scaled by w.
  static Eigen::Matrix4d interpolate(const Eigen::Matrix4d& correction, double w);
  /// Eq. 3.3 for every view (0 before s, 1 after e); only registered views are loop vertices.
  static std::vector<double> loopWeights(const std::vector<Eigen::Matrix4d>& poses, const std::vector<bool>& registered,
                                         int start, int end);

 private:
  GlobalAlignmentParameters parameters_;
};

}  // namespace kinect3d
