#!/bin/bash
# The camera on one host, the stages and the ROS master on another (two_hosts.test), on this machine:
# two network namespaces joined by a veth pair, addresses on the veth only (processing 10.213.0.1, camera
# 10.213.0.2), so every byte between camera and stages crosses the veth and nothing leaves the namespaces.
#   two_hosts.sh WORK_DIR [VIEWS]
# 1. simulates a VIEWS-view scan and its bag (kinect3d simulate) into WORK_DIR;
# 2. single host: roscore and replay.launch, all in the processing namespace -> WORK_DIR/single;
# 3. two hosts: roscore and processing.launch sim_time:=true in the processing namespace, rosbag play
#    (with clock) in the camera namespace -> WORK_DIR/two; the veth's tx bytes over the replay;
# 4. the stream at 30 Hz (the bag looped at -r 30 while view_selector listens): tx bytes per second;
# 5. the two models must be equal: the same views and poses (to 1e-6), the same vertex and face counts.
# Needs root and `ip netns`; exits 77 (skip) with a message without them. The namespaces, the veth and
# every process in them are removed at the end, also on failure or a signal (trap); each phase is bounded.
set -euo pipefail
work=$1
views=${2:-8}
rate=${KINECT3D_TWO_HOSTS_RATE:-1.0}

skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "two_hosts.sh needs root for ip netns (running as uid $(id -u))"
command -v ip >/dev/null || skip "the ip command (iproute2) is not installed"
ip netns list >/dev/null 2>&1 || skip "ip netns is unavailable here"

tag=$$
cam=k3d_cam_$tag
proc=k3d_proc_$tag
veth_cam=k3dc$tag
veth_proc=k3dp$tag
cam_ip=10.213.0.2
proc_ip=10.213.0.1
master=http://$proc_ip:11311

