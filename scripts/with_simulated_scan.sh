#!/bin/bash
# launch-prefix for launch/sim.launch and the node-graph tests: writes a simulated turntable scan
# (`kinect3d simulate`) to $1 with the options in $2 (one word, commas for spaces), then runs the node
# it prefixes. (test/scripts/with_simulated_scan.sh is a link to this file, for the tests' paths.)
#   launch-prefix="bash $(find kinect3d)/scripts/with_simulated_scan.sh /tmp/scan --object,mug,--views,10"
set -euo pipefail
out=$1
options=${2//,/ }
shift 2
cli=$(catkin_find --first-only --libexec kinect3d kinect3d 2>/dev/null || true)
if [ -z "$cli" ]; then
  echo "with_simulated_scan.sh: the kinect3d CLI is not built (catkin_find kinect3d kinect3d found nothing)" >&2
  exit 1
fi
# Only ever replace a views folder (camera.yaml) or nothing: never a folder the user keeps other things in.
if [ -e "$out" ] && [ -n "$(ls -A "$out" 2>/dev/null)" ] && [ ! -f "$out/camera.yaml" ]; then
  echo "with_simulated_scan.sh: $out exists and is not a views folder; not overwriting it" >&2
  exit 1
fi
rm -rf "$out"
# shellcheck disable=SC2086
"$cli" simulate --out "$out" $options >/dev/null
exec "$@"
