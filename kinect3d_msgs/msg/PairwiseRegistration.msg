# The result of registering one view against a target (the combined model or one other view).

# View being registered (the source).
uint32 source_view
# Target view id; meaningful only when target_is_model is false.
uint32 target_view
# True when the target was the combined model of all previously registered views.
bool target_is_model
# Source -> target rigid transform (translation in metres).
geometry_msgs/Transform transform
# SIFT matches after the ratio and mutual-consistency tests.
uint32 sift_matches
# RANSAC inliers of the coarse step (SIFT or FPFH correspondences).
uint32 ransac_inliers
# Coarse method that produced the initial guess: "sift", "fpfh" or "none".
string coarse_method
# ICP iterations run by the fine step.
uint32 icp_iterations
# Fraction of source points with a target correspondence within the inlier distance, [0, 1].
float32 fitness
# Root mean square distance of the inlier correspondences after the fine step, metres.
float32 rmse
# True when the fine step met its convergence criteria.
bool converged
# True when the result passed the plausibility checks and the view was merged into the model.
bool success
# Human-readable status, e.g. "ok" or "cannot register view 7: 3 SIFT inliers, FPFH fitness 0.02".
string status
# Wall time spent on this registration, milliseconds.
float32 milliseconds
