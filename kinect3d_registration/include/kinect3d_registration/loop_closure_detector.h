#pragma once
// Loop closure detection for a turntable scan (thesis 3.2.3.1, Algorithm 3.1): with the views
// pairwise registered into the `object` frame, f_ij is the fraction of view i's points that have a
// point of view j within overlap_distance (and a normal within max_normal_angle_deg). A pair <i, j>,
// i < j, is a candidate when the overlap rises again, f_ij > f_i,j-1 (the scan has come back round
// to view i), and f_ij > min_overlap; the loop closure is the candidate with the largest f_ij.
//
// Our addition, from the same known-scanning-process assumption the thesis makes (one 360 degree
// turn): a candidate must span at least min_loop_fraction of the views, so that two views a few
// steps apart whose overlap wobbles upwards (a failed view in between, noise) are never taken for
// the loop. The thesis only asks for non-consecutive frames.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_registration/nearest_neighbour_search.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct LoopClosureDetectorParameters {
  /// A point of view i overlaps view j when view j has a point this close (m) in the object frame:
  /// a few sigma of the Kinect v1 at 1 m plus the drift a pairwise scan accumulates.
  double overlap_distance = 0.006;
  /// ... and that point's normal is within this angle (the far side of a thin object does not count).
  double max_normal_angle_deg = 60.0;
  /// The threshold of Algorithm 3.1 step 2.
  double min_overlap = 0.2;
  /// j - i >= max(2, min_loop_fraction * N) (see above).
  double min_loop_fraction = 0.5;
  /// Clouds are downsampled to this voxel (m) before the overlaps are counted; 0 keeps them.
  float voxel_size = 0.004f;
};

/// The loop closure pair of Algorithm 3.1, as indices into the detector's input.
struct LoopClosureCandidate {
  bool found = false;
  int start = -1;
  int end = -1;
  double overlap = 0.0;  ///< f_start,end
};

class LoopClosureDetector {
 public:
  LoopClosureDetector() = default;
  explicit LoopClosureDetector(const LoopClosureDetectorParameters& parameters) : parameters_(parameters) {}
  const LoopClosureDetectorParameters& parameters() const { return parameters_; }
  void setParameters(const LoopClosureDetectorParameters& parameters) { parameters_ = parameters; }

  /// `clouds` are the views in scanning order, in the object frame (with normals). `fractions`, when
  /// given, receives f (N x N, f(i, j) for i < j, the rest 0). Empty or null clouds overlap nothing.
  void detect(const std::vector<ViewCloud::ConstPtr>& clouds, LoopClosureCandidate& loop,
              Eigen::MatrixXd* fractions = nullptr) const;

  /// f_ij: the fraction of `source`'s points with a neighbour in `target` (both in one frame).
  double overlapFraction(const ViewCloud& source, const ViewCloud& target) const;
  /// ... with the target's search built already (over exactly `target`).
  double overlapFraction(const ViewCloud& source, const ViewCloud& target,
                         const NearestNeighbourSearch& target_search) const;

 private:
  LoopClosureDetectorParameters parameters_;
};

}  // namespace kinect3d
