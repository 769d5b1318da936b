# Progress and result of model building.

# Header stamp is the time of this status; frame_id is "object".
std_msgs/Header header
# Current stage: "waiting", "fusing", "mls", "meshing", "colouring", "saving", "done", "incomplete" (built,
# but views taken are missing: see missing_views) or "failed".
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
# The account of the scan (DESIGN.md section 2: no view is dropped silently): views taken by
# view_selector, and of those the ones not in the model, each kind by id. A model is complete when
# missing_views is empty; stage is then "done", else "incomplete".
uint32 views_taken
# Reached modeling but pairwise registration could not register them (not merged).
uint32[] unregistered_views
# Announced on scan/rejected by a stage (with its reason in the stage's log).
uint32[] rejected_views
# Neither arrived nor were announced: lost between stages (a stage killed mid-view, ...).
uint32[] missing_views
