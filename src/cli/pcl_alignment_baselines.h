#pragma once
// PCL's two global alignment methods set up for turntable scans of small objects: the outside baselines
// of `kinect3d bench alignment` (nothing else uses them). Both take the AlignmentView list global
// alignment takes (pairwise poses, view -> object, and each view's cloud in its own optical frame); only
// registered views enter the graph, failed views keep their pairwise best guess.
//
//  pclElch: pcl::registration::ELCH (Sprickerhof et al., "An explicit loop closing technique for 6D
//    SLAM", ECMR 2009). The loop graph is the chain of registered views in scanning order, each cloud
//    in the object frame; the loop <s, e> is the one our loop detection finds (Algorithm 3.1,
//    loop_closure_detector.h, the same parameters as ours); ELCH registers e's meta cloud (e and its
//    graph neighbours) to s's with PCL's point-to-plane ICP (IterativeClosestPointWithNormals: our
//    clouds carry normals; the correspondence distance is the misalignment the loop detection tolerates)
//    and spreads the correction over the loop by graph distance (one SLERP weight per hop).
//  pclLum: pcl::registration::LUM (Lu & Milios 1997, the 6D form of Borrmann et al., 3DPVT 2008). One
//    vertex per registered view (view 0, the object frame, is LUM's fixed reference), an edge between
//    every two views whose overlap f_ij (Algorithm 3.1's, at the pairwise poses) exceeds min_overlap,
//    and between consecutive ones, so each view is tied to all the neighbours it overlaps, the loop pair
//    included. LUM linearises
//    point-pair constraints, so, as PCL's pcl_lum tool does, the correspondences (PCL's
//    CorrespondenceEstimation: reciprocal nearest neighbours within correspondence_distance) are
//    recomputed at the current poses before each of `rounds` LUM solves. As pcl_lum feeds it, LUM gets
//    the clouds in the common frame with zero poses and solves for small corrections, folded into the
//    poses after each round (its linearisation mixes two Euler conventions and holds only for small
//    angles; see pclLum); the common frame has the object's centre at the origin.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_registration/global_alignment.h"
#include "kinect3d_registration/loop_closure_detector.h"

namespace kinect3d::cli {

struct PclAlignmentParameters {
  /// The loop (ELCH) and the overlaps (LUM's edges): our detector with our parameters.
  LoopClosureDetectorParameters loop;
  /// ELCH's loop ICP: correspondence distance (m; the loop detection's overlap distance: a loop it finds is within it),
  /// iterations.
  double elch_icp_max_correspondence = 0.006;
  int elch_icp_iterations = 100;
  /// LUM: an edge joins views i < j with f_ij above this.
  double lum_min_overlap = 0.3;
  /// LUM: reciprocal nearest neighbours within this distance (m) are a view pair's correspondences.
  double lum_correspondence_distance = 0.006;
  /// LUM: rounds of (correspondences at the current poses, a fresh LUM::compute), and LUM's own
  /// iterations and convergence threshold (mean pose-vector change) per round.
  int lum_rounds = 5;
  int lum_iterations = 10;
  float lum_convergence = 1e-5f;
  /// Clouds are downsampled to this voxel (m) for the correspondences of both; 0 keeps them.
  float voxel_size = 0.003f;
};

struct PclAlignmentResult {
  std::vector<Eigen::Matrix4d> poses;  ///< One per input view (input poses where not aligned).
  bool aligned = false;
  std::string status;        ///< "ok ..." or why the poses were left as they were.
  int edges = 0;             ///< LUM: graph edges; ELCH: 1 (the loop) when found.
  int start = -1, end = -1;  ///< ELCH: the loop, indices into the input.
};

void pclElch(const std::vector<AlignmentView>& views, const PclAlignmentParameters& parameters,
             PclAlignmentResult& result);
void pclLum(const std::vector<AlignmentView>& views, const PclAlignmentParameters& parameters,
            PclAlignmentResult& result);

}  // namespace kinect3d::cli
