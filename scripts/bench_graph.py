#!/usr/bin/python3
"""Benchmark: per-view latency of the node graph, stages as separate processes against stages as
nodelets in one manager (issue 13, README "The node graph in use").

One simulated turntable scan (`kinect3d simulate --bag`) is replayed through launch/replay.launch,
`--reps` times in each mode (manager:= empty, then manager:=kinect3d_manager, interleaved so a change in
the machine's load falls on both), each run with its own ROS master. A probe node records the wall
time at which each view's message arrives on each stage's output topic, keyed by view id:

  views (view_selector) -> segmented -> denoised -> superres -> registration/views -> model (the
  modeling node holds the view: its `fusing` status)

and, once per scan, scan/complete -> alignment/poses (final) -> model/status done. Latency of a view
at a stage = arrival of its output there - arrival of the view on `views`; a stage's own share = its
output - the previous stage's output (processing plus any wait in the stage's queue).

The probe subscribes to the view topics, so in the nodelet mode each view is also serialised once per
stage for it (in the process mode every subscriber gets a copy anyway). `--probe light` subscribes
only to the small topics (scan/taken, model/status, alignment/poses) and measures taken -> model
without that cost.

Prints a table (median / p90 over every view of every run, the spread of the per-run medians, the
ratio nodelet / process) and writes JSON with every run's arrivals.

  source devel/setup.bash
  nice -n 10 scripts/bench_graph.py --reps 3 --json /tmp/bench_graph.json
"""
import argparse
import json
import os
import shutil
import signal
import socket
import statistics
import struct
import subprocess
import sys
import tempfile
import time

STAGES = [  # (name, topic), in the order a view passes them
    ("segmentation", "segmented"),
    ("denoise", "denoised"),
    ("superres", "superres"),
    ("registration", "registration/views"),
]
MODES = {"process": "", "nodelet": "kinect3d_manager"}
END_STATES = ("done", "incomplete", "failed")


# ---------------------------------------------------------------------------------------------- probe
def view_id_of(buff):
    """View id of a serialised kinect3d/RGBDView or kinect3d/RegisteredView: both start with a
    std_msgs/Header (seq, stamp, frame_id) followed by uint32 view_id."""
    (frame_id_len,) = struct.unpack_from("<I", buff, 12)
    (view_id,) = struct.unpack_from("<I", buff, 16 + frame_id_len)
    return view_id


def run_probe(args):
    import rosgraph

    deadline = time.time() + args.timeout
    master = rosgraph.Master("/kinect3d_bench_probe")
    while not master.is_online():
        if time.time() > deadline:
            sys.exit("probe: no ROS master at " + os.environ.get("ROS_MASTER_URI", "?"))
        time.sleep(0.2)
    import rospy
    from std_msgs.msg import Empty, UInt32
    from kinect3d.msg import ModelStatus, ViewPoses

    rospy.init_node("kinect3d_bench_probe", disable_signals=True)
    events = {"views": {}, "taken": {}, "fusing": [], "status": [], "complete": None, "poses": None}
    for _, topic in STAGES:
        events[topic] = {}
    done = {"final": None}

    def on_view(topic):
        def cb(msg):
            t = time.time()
            events[topic].setdefault(str(view_id_of(msg._buff)), t)

        return cb

    def on_taken(msg):
        events["taken"].setdefault(str(msg.data - 1), time.time())

    def on_status(msg):
        t = time.time()
        events["status"].append([t, msg.stage, msg.views])
        if msg.stage == "fusing":
            events["fusing"].append([t, msg.views])
        if msg.stage in END_STATES:
            done["final"] = {
                "stage": msg.stage,
                "views": msg.views,
                "views_taken": msg.views_taken,
                "unregistered": list(msg.unregistered_views),
                "rejected": list(msg.rejected_views),
                "missing": list(msg.missing_views),
                "message": msg.message,
                "stage_ms": dict(zip(msg.stage_names, [float(x) for x in msg.stage_milliseconds])),
            }

    def on_poses(msg):
        if msg.final and events["poses"] is None:
            events["poses"] = time.time()

    def on_complete(_):
        if events["complete"] is None:
            events["complete"] = time.time()

    subs = [
        rospy.Subscriber("scan/taken", UInt32, on_taken, queue_size=100),
        rospy.Subscriber("model/status", ModelStatus, on_status, queue_size=100),
        rospy.Subscriber("alignment/poses", ViewPoses, on_poses, queue_size=10),
        rospy.Subscriber("scan/complete", Empty, on_complete, queue_size=10),
    ]
    if args.probe == "full":
        for topic in ["views"] + [t for _, t in STAGES]:
            subs.append(rospy.Subscriber(topic, rospy.AnyMsg, on_view(topic), queue_size=None))
    while done["final"] is None and time.time() < deadline:
        time.sleep(0.1)
    events["final"] = done["final"]
    with open(args.probe_out, "w") as f:
        json.dump(events, f)
    rospy.signal_shutdown("bench done")