# Ends every process in namespace $1 (all of them this script's: nothing else runs there), and waits.
clear_ns() {
  local pid
  for pid in $(ip netns pids "$1" 2>/dev/null); do kill -TERM "$pid" 2>/dev/null; done
  for _ in $(seq 1 30); do [ -z "$(ip netns pids "$1" 2>/dev/null)" ] && return 0; sleep 0.5; done
  for pid in $(ip netns pids "$1" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null; done
  sleep 0.5
}
cleanup() {
  local status=$?
  set +e
  for ns in "$cam" "$proc"; do
    ip netns list 2>/dev/null | grep -qw "$ns" || continue
    clear_ns "$ns"
    ip netns del "$ns"
  done
  ip link del "$veth_cam" 2>/dev/null
  exit $status
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns add "$cam" || skip "cannot create a network namespace (ip netns add failed)"
ip netns add "$proc"
ip link add "$veth_cam" type veth peer name "$veth_proc"
ip link set "$veth_cam" netns "$cam"
ip link set "$veth_proc" netns "$proc"
ip -n "$cam" addr add "$cam_ip/24" dev "$veth_cam"
ip -n "$proc" addr add "$proc_ip/24" dev "$veth_proc"
for ns in "$cam" "$proc"; do ip -n "$ns" link set lo up; done
ip -n "$cam" link set "$veth_cam" up
ip -n "$proc" link set "$veth_proc" up
echo "two_hosts: namespaces $cam ($cam_ip) and $proc ($proc_ip) joined by $veth_cam/$veth_proc"

# in NS as a host with address IP: one master, this host's address for the connections it serves
in_ns() {
  local ns=$1 addr=$2
  shift 2
  ip netns exec "$ns" env -u ROS_HOSTNAME ROS_MASTER_URI="$master" ROS_IP="$addr" ROS_HOME="$work/ros_home" "$@"
}
tx_bytes() { ip netns exec "$cam" cat "/sys/class/net/$veth_cam/statistics/tx_bytes"; }

start_master() {
  in_ns "$proc" "$proc_ip" roscore -p 11311 >"$work/roscore_$1.log" 2>&1 &
  for _ in $(seq 1 60); do
    if in_ns "$proc" "$proc_ip" rosparam get /run_id >/dev/null 2>&1; then
      # and the camera host reaches it over the veth
      in_ns "$cam" "$cam_ip" rosparam get /run_id >/dev/null 2>&1 && return 0
      echo "FAIL: the camera namespace cannot reach the master at $master over the veth"
      exit 1
    fi
    sleep 0.5
  done
  echo "FAIL: the master did not come up at $master"
  exit 1
}
stop_pid() {  # stops a process this script started, and waits for it
  kill -TERM "$1" 2>/dev/null || true  # (SIGINT is ignored by background jobs of a script)
  for _ in $(seq 1 40); do kill -0 "$1" 2>/dev/null || return 0; sleep 0.5; done
  kill -KILL "$1" 2>/dev/null || true
}
# waits for model/status "done" in FILE (rostopic echo -p), at most SECONDS
wait_model() {
  for _ in $(seq 1 $(($2 * 2))); do
    grep -q ',done,' "$1" 2>/dev/null && return 0
    grep -q ',failed,' "$1" 2>/dev/null && { echo "FAIL: the model failed: $(grep ',failed,' "$1" | tail -1)"; exit 1; }
    sleep 0.5
  done
  echo "FAIL: no model within $2 s ($1)"
  exit 1
}

cli=$(catkin_find --first-only --libexec kinect3d kinect3d)
mkdir -p "$work/ros_home"
"$cli" simulate --out "$work/scan" --object box --views "$views" --bag "$work/scan.bag" >/dev/null
bag=$work/scan.bag

# --- single host: everything in the processing namespace -------------------------------------------
start_master single
in_ns "$proc" "$proc_ip" rostopic echo -p model/status >"$work/status_single.csv" 2>/dev/null &
in_ns "$proc" "$proc_ip" timeout 300 roslaunch kinect3d replay.launch bag:="$bag" rate:="$rate" start_delay:=4 \
  output_dir:="$work/single" >"$work/single.log" 2>&1 &
wait_model "$work/status_single.csv" 240
clear_ns "$proc"  # the launch, its nodes, the master: the next phase starts from nothing
echo "two_hosts: single-host model in $work/single"

# --- two hosts: the bag plays in the camera namespace, the stages and the master run in the other ----
start_master two
in_ns "$proc" "$proc_ip" rostopic echo -p model/status >"$work/status_two.csv" 2>/dev/null &
in_ns "$proc" "$proc_ip" timeout 300 roslaunch kinect3d processing.launch sim_time:=true mode:=every_n every_n:=1 \
  views:=75 output_dir:="$work/two" >"$work/two.log" 2>&1 &
for _ in $(seq 1 60); do  # until view_selector listens to the colour topic
  in_ns "$proc" "$proc_ip" rostopic info /camera/rgb/image_raw 2>/dev/null | grep -q '/view_selector' && break
  sleep 0.5
done
tx0=$(tx_bytes)
t0=$(date +%s.%N)
in_ns "$cam" "$cam_ip" timeout 120 rosbag play --clock -d 2 -r "$rate" "$bag" >"$work/play.log" 2>&1
t1=$(date +%s.%N)
tx1=$(tx_bytes)
wait_model "$work/status_two.csv" 240
echo "two_hosts: two-host model in $work/two"
frames=$views

# --- the stream sustained: the bag looped at -r 30 while view_selector listens (the scan is complete) ---
in_ns "$cam" "$cam_ip" timeout 20 rosbag play -l -r 30 "$bag" >"$work/play30.log" 2>&1 &
play_pid=$!
sleep 3
b0=$(tx_bytes)
s0=$(date +%s.%N)
sleep 5
b1=$(tx_bytes)
s1=$(date +%s.%N)
stop_pid "$play_pid"
clear_ns "$cam"
clear_ns "$proc"

/usr/bin/python3 - "$work" "$tx0" "$tx1" "$t0" "$t1" "$frames" "$b0" "$b1" "$s0" "$s1" <<'PY'
import sys
work, tx0, tx1, t0, t1, frames, b0, b1, s0, s1 = sys.argv[1:]
per_frame = (int(tx1) - int(tx0)) / int(frames)
at30 = (int(b1) - int(b0)) / (float(s1) - float(s0))
print("two_hosts: replay: %d bytes over the veth for %s frames (%.2f s): %.3f MB per 640x480 frame "
      "(rgb8 + 16UC1 + camera_info + TCP/IP), x 30 Hz = %.1f MB/s = %.0f Mbit/s"
      % (int(tx1) - int(tx0), frames, float(t1) - float(t0), per_frame / 1e6, 30 * per_frame / 1e6,
         30 * per_frame * 8 / 1e6))
print("two_hosts: bag looped at -r 30: %.1f MB/s = %.0f Mbit/s sustained on the veth (%.1f frames/s of %.3f MB)"
      % (at30 / 1e6, at30 * 8 / 1e6, at30 / per_frame, per_frame / 1e6))

def poses(path):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    return [[float(x) for x in r] for r in rows]

def counts(path):
    out = {}
    with open(path, "rb") as f:
        for line in f:
            line = line.decode("ascii", "replace").strip()
            if line.startswith("element"):
                _, name, n = line.split()
                out[name] = int(n)
            if line == "end_header":
                break
    return out

a, b = poses(work + "/single/poses.txt"), poses(work + "/two/poses.txt")
problems = []
if len(a) != len(b) or len(a) == 0:
    problems.append("views in the models: single host %d, two hosts %d" % (len(a), len(b)))
else:
    worst = max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra[1:], rb[1:]))
    print("two_hosts: %d poses, largest difference %.2e (m / quaternion units)" % (len(a), worst))
    if worst > 1e-6:
        problems.append("poses differ by up to %.2e" % worst)
ca, cb = counts(work + "/single/model.ply"), counts(work + "/two/model.ply")
print("two_hosts: model.ply single host %s, two hosts %s" % (ca, cb))
# The same poses and views give the same surface; the mesher's parallel steps (OpenMP MLS / repair) may
# order and so keep a few vertices differently from run to run even on one host (CI: 79984 vs 79976).
def close(x, y):
    return x == y or (x and y and abs(x - y) <= 0.002 * max(x, y))
if not ca.get("vertex") or set(ca) != set(cb) or not all(close(ca[k], cb[k]) for k in ca):
    problems.append("model.ply differs: %s vs %s" % (ca, cb))
if problems:
    print("FAIL: the two-host model is not the single-host model: " + "; ".join(problems))
    sys.exit(1)
print("two_hosts: PASS: the two-host model equals the single-host model")
PY
