#!/usr/bin/python3
"""Convergence study: runs one case at four or more resolutions, each twice as fine as the last,
and writes OUTDIR/CASE.md (the table: resolution, figures, wall time; the observed order from the
three finest; the Richardson estimate with its error bar), OUTDIR/CASE.json and OUTDIR/CASE.png
(log-log: the estimated error against the resolution, and against the wall time).

    bench/convergence.py CASE OUTDIR [--levels N] [--coarsest N] [--threads N] [--binary B]
    bench/convergence.py --list

Runs are kept in OUTDIR/CASE_runs/<resolution>/ and reused when their used parameters match
(a long study can be stopped and continued). Every run uses --threads N (default 2: results do
not depend on the thread count, so both cores serve the finest runs).

Two kinds of figure:
- an error against an exact solution (Sod's l1_density): the observed order between two
  resolutions is log2(e_coarse / e_fine); no extrapolation is needed;
- a figure without an exact value (a residual velocity): with the three finest values f1, f2, f3
  (ratio r = 2), the observed order p = log(|f1 - f2| / |f2 - f3|) / log r when the differences
  have the same sign (monotone convergence), the Richardson estimate f_R = f3 + (f3 - f2) /
  (r^p - 1), and every resolution's error bar Fs |f - f_R| / |f_R| with the safety factor
  Fs = 1.25 of Roache's grid convergence index (three resolutions, an order between 0.5 and 4);
  otherwise (oscillating, or an order outside [0.5, 4]) the study says so, takes f_R = f3 and the
  error bar Fs = 3 times the largest difference from f3 of the three finest.
"""
import argparse
import hashlib
import json
import math
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER_SPACING = ["Bodies/plate/Spacing", "Bodies/projectile/Spacing"]
NO_PICTURES = ["Output/Write snapshots=false", "Output/Picture times="]



def paper_case(variant, scene, overrides=()):
    """The founding paper's case (cases/paper_penetration/SCENE) with overrides, at 25 / 50 /
    100 / 200 per mm; the shipped 10 um is 100 per mm."""
    return dict(title="Paper penetration, r-z, " + variant,
                scene="cases/paper_penetration/" + scene,
                figures=["residual_velocity", "hole_radius"], spacing=PAPER_SPACING,
                resolutions=[25000, 50000, 100000, 200000], fixed=NO_PICTURES + list(overrides),
                shipped=100000)


# name: scene, figures (the first is the headline), spacing entries, the resolutions (1/spacing,
# coarsest first; --levels takes as many as asked, doubling beyond the list), fixed overrides,
# exact (the figures are errors against an exact solution), shipped (the scene's own resolution).
CASES = {
    "paper_hydro": paper_case("hydrodynamic (Strength = none, as shipped)", "sph.prm"),
    "paper_jc": paper_case("Johnson-Cook strength", "sph.prm",
                           ["Materials/steel/Strength=johnson-cook"]),
    "paper_jc_fracture": paper_case("Johnson-Cook strength and fracture (the modes' comparison)",
                                    "sph.prm", ["Materials/steel/Strength=johnson-cook",
                                                "Materials/steel/Failure=johnson-cook"]),
    "paper_fem": paper_case("FEM-only (large-deformation solid, contact, erosion)", "fem.prm"),
    "paper_hybrid": paper_case("hybrid (SPH zone + FE far field)", "hybrid.prm"),
    "wide_plate": dict(paper_case("", "sph.prm"), scene="cases/wide_plate/sph.prm",
                       title="Wide plate (4 mm radius), r-z, Johnson-Cook, pure SPH"),
    "sod": dict(
        title="Sod shock tube, 1D (L1 density error against the exact solution)",
        scene="cases/sod/sod_1d.prm", figures=["l1_density", "l1_velocity", "l1_pressure"],
        spacing=["Bodies/left/Spacing", "Bodies/right/Spacing"],
        resolutions=[200, 400, 800, 1600, 3200], fixed=["Output/Write snapshots=false"],
        exact=True, shipped=400),
    "plate_impact": dict(
        title="Aluminium plate impact, 1D (precursor and Hugoniot state)",
        scene="cases/plate_impact/aluminium_1d.prm",
        figures=["hugoniot_velocity", "hugoniot_pressure", "precursor_speed"],
        spacing=["Bodies/flyer/Spacing", "Bodies/target/Spacing"],
        resolutions=[12500, 25000, 50000, 100000], fixed=["Output/Write snapshots=false"],
        shipped=50000),
}
SAFETY = 1.25          # Roache's Fs for a three-resolution study
SAFETY_UNSURE = 3.0    # Fs where the order cannot be trusted


def resolutions_of(case, levels, coarsest):
    r = list(case["resolutions"])
    if coarsest:
        r = [coarsest * 2 ** k for k in range(levels)]
    while len(r) < levels:
        r.append(2 * r[-1])
    return r[:levels]


