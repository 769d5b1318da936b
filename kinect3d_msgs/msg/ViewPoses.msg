# The poses of all views after (or during) global alignment.

# frame_id is "object".
std_msgs/Header header
# View ids, one per pose.
uint32[] view_ids
# Pose of each view in `object` (view -> object), same order as view_ids.
geometry_msgs/Pose[] poses
# The loop closures used; empty when none was detected.
LoopClosure[] loop_closures
# Global alignment iterations run.
uint32 iterations
# True once global alignment has converged and these poses are the final ones.
bool final
