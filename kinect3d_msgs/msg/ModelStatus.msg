# Progress and result of model building.

# Header stamp is the time of this status; frame_id is "object".
std_msgs/Header header
# Current stage: "waiting", "fusing", "mls", "meshing", "colouring", "saving", "done" or "failed".
string stage
# Views fused into the model so far.
uint32 views
# Points in the fused (and, once smoothed, MLS) cloud.
uint32 points
# Triangles in the mesh; 0 until meshing has run.
uint32 triangles
# Names of the timed stages, parallel to stage_milliseconds.
string[] stage_names
# Wall time of each stage, milliseconds.
float32[] stage_milliseconds
# Files written so far (absolute paths).
string[] output_paths
# Human-readable detail, e.g. the reason of a failure.
string message