def run(binary, case, n, directory, threads):
    """One run at resolution n (1/spacing), or the kept one if its parameters match."""
    overrides = case.get("fixed", []) + ["%s=%.12g" % (e, 1.0 / n) for e in case["spacing"]]
    command = [binary, os.path.join(ROOT, case["scene"]), "--quiet", "--threads", str(threads),
               "--output", directory]
    for o in overrides:
        command += ["--set", o]
    stamp = os.path.join(directory, "convergence_command.txt")
    summary = os.path.join(directory, "summary.json")
    with open(binary, "rb") as f:
        key = hashlib.sha256(f.read()).hexdigest() + " " + " ".join(command[1:])
    if os.path.exists(summary) and os.path.exists(stamp) and open(stamp).read() == key:
        with open(summary) as f:
            return json.load(f), True
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(command), result.returncode,
                                                    (result.stderr or result.stdout).strip()))
    with open(stamp, "w") as f:
        f.write(key)
    with open(summary) as f:
        return json.load(f), False


def richardson(values, ratio=2.0):
    """Observed order, Richardson estimate and its safety factor from the three finest values
    (coarsest first); (None, finest, SAFETY_UNSURE, reason) where the order cannot be trusted."""
    f1, f2, f3 = values[-3:]
    d12, d23 = f1 - f2, f2 - f3
    if d23 == 0.0 and d12 == 0.0:
        return 0.0, f3, SAFETY, "converged to round-off"
    if d12 * d23 <= 0.0:
        return None, f3, SAFETY_UNSURE, "oscillating (the differences change sign)"
    p = math.log(abs(d12) / abs(d23)) / math.log(ratio)
    if p < 0.0:
        return p, f3, SAFETY_UNSURE, "diverging (the differences grow: order %.2f)" % p
    if not 0.5 <= p <= 4.0:
        return p, f3, SAFETY_UNSURE, "order %.2f outside [0.5, 4]" % p
    return p, f3 + (f3 - f2) / (ratio ** p - 1.0), SAFETY, "monotone"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("case", nargs="?")
    parser.add_argument("outdir", nargs="?")
    parser.add_argument("--levels", type=int, default=4, help="resolutions (>= 4 asked, >= 3 run)")
    parser.add_argument("--coarsest", type=float, default=0.0,
                        help="the coarsest 1/spacing (default: the case's list)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--binary", default=os.path.join(ROOT, "build", "bin", "sphfem"))
    parser.add_argument("--list", action="store_true", help="the cases, and exit")
    args = parser.parse_args()
    if args.list:
        for name, case in CASES.items():
            print("%-13s %s: %s at 1/dx = %s" % (name, case["title"], case["figures"][0],
                                                  ", ".join("%g" % n for n in case["resolutions"])))
        return
    if args.case not in CASES or not args.outdir:
        sys.exit("convergence: give a CASE (%s) and an OUTDIR" % ", ".join(CASES))
    if args.levels < 3:
        sys.exit("convergence: --levels must be >= 3 (the order needs three resolutions)")
    if not os.access(args.binary, os.X_OK):
        sys.exit("convergence: no binary %s (bash scripts/build.sh)" % args.binary)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("convergence: python3-matplotlib is missing (bash scripts/install_dependencies.sh)")

    case = CASES[args.case]
    exact = case.get("exact", False)
    os.makedirs(args.outdir, exist_ok=True)
    rows = []
    for n in resolutions_of(case, args.levels, args.coarsest):
        directory = os.path.join(args.outdir, "%s_runs" % args.case, "%g" % n)
        os.makedirs(directory, exist_ok=True)
        s, kept = run(args.binary, case, n, directory, args.threads)
        row = dict(resolution=n, size=s.get("n_particles", s.get("n_dofs", 0)),
                   unit="particles" if "n_particles" in s else "DoFs", steps=s["n_steps"],
                   wall=s["wall_time_s"], threads=s.get("n_threads", args.threads),
                   energy_error=s.get("energy_error", float("nan")),
                   figures={k: s[k] for k in case["figures"] if k in s})
        rows.append(row)
        print("%-13s 1/dx = %-8g %s  wall %.1f s%s" % (
            args.case, n, "  ".join("%s %.6g" % kv for kv in row["figures"].items()), row["wall"],
            " (kept)" if kept else ""), flush=True)

    # Per figure: the orders and (without an exact value) the Richardson estimate and error bars.
    analysis = {}
    for figure in case["figures"]:
        values = [r["figures"].get(figure) for r in rows]
        if any(v is None for v in values):
            continue
        a = dict(values=values)
        if exact:
            a["orders"] = [math.log2(values[k] / values[k + 1])
                           if values[k] > 0 and values[k + 1] > 0 else None
                           for k in range(len(values) - 1)]
            a["order_three_finest"] = (math.log2(values[-3] / values[-1]) / 2.0
                                       if values[-3] > 0 and values[-1] > 0 else None)
        else:
            p, estimate, safety, verdict = richardson(values)
            a.update(order=p, estimate=estimate, safety=safety, verdict=verdict)
            if safety == SAFETY:
                a["error_bars"] = [safety * abs(v - estimate) / abs(estimate) if estimate else None
                                   for v in values]
            else:
                spread = max(abs(v - values[-1]) for v in values[-3:])
                a["error_bars"] = [safety * max(spread, abs(v - values[-1])) / abs(values[-1])
                                   if values[-1] else None for v in values]
        analysis[figure] = a

    revision = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True).stdout.strip()
    if subprocess.run(["git", "-C", ROOT, "diff", "--quiet", "HEAD", "--", "."],
                      capture_output=True).returncode != 0:
        revision += " with uncommitted changes"
    threads = rows[0]["threads"]
    head = case["figures"][0]
    lines = ["# Convergence: %s" % case["title"], "",
             "`bench/convergence.py %s` (revision %s), scene `%s`, %d thread(s) a run; wall time "
             "is the whole run. The shipped resolution is 1/dx = %g." % (
                 args.case, revision, case["scene"], threads, case["shipped"]), ""]
    figures = [f for f in case["figures"] if f in analysis]
    header = "| 1/dx | size | steps | " + " | ".join(figures) + " | energy error | wall s |"
    lines += [header, "|" + "---|" * (5 + len(figures))]
    for k, r in enumerate(rows):
        cells = []
        for f in figures:
            a = analysis[f]
            if exact:
                o = a["orders"][k - 1] if k > 0 else None
                cells.append("%.4g%s" % (r["figures"][f], " (order %.2f)" % o if o else ""))
            else:
                bar = a["error_bars"][k]
                cells.append("%.6g +- %.2g %%" % (r["figures"][f], 100 * bar) if bar is not None
                             else "%.6g" % r["figures"][f])
        lines.append("| %g%s | %d %s | %d | %s | %.2g | %.1f |" % (
            r["resolution"], " (shipped)" if r["resolution"] == case["shipped"] else "", r["size"],
            r["unit"], r["steps"], " | ".join(cells), r["energy_error"], r["wall"]))
    lines.append("")
    for f in figures:
        a = analysis[f]
        if exact:
            lines.append("- **%s**: orders between successive resolutions %s; from the three "
                         "finest %s." % (f, ", ".join("%.2f" % o if o else "-" for o in a["orders"]),
                                          "%.2f" % a["order_three_finest"]
                                          if a["order_three_finest"] else "-"))
        else:
            if a["safety"] == SAFETY:
                lines.append("- **%s**: %s; observed order %.2f from the three finest; Richardson "
                             "estimate %.6g; error bars: Fs = %.2f times the distance to it." % (
                                 f, a["verdict"], a["order"], a["estimate"], a["safety"]))
            else:
                lines.append("- **%s**: %s; no Richardson estimate; error bars: Fs = %.0f times "
                             "the largest difference from the finest run among the three finest." % (
                                 f, a["verdict"], a["safety"]))
    with open(os.path.join(args.outdir, "%s.md" % args.case), "w") as out:
        out.write("\n".join(lines) + "\n")
    with open(os.path.join(args.outdir, "%s.json" % args.case), "w") as out:
        json.dump(dict(case=args.case, title=case["title"], revision=revision, rows=rows,
                       analysis=analysis, shipped=case["shipped"]), out, indent=1)

    # The plot: the headline figure's (estimated) error against resolution and wall time.
    figure, axes = plt.subplots(1, 2, figsize=(10, 4))
    a = analysis[head]
    n = [r["resolution"] for r in rows]
    wall = [r["wall"] for r in rows]
    if exact:
        errors = a["values"]
        label = head
    else:
        errors = [abs(v - a["estimate"]) / abs(a["estimate"]) for v in a["values"]]
        label = "|%s - Richardson| / Richardson" % head
    points = [(x, w, e) for x, w, e in zip(n, wall, errors) if e > 0]
    if points:
        axes[0].loglog([p[0] for p in points], [p[2] for p in points], "o-", label=args.case)
        x0, e0 = points[0][0], points[0][2]
        for order, style in ((1, ":"), (2, "--")):
            axes[0].loglog([x0, n[-1]], [e0, e0 * (x0 / n[-1]) ** order], "k" + style, lw=0.8,
                           label="order %d" % order)
        axes[1].loglog([p[1] for p in points], [p[2] for p in points], "o-", label=args.case)
    axes[0].set_xlabel("1/dx (1/m)" if not exact else "1/dx")
    axes[0].set_ylabel(label)
    axes[1].set_xlabel("wall time (s, %d threads)" % rows[0]["threads"])
    axes[1].set_ylabel(label)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    figure.suptitle(case["title"], fontsize=10)
    figure.tight_layout()
    figure.savefig(os.path.join(args.outdir, "%s.png" % args.case), dpi=100)
    print("convergence: wrote %s/%s.md, .json and .png" % (args.outdir, args.case))


if __name__ == "__main__":
    main()
