#!/bin/bash
# Ctrl-C on roslaunch during a scan writes what was built (launch_sigint_test.cpp runs this): a simulated
# scan of 10 views replays through replay.launch on a master of its own; once the modeling node holds 3
# registered views, roslaunch gets SIGINT (what Ctrl-C sends) long before the scan completes. The
# output folder must then hold model.ply, model_cloud.ply and poses.txt with the views built so far.
# Prints "views at SIGINT N, poses written M"; exit 0 when the files are there and M >= N >= 3.
set -uo pipefail
export PATH="/usr/bin:/bin:$PATH"
work=$(mktemp -d /tmp/kinect3d_launch_sigint_XXXXXX)
cli=$(catkin_find --first-only --libexec kinect3d kinect3d 2>/dev/null || true)
if [ -z "$cli" ]; then
  echo "the kinect3d CLI is not built (catkin_find kinect3d kinect3d found nothing)"
  exit 2
fi
"$cli" simulate --out "$work/scan" --object cylinder --views 10 --sensor kinect1 --bag "$work/scan.bag" >/dev/null || exit 2
port=$((20000 + RANDOM % 20000))
export ROS_MASTER_URI="http://localhost:$port"
export ROS_HOME="$work/ros"
roslaunch -p "$port" kinect3d replay.launch bag:="$work/scan.bag" output_dir:="$work/model" rate:=0.5 start_delay:=8 \
  >"$work/launch.log" 2>&1 &
launch=$!
views=0
for _ in $(seq 300); do
  views=$(timeout 10 rostopic echo -n 1 /model/status/views 2>/dev/null | head -1)
  views=${views:-0}
  [ "$views" -ge 3 ] 2>/dev/null && break
  kill -0 "$launch" 2>/dev/null || break
  sleep 1
done
stage=$(timeout 10 rostopic echo -n 1 /model/status/stage 2>/dev/null | head -1)
kill -INT "$launch"
wait "$launch"
echo "launch log: $work/launch.log"
if [ "$views" -lt 3 ] 2>/dev/null; then
  echo "the modeling node never held 3 views (last $views)"
  exit 1
fi
if [ "$stage" = "done" ] || [ "$stage" = "incomplete" ]; then
  echo "the scan had already been built (stage $stage) before SIGINT: nothing tested"
  exit 1
fi
for f in model.ply model_cloud.ply poses.txt; do
  if [ ! -s "$work/model/$f" ]; then
    echo "$work/model/$f was not written on SIGINT"
    grep -E "modeling" "$work/launch.log" | tail -5
    exit 1
  fi
done
poses=$(grep -vc '^#' "$work/model/poses.txt")
echo "views at SIGINT $views, poses written $poses"
[ "$poses" -ge "$views" ] || exit 1
rm -rf "$work"
