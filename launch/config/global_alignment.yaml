# global_alignment (src/nodes/global_alignment_node.cpp), once the scan is complete
# (kinect3d_registration/global_alignment.h): `posegraph` (a pose graph over every overlapping pair, the
# turntable as a prior, a second chance for failed views) or `elch` (thesis 3.2.3: loop closure of
# Algorithm 3.1, the loop's error distributed by eqs. 3.3-3.4). `kinect3d reconstruct` / `align` take the
# same options (--global, --motion, --turntable-step-deg, --neighbours, --robust-loss, ...).
method: posegraph                # posegraph | elch | none
motion: auto                     # posegraph: auto (turntable when the poses fit one axis) | turntable | free
turntable_step_deg: 0.0          # known step of a motorised turntable, deg per view (0 = unknown)
neighbours: 4                    # posegraph: edges to this many nearest views in turn angle
robust_loss: cauchy              # posegraph edge loss: cauchy | huber | none
refine_views: false              # posegraph: joint multi-view refinement of the solved poses from the raw overlaps
refine_rounds: 6                 # posegraph: refinement rounds (fresh correspondences, one joint step) at most
refine_points: 200               # posegraph: refinement points per pair and direction
refine_axis: true                # posegraph, turntable: the axis' position from views 40-140 deg apart (Eq. A1)
axis_pairs: 2                    # posegraph, turntable: wide pairs per view for refine_axis
frames_topic: superres           # kinect3d/RGBDView whose colour gives the SIFT pairs of the loop edge
use_sift: true                   # false: geometry only (no SIFT features extracted from frames_topic)
settle_time: 3.0                 # s of quiet after scan/complete before aligning, when no scan/taken count came
missing_timeout: 60.0            # s after the last view: align without views taken that never arrived (lost)
overlap_distance: 0.006          # m: a point overlaps another view when it has a point this close (f_ij)
min_overlap: 0.2                 # threshold of Algorithm 3.1 step 2
min_loop_fraction: 0.5           # the loop pair spans at least this fraction of the views (one 360 deg turn)
max_iterations: 5                # elch: rounds of loop registration + distribution
rotation_tolerance_deg: 0.02     # converged when a round corrects less than this ...
translation_tolerance: 0.0002    # ... and this (m)
min_fitness: 0.25                # loop registration plausibility: fraction of the end view within 5 mm
max_rmse: 0.004                  # m
max_correction_deg: 10.0         # elch: a larger loop correction is a wrong loop match, not drift: poses kept
max_correction_translation: 0.03 # m, displacement of the object by the correction
