# Shared by the scripts: paths and the build. Sourced, not run.
KINECT3D_REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
# The catkin workspace sits beside the clone (not inside it: its src/kinect3d links back to the clone, and a
# workspace inside the package would make `roslaunch kinect3d x.launch` find every file twice).
# When the clone already sits in a workspace's src/ (~/catkin_ws/src/kinect3d), that workspace is used.
if [ -z "${KINECT3D_WS:-}" ] && [ "$(basename "$(dirname "$KINECT3D_REPO")")" = "src" ]; then
  KINECT3D_WS="$(dirname "$(dirname "$KINECT3D_REPO")")"
fi
KINECT3D_WS="${KINECT3D_WS:-$(dirname "$KINECT3D_REPO")/$(basename "$KINECT3D_REPO")_ws}"
# Debian's ROS tools need /usr/bin/python3 (with catkin_pkg), not a pyenv/venv python3 earlier on PATH.
export PATH="/usr/bin:/bin:$PATH"
export PYTHONNOUSERSITE=1
unset PYTHONHOME PYENV_VERSION

kinect3d_build() {
  mkdir -p "$KINECT3D_WS/src"
  if [ "$(realpath "$KINECT3D_WS/src/$(basename "$KINECT3D_REPO")" 2>/dev/null)" != "$KINECT3D_REPO" ]; then
    ln -sfn "$KINECT3D_REPO" "$KINECT3D_WS/src/kinect3d"
  fi
  local jobs="${KINECT3D_JOBS:-$(nproc)}"
  (cd "$KINECT3D_WS" && catkin_make -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -j"$jobs" "$@")
}
