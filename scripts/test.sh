#!/usr/bin/env bash
# Installs what is missing, builds, and runs every unit (gtest) and node-graph (rostest) test.
# Exits non-zero on any build or test failure.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$KINECT3D_REPO/scripts/install-deps.sh"
kinect3d_build
# The test executables are outside `all`: build them on every core here, since run_tests below builds
# what is missing one at a time (-j1 keeps the timed rostests from running beside each other).
kinect3d_build tests
export ROS_HOME="${ROS_HOME:-$KINECT3D_WS/ros_home}"
mkdir -p "$ROS_HOME"
rm -rf "$KINECT3D_WS/build/test_results"
# run_tests keeps going past failing tests; catkin_test_results below turns any failure into the exit code.
(cd "$KINECT3D_WS" && set +u && source devel/setup.bash && catkin_make run_tests -j1 -DPYTHON_EXECUTABLE=/usr/bin/python3)
catkin_test_results --verbose "$KINECT3D_WS/build/test_results"
