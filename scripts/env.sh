# Source this file (bash): `source scripts/env.sh` puts the built workspace on the environment,
# after which `kinect3d`, `rosrun kinect3d ...` and `roslaunch kinect3d ...` work.
_kinect3d_scripts="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$_kinect3d_scripts/common.sh"
if [ ! -f "$KINECT3D_WS/devel/setup.bash" ]; then
  echo "kinect3d: not built yet; run scripts/test.sh or scripts/demo.sh first" >&2
else
  source "$KINECT3D_WS/devel/setup.bash"
  export PATH="$KINECT3D_WS/devel/lib/kinect3d:$PATH"
fi
unset _kinect3d_scripts