# ---------------------------------------------------------------------------------------------- runs
def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def kill_group(proc, grace):
    """SIGINT the launch's process group (as Ctrl-C would), then SIGTERM / SIGKILL what is left."""
    for sig, wait in ((signal.SIGINT, grace), (signal.SIGTERM, 10), (signal.SIGKILL, 5)):
        if proc.poll() is not None:
            return
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(wait)
        except subprocess.TimeoutExpired:
            pass


def one_run(args, bag, mode, rep, work):
    port = free_port()
    env = dict(os.environ)
    env["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
    env["ROS_HOSTNAME"] = "127.0.0.1"
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    env.pop("ROS_IP", None)
    run_dir = os.path.join(work, "%s_%d" % (mode, rep))
    os.makedirs(run_dir)
    env["ROS_LOG_DIR"] = os.path.join(run_dir, "log")
    launch = [
        "roslaunch", "-p", str(port), "kinect3d", "replay.launch", "bag:=" + bag, "rate:=%g" % args.rate,
        "start_delay:=%g" % args.start_delay, "views:=%d" % args.views, "manager:=" + MODES[mode],
        "output_dir:=" + os.path.join(run_dir, "model"),
    ]
    load_before = os.getloadavg()
    t0 = time.time()
    with open(os.path.join(run_dir, "launch.log"), "w") as log:
        proc = subprocess.Popen(launch, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        probe_out = os.path.join(run_dir, "probe.json")
        probe = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), "--probe-out", probe_out, "--probe", args.probe,
             "--timeout", str(args.timeout)], env=env)
        try:
            probe.wait(args.timeout + 30)
        except subprocess.TimeoutExpired:
            probe.kill()
        kill_group(proc, 30)
    wall = time.time() - t0
    load_after = os.getloadavg()
    events = {}
    if os.path.exists(probe_out):
        with open(probe_out) as f:
            events = json.load(f)
    return {
        "mode": mode, "rep": rep, "wall_s": wall, "loadavg_before": load_before, "loadavg_after": load_after,
        "events": events, "run_dir": run_dir,
    }


