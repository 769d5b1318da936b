#pragma once
// Options of the global alignment stage shared by `kinect3d align`, `kinect3d reconstruct` and
// `kinect3d bench alignment`, named like the global_alignment node's parameters
// (launch/config/global_alignment.yaml).
#include <string>

#include "cli/command.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_registration/global_alignment.h"

namespace kinect3d::cli {

struct AlignmentOptions {
  std::string method = toString(GlobalAlignmentParameters{}.method);
  std::string motion = toString(GlobalAlignmentParameters{}.motion);
  std::string robust_loss = "cauchy";
  std::string refine_views = GlobalAlignmentParameters{}.posegraph.refine_views ? "on" : "off";
  std::string refine_axis = GlobalAlignmentParameters{}.posegraph.refine_axis ? "on" : "off";
  GlobalAlignmentParameters parameters;

  void add(po::options_description& options) {
    auto& p = parameters;
    options.add_options()                                                                                   //
        ("global", po::value(&method)->default_value(method), "global alignment: posegraph | elch | none")  //
        ("motion", po::value(&motion)->default_value(motion),
         "posegraph motion model: auto (turntable when the poses fit one axis) | turntable | free")  //
        ("turntable-step-deg", po::value(&p.turntable_step_deg)->default_value(p.turntable_step_deg),
         "known turntable step per view (deg, a motorised turntable; 0 = unknown)")  //
        ("neighbours", po::value(&p.posegraph.neighbours)->default_value(p.posegraph.neighbours),
         "posegraph: edges to this many nearest views in turn angle")  //
        ("edge-iterations", po::value(&p.posegraph.max_edge_iterations)->default_value(p.posegraph.max_edge_iterations),
         "posegraph: ICP iterations per edge at most (edges start from the registered poses)")  //
        ("edge-points", po::value(&p.posegraph.max_source_points)->default_value(p.posegraph.max_source_points),
         "posegraph: source points per edge ICP iteration (evenly subsampled)")  //
        ("max-edge-disagreement-deg",
         po::value(&p.posegraph.max_edge_disagreement_deg)->default_value(p.posegraph.max_edge_disagreement_deg),
         "posegraph: a neighbour edge that disagrees with the first solve by more is refused")  //
        ("max-feature-surface-chi2",
         po::value(&p.posegraph.max_feature_surface_chi2)->default_value(p.posegraph.max_feature_surface_chi2),
         "posegraph: an edge whose SIFT pairs move it this far (chi^2) from where a surface that fixes the pose "
         "alone puts it is the surface's (0 = off)")  //
        ("max-edge-bend-deg", po::value(&p.posegraph.max_edge_bend_deg)->default_value(p.posegraph.max_edge_bend_deg),
         "posegraph: a loop edge whose first solve bends a chain edge by more is dropped (unless the turntable "
         "prior bends it as far without the loop: then the chain edge is down-weighted)")  //
        ("robust-loss", po::value(&robust_loss)->default_value(robust_loss),
         "posegraph edge loss: cauchy | huber | none")  //
        ("refine-views", po::value(&refine_views)->default_value(refine_views),
         "posegraph: joint multi-view refinement of the solved poses from the raw overlaps: on | off")  //
        ("refine-rounds",
         po::value(&p.posegraph.refinement.max_rounds)->default_value(p.posegraph.refinement.max_rounds),
         "posegraph: refinement rounds (fresh correspondences, one joint step) at most")  //
        ("refine-points",
         po::value(&p.posegraph.refinement.points_per_direction)
             ->default_value(p.posegraph.refinement.points_per_direction),
         "posegraph: refinement points per pair and direction (evenly subsampled)")  //
        ("refine-axis", po::value(&refine_axis)->default_value(refine_axis),
         "posegraph, turntable: the axis' position from views 40-140 deg apart (Eq. A1): on | off")  //
        ("axis-pairs", po::value(&p.posegraph.axis_pairs_per_view)->default_value(p.posegraph.axis_pairs_per_view),
         "posegraph, turntable: wide pairs per view for --refine-axis")  //
        ("overlap-distance", po::value(&p.loop.overlap_distance)->default_value(p.loop.overlap_distance),
         "m: a point overlaps a view with a point this close")  //
        ("min-overlap", po::value(&p.loop.min_overlap)->default_value(p.loop.min_overlap),
         "threshold of Algorithm 3.1")  //
        ("min-loop-fraction", po::value(&p.loop.min_loop_fraction)->default_value(p.loop.min_loop_fraction),
         "the loop pair spans at least this fraction of the views")  //
        ("max-iterations", po::value(&p.max_iterations)->default_value(p.max_iterations),
         "elch: rounds of loop registration and distribution")  //
        ("max-correction-deg", po::value(&p.max_correction_deg)->default_value(p.max_correction_deg),
         "elch: a larger loop correction is a wrong loop match: poses kept");
  }

  /// Fills the enum fields from the strings; throws InputError naming a bad value.
  GlobalAlignmentParameters resolve() const {
    GlobalAlignmentParameters p = parameters;
    p.method = parseGlobalMethod(method);
    p.motion = parseMotionModel(motion);
    p.posegraph.graph.loss = parseRobustLoss(robust_loss);
    if (refine_views != "on" && refine_views != "off")
      throw InputError("--refine-views '" + refine_views + "' is not one of on, off");
    p.posegraph.refine_views = refine_views == "on";
    if (refine_axis != "on" && refine_axis != "off")
      throw InputError("--refine-axis '" + refine_axis + "' is not one of on, off");
    p.posegraph.refine_axis = refine_axis == "on";
    if (p.posegraph.axis_pairs_per_view < 1)
      throw InputError("--axis-pairs " + std::to_string(p.posegraph.axis_pairs_per_view) + " must be at least 1");
    if (p.posegraph.refinement.max_rounds < 1)
      throw InputError("--refine-rounds " + std::to_string(p.posegraph.refinement.max_rounds) + " must be at least 1");
    if (p.posegraph.refinement.points_per_direction < 10)
      throw InputError("--refine-points " + std::to_string(p.posegraph.refinement.points_per_direction) +
                       " must be at least 10");
    if (p.turntable_step_deg < 0.0 || p.turntable_step_deg >= 180.0)
      throw InputError("--turntable-step-deg " + std::to_string(p.turntable_step_deg) + " is not in [0, 180)");
    if (p.turntable_step_deg > 0.0 && p.motion == MotionModel::kFree)
      throw InputError("--turntable-step-deg needs --motion turntable or auto, not free");
    if (p.turntable_step_deg > 0.0 && p.motion == MotionModel::kAuto) p.motion = MotionModel::kTurntable;
    if (p.posegraph.max_edge_iterations < 1)
      throw InputError("--edge-iterations " + std::to_string(p.posegraph.max_edge_iterations) + " must be at least 1");
    if (p.posegraph.max_source_points < 6)
      throw InputError("--edge-points " + std::to_string(p.posegraph.max_source_points) + " must be at least 6");
    return p;
  }
};

}  // namespace kinect3d::cli
