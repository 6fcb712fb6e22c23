#!/usr/bin/python3
"""Benchmark of tracker_node in a running sim (not a test): sustained rate and the latency from a target's arrival to
its setpoint, on sim2a_multiple_obstacles (3 obstacles), with the tracker, the robot simulator and the targets at
--rate Hz (default 500).

Starts sim.launch headless on its own ROS master, warms up, then records every TrackingStatus for --duration s
(default 60) and prints:
  - sustained rate: control steps per second (the node's step counter); missed cycles: control periods without a step
    (a gap between two steps longer than 1.5 periods misses round(gap / period) - 1 cycles; statuses this script
    failed to receive are counted apart, from the step counter, and are not missed cycles);
  - latency, target arrival in tracker_node -> setpoint published (measured in the node, steady clock): median, p99,
    max;
  - end-to-end latency, target stamped by trajectory_publisher -> TrackingStatus received here (two TCPROS hops and
    this Python subscriber's scheduling on top of the above);
  - solve time of the core step;
  - the gaps longer than 1.5 periods, and the machine baseline: cyclictest (rt-tests) for the same duration and period
    before the run, which shows how often this machine fails to wake even a bare realtime thread in time.
usage: scripts/bench_tracker_node.py [--rate HZ] [--duration S] [--warmup S] [--scenario NAME] [--realtime-priority P]
                                     [--cpu-dma-latency US] [--cpu-affinity CPU] [--no-baseline] [--dump FILE]
"""
import argparse
import math
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

import yaml


def pct(v, p):
    if not v:
        return float("nan")
    s = sorted(v)
    return s[min(len(s) - 1, max(0, int(math.ceil(p / 100.0 * len(s))) - 1))]


