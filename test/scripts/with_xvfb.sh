#!/bin/bash
# launch-prefix for node-graph tests that show a window (rviz_replay.test): starts a private Xvfb
# server, runs the prefixed node on it and records in folder $1 what the checker needs:
#   $1/display   the X display (":N") once the server is up;
#   $1/pid       the prefixed node's pid;
#   $1/exit      its exit status once it ended (absent while it runs);
#   $1/skip      why there is no display (Xvfb missing or failing to start); the node is not run.
#   launch-prefix="bash $(find kinect3d)/test/scripts/with_xvfb.sh /tmp/kinect3d_rviz_x"
set -uo pipefail
dir=$1
shift
mkdir -p "$dir"
rm -f "$dir/display" "$dir/pid" "$dir/exit" "$dir/skip"
if ! command -v Xvfb >/dev/null 2>&1; then
  echo "Xvfb is not installed (Debian package xvfb)" >"$dir/skip"
  exec sleep infinity
fi
# -displayfd: the server picks a free display number and writes it once it accepts clients.
Xvfb -displayfd 1 -screen 0 1400x900x24 -nolisten tcp >"$dir/xvfb.number" 2>"$dir/xvfb.log" &
xvfb=$!
for _ in $(seq 100); do
  [ -s "$dir/xvfb.number" ] && break
  kill -0 "$xvfb" 2>/dev/null || break
  sleep 0.1
done
if [ ! -s "$dir/xvfb.number" ]; then
  {
    echo "Xvfb did not start:"
    tail -5 "$dir/xvfb.log"
  } >"$dir/skip"
  kill "$xvfb" 2>/dev/null
  exec sleep infinity
fi
export DISPLAY=":$(head -1 "$dir/xvfb.number")"
echo "$DISPLAY" >"$dir/display"
"$@" &
node=$!
echo "$node" >"$dir/pid"
trap 'kill -INT "$node" 2>/dev/null' INT
trap 'kill -TERM "$node" 2>/dev/null' TERM
status=0
while true; do
  wait "$node"
  status=$?
  kill -0 "$node" 2>/dev/null || break  # wait returned for a trapped signal: the node still runs
done
echo "$status" >"$dir/exit"
kill "$xvfb" 2>/dev/null
wait "$xvfb" 2>/dev/null
exit "$status"