# ---------------------------------------------------------------------------------------------- analysis
def latencies(run, probe):
    """Per view: {stage: cumulative ms after the view left view_selector}; and per-stage shares."""
    ev = run["events"]
    if not ev:
        return {}, {}, {}
    origin = ev["views"] if probe == "full" and ev.get("views") else ev["taken"]
    final = ev.get("final") or {}
    skipped = set(final.get("unregistered", [])) | set(final.get("rejected", [])) | set(final.get("missing", []))
    in_model = [v for v in sorted(origin, key=int) if int(v) not in skipped]
    model = {}
    for t, count in ev["fusing"]:
        if 1 <= count <= len(in_model):
            model.setdefault(in_model[count - 1], t)
    cumulative, share = {}, {}
    chain = ([(name, topic) for name, topic in STAGES] if probe == "full" else []) + [("model", None)]
    for v, t_view in origin.items():
        prev = t_view
        row, row_share = {}, {}
        for name, topic in chain:
            t = model.get(v) if topic is None else ev[topic].get(v)
            if t is None:
                prev = None
                continue
            row[name] = 1e3 * (t - t_view)
            if prev is not None:
                row_share[name] = 1e3 * (t - prev)
            prev = t
        cumulative[v], share[v] = row, row_share
    scan = {}
    last_reg = max(ev["registration/views"].values()) if probe == "full" and ev.get("registration/views") else None
    if ev.get("poses") and last_reg:
        scan["last registered view -> final poses"] = 1e3 * (ev["poses"] - last_reg)
    done_t = next((t for t, stage, _ in ev["status"] if stage in END_STATES), None)
    if ev.get("poses") and done_t:
        scan["final poses -> model written"] = 1e3 * (done_t - ev["poses"])
    if origin and done_t:
        scan["first view -> model written"] = 1e3 * (done_t - min(origin.values()))
    return cumulative, share, scan


def pct(values, q):
    if not values:
        return float("nan")
    s = sorted(values)
    k = (len(s) - 1) * q
    lo, hi = int(k), min(int(k) + 1, len(s) - 1)
    return s[lo] + (s[hi] - s[lo]) * (k - lo)


def summarise(runs, probe):
    stages = ([n for n, _ in STAGES] if probe == "full" else []) + ["model"]
    out = {}
    for mode in MODES:
        mine = [r for r in runs if r["mode"] == mode]
        per = {"cumulative": {}, "share": {}, "scan": {}}
        for kind in ("cumulative", "share"):
            for s in stages:
                pooled, run_medians = [], []
                for r in mine:
                    cum, share, _ = latencies(r, probe)
                    vals = [row[s] for row in (cum if kind == "cumulative" else share).values() if s in row]
                    pooled += vals
                    if vals:
                        run_medians.append(statistics.median(vals))
                per[kind][s] = {
                    "median": pct(pooled, 0.5), "p90": pct(pooled, 0.9), "n": len(pooled),
                    "run_medians": run_medians,
                }
        for r in mine:
            for k, v in latencies(r, probe)[2].items():
                per["scan"].setdefault(k, []).append(v)
        out[mode] = per
    return stages, out


def fmt(x):
    return "-" if x != x else "%.0f" % x


