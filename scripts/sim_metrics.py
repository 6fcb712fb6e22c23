#!/usr/bin/python3
"""ROS node of sim.launch metrics:=true: records every tracker step (TrackingStatus + setpoint) from the first step
to the end of the trajectory, writes them as a CSV with the columns of `cr_cli track`
(and the table next to it, CSV_metrics.txt) (so scripts/plot_run.py can
plot it), prints a metrics table (steps, error, min clearance, solve time median/p99/max, statuses), optionally
writes the plot, and exits (the node is required="true": the launch stops with it).

Private parameters: csv (path), plot (PNG path, empty: none), scenario (name, for the table), tail (s after the
trajectory is done, default 0.3), timeout (s, default 600: give up and report what was recorded).
"""
import csv
import math
import os
import subprocess
import sys

import rospy
from std_msgs.msg import Bool

from continuum_avoidance.msg import Configuration, TrackingStatus


def percentile(values, p):
    if not values:
        return float("nan")
    v = sorted(values)
    k = min(len(v) - 1, max(0, int(math.ceil(p / 100.0 * len(v))) - 1))
    return v[k]


class Metrics:
    def __init__(self):
        self.csv = rospy.get_param("~csv")
        self.plot = rospy.get_param("~plot", "")
        self.scenario = rospy.get_param("~scenario", "")
        self.tail = float(rospy.get_param("~tail", 0.3))
        self.timeout = float(rospy.get_param("~timeout", 600.0))
        self.setpoints = {}
        self.rows = []
        self.margin = None
        self.done_at = None
        self.started = rospy.Time.now()
        rospy.Subscriber("setpoint", Configuration, self.on_setpoint, queue_size=1000, tcp_nodelay=True)
        rospy.Subscriber("tracking_status", TrackingStatus, self.on_status, queue_size=1000, tcp_nodelay=True)
        rospy.Subscriber("trajectory_publisher/done", Bool, self.on_done, queue_size=1)

    def on_setpoint(self, m):
        self.setpoints[m.header.stamp] = (list(m.theta), list(m.phi))

    def on_status(self, s):
        if self.done_at is not None:
            return
        if s.steps == 0 and s.status == TrackingStatus.HOLD:
            return  # waiting for the inputs: not a control step yet
        self.margin = s.safety_margin
        self.rows.append(s)

    def on_done(self, m):
        if m.data and self.done_at is None:
            self.done_at = rospy.Time.now()

    def finished(self):
        now = rospy.Time.now()
        if self.done_at is not None and (now - self.done_at).to_sec() > self.tail:
            return True
        return (now - self.started).to_sec() > self.timeout

    def write(self):
        n = None
        with open(self.csv, "w", newline="") as f:
            w = csv.writer(f)
            t0 = self.rows[0].header.stamp.to_sec() if self.rows else 0.0
            for i, s in enumerate(self.rows):
                q = self.setpoints.get(s.header.stamp)
                if n is None:
                    n = len(q[0]) if q else 0
                    head = ["step", "t", "target_x", "target_y", "target_z", "tip_x", "tip_y", "tip_z", "error",
                            "min_clearance", "solve_time_us", "evaluations", "status"]
                    for k in range(n):
                        head += ["theta_%d" % (k + 1), "phi_%d" % (k + 1)]
                    w.writerow(head)
                row = [i, "%.6f" % (s.header.stamp.to_sec() - t0), s.target.x, s.target.y, s.target.z, s.tip.x,
                       s.tip.y, s.tip.z, s.error, s.min_clearance, s.solve_time_us, s.evaluations, s.status_name]
                for k in range(n):
                    row += [q[0][k], q[1][k]] if q else ["nan", "nan"]
                w.writerow(row)

    def table(self):
        rows = self.rows
        solved = [s for s in rows if s.evaluations > 0 or s.solve_time_us > 0]
        st = [s.solve_time_us for s in solved]
        err = [s.error for s in rows if math.isfinite(s.error)]
        terr = [s.error for s in rows if s.status == TrackingStatus.TRACKING]
        clr = [s.min_clearance for s in rows if math.isfinite(s.min_clearance)]
        counts = {}
        for s in rows:
            counts[s.status_name] = counts.get(s.status_name, 0) + 1
        margin = self.margin if self.margin is not None else float("nan")
        viol = sum(1 for c in clr if c < margin)
        lines = [
            ("scenario", self.scenario),
            ("steps", "%d" % len(rows)),
            ("error mean / max [mm]", "%.3f / %.3f" % (1e3 * sum(err) / len(err), 1e3 * max(err)) if err else "-"),
            ("error on TRACKING mean / max [mm]",
             "%.4f / %.4f" % (1e3 * sum(terr) / len(terr), 1e3 * max(terr)) if terr else "-"),
            ("min clearance [mm] (margin %.1f mm)" % (1e3 * margin), "%.3f" % (1e3 * min(clr)) if clr else "-"),
            ("margin violations", "%d" % viol),
            ("solve time median / p99 / max [us]",
             "%.0f / %.0f / %.0f" % (percentile(st, 50), percentile(st, 99), max(st)) if st else "-"),
            ("statuses", ", ".join("%s %d" % kv for kv in sorted(counts.items()))),
        ]
        w = max(len(k) for k, _ in lines)
        out = ["", "=" * (w + 40), "sim.launch metrics"]
        out += ["  %-*s  %s" % (w, k, v) for k, v in lines]
        out += ["  %-*s  %s" % (w, "CSV", self.csv), "=" * (w + 40)]
        return "\n".join(out)


def main():
    rospy.init_node("sim_metrics")
    m = Metrics()
    r = rospy.Rate(20)
    while not rospy.is_shutdown() and not m.finished():
        r.sleep()
    if not m.rows:
        print("[sim_metrics] no tracker step was recorded", file=sys.stderr)
        sys.exit(1)
    m.write()
    table = m.table()
    print(table)
    with open(os.path.splitext(m.csv)[0] + "_metrics.txt", "w") as f:
        f.write(table.strip() + "\n")
    sys.stdout.flush()
    if m.plot:
        script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "plot_run.py")
        if os.path.exists(script):
            args = ["/usr/bin/python3", script, m.csv, m.plot]
            if m.margin is not None:
                args += ["--margin", str(m.margin)]
            rc = subprocess.call(args)
            print("[sim_metrics] plot %s (%s)" % (m.plot, "ok" if rc == 0 else "plot_run.py exit %d" % rc))
        else:
            print("[sim_metrics] scripts/plot_run.py not found: no plot")
    rospy.signal_shutdown("trajectory done")


if __name__ == "__main__":
    main()
