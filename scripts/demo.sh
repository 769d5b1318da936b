#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on a built-in default: a 24-view simulated
# turntable scan of the built-in biscuit box (Kinect v1 noise model), then the whole pipeline on it —
# green-screen segmentation, ch. 4 denoising, SIFT + ICP registration, fusion, MLS, meshing — ending in
# a coloured mesh, with pose and surface errors against the simulator's ground truth.
# Output goes to ${1:-out/demo}.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$KINECT3D_REPO/scripts/install-deps.sh"
kinect3d_build
set +u  # ROS setup files read unset variables
set +u  # ROS setup files read unset variables
source "$KINECT3D_WS/devel/setup.bash"
set -u
set -u
out="${1:-$KINECT3D_REPO/out/demo}"
kinect3d="$KINECT3D_WS/devel/lib/kinect3d/kinect3d"
mkdir -p "$out"
echo "== simulate: 24 views of the built-in box, Kinect v1 model"
"$kinect3d" simulate --object box --views 24 --sensor kinect1 --seed 1 --out "$out/scan"
echo "== info"
"$kinect3d" info "$out/scan"
echo "== reconstruct: segmentation, denoising (trilateral), registration (SIFT + ICP), MLS, mesh"
"$kinect3d" reconstruct "$out/scan" --out "$out/model"
echo "== the coloured mesh is $out/model/model.ply (a PLY with vertex colours: open it in MeshLab or pcl_viewer)"
