#!/usr/bin/python3
"""The L2 difference of gauge velocity histories against a reference run.

    tools/compare_gauges.py REFERENCE_OUTDIR OUTDIR... [--gauge 0] [--component y] [--until T]

Each OUTDIR is a run's output folder with gauges.csv: a FE run's (t, per gauge u_x, u_y, v_x,
v_y, per body a wall force) or a particle / hybrid run's (t, per gauge v_x, v_y, s_xx, s_yy,
s_xy). The other runs' velocity is interpolated linearly onto the reference's times (up to the
shorter end, or --until); printed per run: || v - v_ref ||_2 / || v_ref ||_2 over that window,
and the peak velocities. Standard library only.
"""
import argparse
import bisect
import math
import os
import sys


def read_velocity(outdir, gauge, component):
    """(times, velocities) of gauge `gauge`, component 0 (x) or 1 (y), from OUTDIR/gauges.csv."""
    path = os.path.join(outdir, "gauges.csv")
    with open(path) as f:
        lines = [line.strip() for line in f if line.strip()]
    header = lines[0].lstrip("#").replace(" ", "").split(",")
    rows = [line for line in lines[1:] if not line.startswith("#")]
    name = "g%d_v%s" % (gauge, "xy"[component])
    if name not in header:
        sys.exit("compare_gauges: %s has no column %s" % (path, name))
    column = header.index(name)
    t, v = [], []
    for row in rows:
        values = [float(x) for x in row.split(",")]
        t.append(values[0])
        v.append(values[column])
    return t, v


def interpolate(t, v, x):
    k = bisect.bisect_left(t, x)
    if k <= 0:
        return v[0]
    if k >= len(t):
        return v[-1]
    w = (x - t[k - 1]) / (t[k] - t[k - 1]) if t[k] > t[k - 1] else 0.0
    return (1.0 - w) * v[k - 1] + w * v[k]


def l2_difference(reference, other, until):
    """Relative L2 difference on the reference's times up to `until` (trapezoidal)."""
    t_ref, v_ref = reference
    t, v = other
    end = min(t_ref[-1], t[-1], until)
    num = den = 0.0
    for k in range(1, len(t_ref)):
        if t_ref[k] > end:
            break
        dt = t_ref[k] - t_ref[k - 1]
        d0 = interpolate(t, v, t_ref[k - 1]) - v_ref[k - 1]
        d1 = interpolate(t, v, t_ref[k]) - v_ref[k]
        num += 0.5 * dt * (d0 * d0 + d1 * d1)
        den += 0.5 * dt * (v_ref[k - 1] ** 2 + v_ref[k] ** 2)
    return math.sqrt(num / den) if den > 0.0 else float("nan"), end


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("reference")
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--gauge", type=int, default=0)
    parser.add_argument("--component", choices=("x", "y"), default="y")
    parser.add_argument("--until", type=float, default=float("inf"), help="end of the window (s)")
    args = parser.parse_args()
    component = "xy".index(args.component)
    reference = read_velocity(args.reference, args.gauge, component)
    print("reference %s: peak |v_%s| %.4g m/s" % (args.reference, args.component,
                                                   max(abs(x) for x in reference[1])))
    for run in args.runs:
        other = read_velocity(run, args.gauge, component)
        difference, end = l2_difference(reference, other, args.until)
        print("%s: L2 difference %.4f (to t = %.3g s), peak |v_%s| %.4g m/s" % (
            run, difference, end, args.component, max(abs(x) for x in other[1])))


if __name__ == "__main__":
    main()
