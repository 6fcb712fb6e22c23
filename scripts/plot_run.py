#!/usr/bin/python3
"""Plots a tracker run (the CSV of `cr_cli track` or of the ROS demo) in one figure:
3D target and tip paths (tip coloured by status), tip error, minimum clearance against the safety margin, and solve
time per step.

usage: plot_run.py RUN.csv OUT.png [--margin METRES] [--title TEXT]
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STATUS_COLOURS = {
    "TRACKING": "#2ca02c", "LIMITED": "#1f77b4", "BLOCKED": "#ff7f0e", "UNREACHABLE": "#9467bd",
    "RECOVERING": "#d62728", "HOLD": "#8c564b", "INVALID_INPUT": "#7f7f7f",
}
REQUIRED = ["step", "t", "target_x", "target_y", "target_z", "tip_x", "tip_y", "tip_z", "error", "min_clearance",
            "solve_time_us", "evaluations", "status"]


def load(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in REQUIRED if c not in (reader.fieldnames or [])]
        if missing:
            raise SystemExit("%s: missing columns %s" % (path, ", ".join(missing)))
        rows = list(reader)
    if not rows:
        raise SystemExit("%s: no rows" % path)
    return rows


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--margin", type=float, default=None, help="safety margin [m] drawn on the clearance plot")
    ap.add_argument("--title", default=None)
    a = ap.parse_args(argv)
    rows = load(a.csv)
    fl = lambda k: [float(r[k]) for r in rows]  # noqa: E731
    t = fl("t")
    status = [r["status"] for r in rows]
    fig = plt.figure(figsize=(15, 8))
    fig.suptitle(a.title or a.csv)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(fl("target_x"), fl("target_y"), fl("target_z"), "k--", lw=1, label="target")
    tx, ty, tz = fl("tip_x"), fl("tip_y"), fl("tip_z")
    ax.plot(tx, ty, tz, color="0.6", lw=0.8)
    for st, col in STATUS_COLOURS.items():
        idx = [i for i, s in enumerate(status) if s == st]
        if idx:
            ax.scatter([tx[i] for i in idx], [ty[i] for i in idx], [tz[i] for i in idx], s=6, color=col,
                       label="tip: %s (%d)" % (st, len(idx)))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]", labelpad=2)
    # Equal scale on the three axes, so that the paths are not distorted.
    pts = [fl("target_x") + tx, fl("target_y") + ty, fl("target_z") + tz]
    lo = [min(p) for p in pts]
    hi = [max(p) for p in pts]
    half = max(0.5 * (h - l) for l, h in zip(lo, hi)) or 0.05
    for setter, l, h in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), lo, hi):
        c = 0.5 * (l + h)
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.legend(loc="upper left", fontsize=8)
    err = [e * 1000 for e in fl("error")]
    ax1 = fig.add_subplot(3, 2, 2)
    ax1.semilogy(t, [max(e, 1e-9) for e in err], lw=0.8)
    ax1.set_ylabel("tip error [mm]")
    ax1.grid(True, which="both", alpha=0.3)
    ax2 = fig.add_subplot(3, 2, 4, sharex=ax1)
    clr = [c * 1000 if math.isfinite(c) else float("nan") for c in fl("min_clearance")]
    ax2.plot(t, clr, lw=0.8, label="min clearance")
    if a.margin is not None:
        ax2.axhline(a.margin * 1000, color="r", ls="--", lw=1, label="safety margin")
    ax2.set_ylabel("clearance [mm]")
    ax2.legend(fontsize=8)
    ax2.grid(True, alpha=0.3)
    ax3 = fig.add_subplot(3, 2, 6, sharex=ax1)
    st_us = fl("solve_time_us")
    ax3.plot(t, st_us, lw=0.8)
    srt = sorted(st_us)
    med, p99 = srt[len(srt) // 2], srt[min(len(srt) - 1, int(0.99 * (len(srt) - 1)))]
    ax3.set_title("solve time: median %.0f us, p99 %.0f us, max %.0f us" % (med, p99, srt[-1]), fontsize=9)
    ax3.set_ylabel("solve time [us]")
    ax3.set_xlabel("t [s]")
    ax3.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)
    print("wrote %s (%d steps)" % (a.png, len(rows)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