def print_tables(stages, summary, runs, probe):
    p, n = summary["process"], summary["nodelet"]
    titles = {
        "cumulative": "latency after the view left view_selector, ms (median / p90 over views x runs; per-run medians)",
        "share": "each stage's share (its output - the previous output), ms",
    }
    for kind in ("cumulative", "share") if probe == "full" else ("cumulative",):
        print("\n" + titles[kind])
        print("| stage output | process med / p90 | nodelet med / p90 | nodelet / process | process run medians | nodelet run medians |")
        print("|---|---|---|---|---|---|")
        for s in stages:
            a, b = p[kind][s], n[kind][s]
            ratio = b["median"] / a["median"] if a["median"] and a["median"] == a["median"] else float("nan")
            print("| %s | %s / %s | %s / %s | %.2f | %s | %s |" % (
                s, fmt(a["median"]), fmt(a["p90"]), fmt(b["median"]), fmt(b["p90"]), ratio,
                ", ".join(fmt(x) for x in a["run_medians"]), ", ".join(fmt(x) for x in b["run_medians"])))
    print("\nonce per scan, ms (median of runs; min-max)")
    print("| step | process | nodelet |")
    print("|---|---|---|")
    keys = sorted(set(p["scan"]) | set(n["scan"]))
    for k in keys:
        cells = []
        for m in (p, n):
            v = m["scan"].get(k, [])
            cells.append("%s (%s-%s)" % (fmt(statistics.median(v)), fmt(min(v)), fmt(max(v))) if v else "-")
        print("| %s | %s | %s |" % (k, cells[0], cells[1]))
    print("\nruns:")
    for r in runs:
        final = (r["events"] or {}).get("final") or {}
        print("  %-7s rep %d: %.0f s wall, load %.1f -> %.1f, model %s (%s views of %s taken)" % (
            r["mode"], r["rep"], r["wall_s"], r["loadavg_before"][0], r["loadavg_after"][0],
            final.get("stage", "none"), final.get("views", "?"), final.get("views_taken", "?")))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--views", type=int, default=10, help="views in the simulated scan (each bag frame is one)")
    ap.add_argument("--object", default="cylinder", help="kinect3d simulate --object")
    ap.add_argument("--sensor", default="kinect1")
    ap.add_argument("--rate", type=float, default=0.25,
                    help="rosbag play rate; the bag has a frame a second, so 1/rate s between views (the stages "
                         "should be idle when a view arrives: latency, not backlog)")
    ap.add_argument("--start-delay", type=float, default=10.0, help="s before the bag plays (nodes subscribe)")
    ap.add_argument("--reps", type=int, default=3, help="runs per mode")
    ap.add_argument("--modes", default="process,nodelet")
    ap.add_argument("--probe", choices=["full", "light"], default="full",
                    help="full: every stage's view topic; light: scan/taken and model/status only")
    ap.add_argument("--timeout", type=float, default=600.0, help="s per run before giving up")
    ap.add_argument("--json", help="write every run's arrivals and the summary here")
    ap.add_argument("--keep", action="store_true", help="keep the scan, the logs and the models")
    ap.add_argument("--probe-out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.probe_out:
        return run_probe(args)

    if not shutil.which("roslaunch") or "ROS_PACKAGE_PATH" not in os.environ:
        sys.exit("bench_graph: source the workspace's devel/setup.bash first (roslaunch and the kinect3d package)")
    cli = subprocess.run(["catkin_find", "--first-only", "--libexec", "kinect3d", "kinect3d"],
                         capture_output=True, text=True).stdout.strip()
    if not cli:
        sys.exit("bench_graph: the kinect3d CLI is not built (catkin_find kinect3d kinect3d found nothing)")
    modes = [m for m in args.modes.split(",") if m]
    for m in modes:
        if m not in MODES:
            sys.exit("bench_graph: mode %s unknown (process, nodelet)" % m)
    work = tempfile.mkdtemp(prefix="kinect3d_bench_graph_")
    scan, bag = os.path.join(work, "scan"), os.path.join(work, "scan.bag")
    sim = subprocess.run([cli, "simulate", "--out", scan, "--object", args.object, "--views", str(args.views),
                          "--sensor", args.sensor, "--bag", bag], stdout=subprocess.DEVNULL)
    if sim.returncode != 0:
        shutil.rmtree(work, ignore_errors=True)
        sys.exit("bench_graph: kinect3d simulate failed (exit %d); no scan to replay" % sim.returncode)
    print("bench_graph: %d-view %s scan (%s), rate %g (%.1f s between views), %d runs per mode, probe %s, %d cores" %
          (args.views, args.object, args.sensor, args.rate, 1.0 / args.rate, args.reps, args.probe, os.cpu_count()))
    runs = []
    try:
        for rep in range(args.reps):
            for mode in modes:
                r = one_run(args, bag, mode, rep, work)
                final = (r["events"] or {}).get("final") or {}
                print("  %s rep %d: %.0f s, load %.1f, model %s" % (mode, rep, r["wall_s"], r["loadavg_after"][0],
                                                                   final.get("stage", "none")), flush=True)
                runs.append(r)
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    if set(modes) != set(MODES):
        print("bench_graph: both modes are needed for the table")
        return 0
    stages, summary = summarise(runs, args.probe)
    print_tables(stages, summary, runs, args.probe)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"args": vars(args), "cores": os.cpu_count(), "summary": summary,
                       "runs": [{k: v for k, v in r.items() if k != "run_dir"} for r in runs]}, f, indent=1)
        print("wrote " + args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
