# A loop closure found by Algorithm 3.1 and the correction it brought.

# First frame of the loop (v_s in eq. 3.3).
uint32 start
# Last frame of the loop (v_e in eq. 3.3).
uint32 end
# Fraction of the points of `end` that overlap `start`, [0, 1].
float32 overlap_fraction
# Loop-closing correction Delta X applied to `end` (eq. 3.4, before distribution).
geometry_msgs/Transform correction
