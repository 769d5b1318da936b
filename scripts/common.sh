# Shared by the scripts: paths and the build. Sourced, not run.
KINECT3D_REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
KINECT3D_WS="${KINECT3D_WS:-$KINECT3D_REPO/build_ws}"
# Debian's ROS tools need /usr/bin/python3 (with catkin_pkg), not a pyenv/venv python3 earlier on PATH.
export PATH="/usr/bin:/bin:$PATH"
export PYTHONNOUSERSITE=1
unset PYTHONHOME PYENV_VERSION

kinect3d_build() {
  mkdir -p "$KINECT3D_WS/src"
  ln -sfn "$KINECT3D_REPO" "$KINECT3D_WS/src/kinect3d"
  local jobs="${KINECT3D_JOBS:-$(nproc)}"
  (cd "$KINECT3D_WS" && catkin_make -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -j"$jobs" "$@")
}