def free_port():
    s = socket.socket()
    s.bind(("localhost", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def machine_baseline(period, duration, priority, cpu_latency, cpu):
    """Wake-up latency of a bare periodic SCHED_FIFO thread (cyclictest, rt-tests) on this machine, with nothing
    else of ours running: the floor under any missed-cycle count (a virtual machine's stalls show here)."""
    try:
        # cyclictest requests a 0 us CPU wake-up latency unless --laptop; match the tracker's settings.
        extra = ([] if cpu_latency == 0 else ["--laptop"]) + (["-a", str(cpu)] if cpu >= 0 else [])
        out = subprocess.run(["cyclictest", "-m", "-q", "-p", str(priority), "-i", str(int(period * 1e6)), "-t", "1",
                              "-D", str(int(duration)), "-h", "200000"] + extra, capture_output=True, text=True,
                             timeout=duration + 30).stdout
    except (OSError, subprocess.TimeoutExpired) as e:
        return "not measured (%s)" % e
    late = total = 0
    mx = float("nan")
    for line in out.splitlines():
        if line.startswith("# Max Latencies:"):
            mx = float(line.split()[-1])
        elif line.startswith("# Total:"):
            total = int(line.split()[-1])
        elif line and not line.startswith("#"):
            f = line.split()
            if len(f) >= 2 and int(f[0]) >= period * 1e6:
                late += int(f[1])
    where = "CPU %d" % cpu if cpu >= 0 else "not pinned"
    request = "cpu_dma_latency 0 us" if cpu_latency == 0 else "no latency request (--laptop)"
    return ("cyclictest, SCHED_FIFO %d, %.0f us period, %.0f s, %s, %s, idle: %d wake-ups of %d later than one "
            "period, max wake-up latency %.0f us" % (priority, period * 1e6, duration, where, request, late, total, mx))


def main():
    ap = argparse.ArgumentParser(description="tracker_node rate and latency benchmark")
    ap.add_argument("--rate", type=float, default=500.0)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--warmup", type=float, default=8.0)
    ap.add_argument("--scenario", default="sim2a_multiple_obstacles")
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the machine baseline (cyclictest for the same duration and period before the run)")
    ap.add_argument("--realtime-priority", type=int, default=20,
                    help="SCHED_FIFO priority of tracker_node, as on the robot (0: normal scheduling)")
    ap.add_argument("--cpu-dma-latency", type=int, default=0,
                    help="us, CPU wake-up latency tracker_node requests (/dev/cpu_dma_latency) as on the robot; 0: "
                         "idle CPUs poll, as cyclictest does for the baseline; -1: no request")
    ap.add_argument("--cpu-affinity", type=int, default=(os.cpu_count() or 1) - 1 if (os.cpu_count() or 1) > 1 else -1,
                    help="CPU tracker_node's threads are pinned to, as a core kept for the control loop on the robot "
                         "(default: the last CPU; -1: not pinned); the baseline's cyclictest thread is pinned the same")
    ap.add_argument("--dump", metavar="FILE",
                    help="also write every recorded status as CSV (receipt time, stamp, latency_us, target_stamp, "
                         "solve_time_us, status, steps) to FILE, to study the gaps")
    a = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "config", "tracker_node.yaml")) as f:
        cfg = yaml.safe_load(f)
    period = 1.0 / a.rate
    baseline = None if a.no_baseline else machine_baseline(period, a.duration, max(1, a.realtime_priority),
                                                           a.cpu_dma_latency, a.cpu_affinity)
    cfg["max_time"] = min(cfg["max_time"], 0.75 * period)  # the solver budget must fit in the period
    tmp = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    yaml.safe_dump(cfg, tmp)
    tmp.close()
    port = free_port()
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
    log = open(os.path.join(tempfile.gettempdir(), "bench_tracker_node.log"), "w")
    sim = subprocess.Popen(["roslaunch", "-p", str(port), "continuum_avoidance", "sim.launch", "rviz:=false",
                            "loop:=true", "scenario:=" + a.scenario, "tracker_rate:=%g" % a.rate,
                            "target_rate:=%g" % a.rate, "tracker_config:=" + tmp.name,
                            "tracker_realtime_priority:=%d" % a.realtime_priority,
                            "tracker_cpu_dma_latency:=%d" % a.cpu_dma_latency,
                            "tracker_cpu_affinity:=%d" % a.cpu_affinity],
                           stdout=log, stderr=subprocess.STDOUT, preexec_fn=os.setsid)
    try:
        import rospy
        from continuum_avoidance.msg import TrackingStatus
        time.sleep(3.0)
        rospy.init_node("bench_tracker_node", anonymous=True, disable_signals=True)
        lock = threading.Lock()
        rec = {"on": False, "rows": []}

        def cb(s):
            t = time.time()
            with lock:
                if rec["on"]:
                    rec["rows"].append((t, s.header.stamp.to_sec(), s.latency_us, s.target_stamp.to_sec(),
                                        s.solve_time_us, s.status_name, s.steps))
        rospy.Subscriber("tracking_status", TrackingStatus, cb, queue_size=10000, tcp_nodelay=True)
        time.sleep(a.warmup)
        with lock:
            rec["on"] = True
        t0 = time.time()
        time.sleep(a.duration)
        with lock:
            rec["on"] = False
            rows = list(rec["rows"])
        t1 = time.time()
    finally:
        os.killpg(sim.pid, signal.SIGINT)
        try:
            sim.wait(20)
        except subprocess.TimeoutExpired:
            os.killpg(sim.pid, signal.SIGKILL)
        os.unlink(tmp.name)
    if a.dump:
        with open(a.dump, "w") as f:
            f.write("received,stamp,latency_us,target_stamp,solve_time_us,status,steps\n")
            for r in rows:
                f.write("%.6f,%.6f,%.1f,%.6f,%.1f,%s,%d\n" % r)
    steps = [r for r in rows if r[6] > 0]
    if len(steps) < 2:
        print("no tracker steps recorded (see %s)" % log.name, file=sys.stderr)
        return 1
    span = steps[-1][1] - steps[0][1]
    # A cycle is missed when a control period passes without a step. Statuses this script did not receive (its
    # subscriber fell behind) are not missed cycles: the node's step counter says how many steps lie between two
    # received statuses, and only the periods beyond those count.
    gaps, missed, lost = [], 0, 0
    for a_, b in zip(steps, steps[1:]):
        dn = b[6] - a_[6]
        if dn <= 0:
            continue
        g = b[1] - a_[1]
        lost += dn - 1
        if dn == 1:
            gaps.append(g)
        missed += max(0, int(round(g / period)) - dn) if g > (dn + 0.5) * period else 0
    lat = [r[2] for r in steps if r[2] >= 0]
    e2e = [1e6 * (r[0] - r[3]) for r in steps if r[2] >= 0 and r[3] > 0]
    solve = [r[4] for r in steps if r[4] > 0]
    statuses = {}
    for r in steps:
        statuses[r[5]] = statuses.get(r[5], 0) + 1
    print("tracker_node benchmark: scenario %s, rate %g Hz (targets and robot simulator at the same rate), %.1f s, "
          "tracker SCHED_FIFO priority %d, cpu_dma_latency %d us, %s"
          % (a.scenario, a.rate, t1 - t0, a.realtime_priority, a.cpu_dma_latency,
             "pinned to CPU %d" % a.cpu_affinity if a.cpu_affinity >= 0 else "not pinned"))
    nsteps = steps[-1][6] - steps[0][6] + 1
    print("  steps %d over %.2f s: sustained rate %.1f Hz; cycles expected %d; missed cycles %d; longest gap "
          "between consecutive steps %.2f ms; target-triggered steps %d, timer steps %d; statuses not received "
          "by this script %d" % (nsteps, span, (nsteps - 1) / span, int(round(span / period)) + 1, missed,
                                 1e3 * max(gaps) if gaps else float("nan"), len(lat), len(steps) - len(lat), lost))
    print("  latency target arrival -> setpoint published (in tracker_node) [us]: median %.0f, p99 %.0f, max %.0f"
          % (pct(lat, 50), pct(lat, 99), max(lat) if lat else float("nan")))
    print("  end-to-end target stamp -> status received by this script [us]:      median %.0f, p99 %.0f, max %.0f"
          % (pct(e2e, 50), pct(e2e, 99), max(e2e) if e2e else float("nan")))
    print("  core solve time per step [us]:                                       median %.0f, p99 %.0f, max %.0f"
          % (pct(solve, 50), pct(solve, 99), max(solve) if solve else float("nan")))
    print("  statuses: %s" % ", ".join("%s %d" % kv for kv in sorted(statuses.items())))
    long_gaps = sorted((g for g in gaps if g > 1.5 * period), reverse=True)
    print("  gaps longer than 1.5 periods: %d; the longest [ms]: %s"
          % (len(long_gaps), ", ".join("%.1f" % (1e3 * g) for g in long_gaps[:8])))
    if baseline:
        print("  machine baseline: %s" % baseline)
    return 0


if __name__ == "__main__":
    sys.exit(main())
