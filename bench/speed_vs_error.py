#!/usr/bin/python3
"""Speed against error: runs every verification case at several resolutions, for each scheme
variant and mode, and writes OUTDIR/speed_vs_error.md (the table) and OUTDIR/speed_vs_error.png
(log-log error against wall time, one panel per case, one line per mode/variant).

    bench/speed_vs_error.py OUTDIR [--quick | --smoke] [--binary build/bin/sphfem]

--quick (the default) finishes in a few minutes on the 2-core development machine; the full run
adds finer resolutions; --smoke (two resolutions of two cases) is what the test suite runs.
Wall time is the whole run (set-up included) on one core; the rate is particle-steps or
DoF-steps per second of the step loop, per core. Errors are against the analytic references of
DESIGN.md section 8, as each scene's Analysis computes them.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# case: (title, scene, error key, extra columns, [(mode/variant label, [overrides][, scene])],
#        resolution entry, {level: [resolutions]}); a variant's own scene replaces the case's.
# "reference": the finest run of each variant is the reference of its coarser runs, or, with
# "shared_reference", the first variant's finest run is the reference of all variants.
UNCORRECTED = ["SPH/Corrected forces=false", "SPH/Corrected continuity=false"]
SOD_VARIANTS = [
    ("sph 2nd/van-leer", []),  # as shipped: two-shock impedance, eta 1.2, kernel-corrected
    ("sph 2nd/minmod", ["SPH/Limiter=minmod"]),
    # the 1D scheme before issue 24: no kernel correction, acoustic impedance, eta 1.5
    ("sph 2nd/uncorrected", UNCORRECTED + ["SPH/Impedance=acoustic", "SPH/Smoothing factor=1.5"]),
    ("sph 1st order", ["SPH/Reconstruction=first-order"] + UNCORRECTED),
]
CASES = [
    dict(name="sod_1d", title="Sod 1D (L1 density)", scene="cases/sod/sod_1d.prm",
         error="l1_density", extra=["l1_velocity", "shock_position"], variants=SOD_VARIANTS,
         spacing=["Bodies/left/Spacing", "Bodies/right/Spacing"], label="1/dx",
         levels={"smoke": [100, 200], "quick": [100, 200, 400, 800],
                 "full": [100, 200, 400, 800, 1600]}),
    dict(name="sod_2d", title="Sod 2D strip (L1 density)", scene="cases/sod/sod_2d.prm",
         error="l1_density", extra=["l1_velocity"], variants=SOD_VARIANTS[:1] + SOD_VARIANTS[3:],
         spacing=["Bodies/left/Spacing", "Bodies/right/Spacing"], label="1/dx",
         # twice as wide as the shipped strip: the periodic width must exceed two interaction
         # radii (2 x 2h) at the coarsest spacing, where h grows in the rarefaction
         fixed=["Domain/Upper corner=1, 0.08", "Bodies/left/Upper corner=0.5, 0.08",
                "Bodies/right/Upper corner=1, 0.08"],
         levels={"quick": [150, 200, 300, 400], "full": [150, 200, 300, 400, 800]}),
    # The precursor speed shows the resolution; the Hugoniot pressure error has a 1 % floor: with
    # strength the mean pressure behind the shock lies below the hydrodynamic p_H of DESIGN.md.
    dict(name="plate_impact", title="Al plate impact (precursor speed error)",
         scene="cases/plate_impact/aluminium_1d.prm", error="precursor_speed_error",
         extra=["hugoniot_velocity_error", "hugoniot_pressure_error", "hel_error"],
         variants=[("sph 2nd/van-leer/shock", []),
                   ("sph 1st/shock", ["SPH/Reconstruction=first-order"])],
         spacing=["Bodies/flyer/Spacing", "Bodies/target/Spacing"], label="1/dx",
         levels={"quick": [12500, 25000, 50000, 100000],
                 "full": [12500, 25000, 50000, 100000, 200000]}),
    dict(name="plane_wave", title="Plane elastic wave (speed error)",
         scene="cases/plane_wave/fem.prm", error="wave_speed_error", extra=["amplitude_loss"],
         variants=[("fem Q1", ["FEM/Degree=1"]), ("fem Q2", ["FEM/Degree=2"])],
         spacing=["Bodies/strip/Spacing"], label="1/h",
         levels={"smoke": [2500, 5000], "quick": [2500, 5000, 10000, 20000],
                 "full": [2500, 5000, 10000, 20000, 40000]}),
    dict(name="bar_wall", title="Bar on a rigid wall (contact-time error)",
         scene="cases/bar_wall/fem.prm", error="contact_time_error", extra=["contact_stress_error"],
         variants=[("fem Q1", ["FEM/Degree=1"])], spacing=["Bodies/bar/Spacing"], label="1/h",
         levels={"quick": [1000, 2000, 4000, 8000], "full": [1000, 2000, 4000, 8000, 16000]}),
    # SPH: the plate built in by a clamped face (sph.prm, eta 1.2, corrected forces) at 8, 12
    # and 16 particles through the thickness (1/h = 400, 600, 800).
    dict(name="oscillating_plate", title="Oscillating plate (period error)",
         scene="cases/oscillating_plate/fem.prm", error="period_error", extra=["energy_error"],
         variants=[("fem Q1", ["FEM/Degree=1"]), ("fem Q2", ["FEM/Degree=2"]),
                   ("sph clamped face", [], "cases/oscillating_plate/sph.prm")],
         spacing=["Bodies/plate/Spacing"], label="1/h",
         levels={"quick": [100, 200, 400, 600, 800], "full": [100, 200, 400, 600, 800, 1600]},
         skip=lambda variant, n: (variant == "fem Q2" and n > 400) or
                                 (variant.startswith("sph") and not 400 <= n <= 800)),
    dict(name="lame", title="Lame cylinder, r-z (u_r error)", scene="cases/lame/fem.prm",
         error="lame_displacement_error", extra=[],
         variants=[("fem Q1", ["FEM/Degree=1"]), ("fem Q2", ["FEM/Degree=2"])],
         spacing=["Bodies/cylinder/Spacing"], label="1/h",
         levels={"quick": [250, 500, 1000, 2000], "full": [250, 500, 1000, 2000, 4000]}),
    # The founding paper's case has no reference numbers: its figures are compared with the
    # finest pure-SPH run of the same variant ("reference" resolution, run first).
    dict(name="paper_penetration", title="Paper penetration, r-z (residual velocity vs finest)",
         scene="cases/paper_penetration/sph.prm", error="residual_velocity",
         error_label="residual_velocity vs finest",
         extra=["hole_radius", "projectile_head_radius", "energy_error"],
         variants=[("sph 2nd/shock, hydrodynamic", []),
                   ("sph 2nd/shock, johnson-cook", ["Materials/steel/Strength=johnson-cook"])],
         spacing=["Bodies/plate/Spacing", "Bodies/projectile/Spacing"], label="1/dx",
         fixed=["Output/Picture times="],
         reference={"quick": 160000, "full": 200000},
         levels={"quick": [50000, 80000, 100000], "full": [50000, 80000, 100000, 160000]}),
    # The hybrid's reason to exist: the wide plate (4 mm radius) in pure SPH and in the hybrid
    # (SPH r < 0.6 mm, FE beyond), both against the finest pure-SPH run.
    dict(name="wide_plate", title="Wide plate r-z: hybrid vs SPH (residual)",
         scene="cases/wide_plate/sph.prm", error="residual_velocity",
         error_label="residual_velocity vs finest sph",
         extra=["hole_radius", "energy_error"],
         variants=[("sph 2nd/shock, johnson-cook", []),
                   ("hybrid sph + fem Q1", [], "cases/wide_plate/hybrid.prm")],
         spacing=["Bodies/plate/Spacing", "Bodies/projectile/Spacing"], label="1/dx",
         reference={"quick": 120000, "full": 150000}, shared_reference=True,
         levels={"quick": [50000, 80000, 100000], "full": [50000, 80000, 100000, 120000]}),
    # The Taylor bars (DESIGN.md section 12) in both modes: the large-deformation FE solid and
    # axisymmetric SPH, against the published foot radius (benchmark) and the measured final
    # length (experiment).
    dict(name="taylor_copper", title="Copper Taylor bar, r-z (foot radius vs 7.16 mm)",
         scene="cases/taylor_copper/fem.prm", error="foot_radius_error",
         extra=["final_length", "energy_error"],
         variants=[("fem solid Q1 one-point", []),
                   ("sph 2nd/van-leer", [], "cases/taylor_copper/sph.prm")],
         spacing=["Bodies/bar/Spacing"], label="1/h",
         levels={"quick": [2500, 5000], "full": [2500, 5000, 10000]}),
    dict(name="taylor_ofhc", title="OFHC Taylor test, r-z (final length vs 16.2 mm)",
         scene="cases/taylor_ofhc/fem.prm", error="final_length_error",
         extra=["foot_radius_error", "energy_error"],
         variants=[("fem solid Q1 one-point", []),
                   ("sph 2nd/van-leer", [], "cases/taylor_ofhc/sph.prm")],
         spacing=["Bodies/bar/Spacing"], label="1/h",
         levels={"quick": [1968.5, 3937], "full": [1968.5, 3937, 7874]}),
]


# Convergence studies (bench/convergence.py, docs/convergence/CASE.json) whose error bars the
# table quotes: (case, variant) -> study.
STUDIES = {("paper_penetration", "sph 2nd/shock, hydrodynamic"): "paper_hydro",
           ("paper_penetration", "sph 2nd/shock, johnson-cook"): "paper_jc",
           ("wide_plate", "sph 2nd/shock, johnson-cook"): "wide_plate",
           ("wide_plate", "hybrid sph + fem Q1"): "wide_plate_hybrid"}


def error_bar(case, variant, resolution, figure):
    """The study's error bar (relative) on `figure` at this resolution, with the study's
    verdict, or None where no study of this case and variant exists."""
    study = STUDIES.get((case, variant))
    path = os.path.join(ROOT, "docs", "convergence", "%s.json" % study) if study else ""
    if not path or not os.path.exists(path):
        return None
    with open(path) as f:
        data = json.load(f)
    a = data["analysis"].get(figure)
    if not a or "error_bars" not in a:
        return None
    for row, bar in zip(data["rows"], a["error_bars"]):
        if abs(row["resolution"] - resolution) <= 1e-9 * resolution and bar is not None:
            return bar, a["verdict"], study
    return None


def run_case(binary, scene, overrides, workdir):
    command = [binary, os.path.join(ROOT, scene), "--quiet", "--threads", "1", "--output", workdir,
               "--set", "Output/Write snapshots=false"]
    for o in overrides:
        command += ["--set", o]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(command), result.returncode,
                                                    (result.stderr or result.stdout).strip()))
    with open(os.path.join(workdir, "summary.json")) as f:
        return json.load(f)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("outdir")
    level = parser.add_mutually_exclusive_group()
    level.add_argument("--quick", action="store_const", dest="level", const="quick")
    level.add_argument("--full", action="store_const", dest="level", const="full")
    level.add_argument("--smoke", action="store_const", dest="level", const="smoke")
    parser.add_argument("--binary", default=os.path.join(ROOT, "build", "bin", "sphfem"))
    args = parser.parse_args()
    level = args.level or "quick"
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("speed_vs_error: python3-matplotlib is missing (bash scripts/install_dependencies.sh)")
    if not os.access(args.binary, os.X_OK):
        sys.exit("speed_vs_error: no binary %s (bash scripts/build.sh)" % args.binary)
    os.makedirs(args.outdir, exist_ok=True)

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASES:
            if level not in case["levels"]:
                continue
            reference = None
            for variant in case["variants"]:
                label, overrides = variant[0], variant[1]
                scene = variant[2] if len(variant) > 2 else case["scene"]
                if not case.get("shared_reference"):
                    reference = None
                resolutions = list(case["levels"][level])
                if "reference" in case and reference is None:
                    resolutions = [case["reference"][level]] + resolutions
                for n in resolutions:
                    if case.get("skip") and case["skip"](label, n):
                        continue
                    spacing = ["%s=%.10g" % (entry, 1.0 / n) for entry in case["spacing"]]
                    s = run_case(args.binary, scene,
                                 case.get("fixed", []) + overrides + spacing,
                                 os.path.join(tmp, "run"))
                    if "reference" in case:
                        # Figures against the finest run: relative differences.
                        if reference is None:
                            reference = dict(s)
                        for key in [case["error"]] + case["extra"]:
                            if key != "energy_error":
                                s[key] = abs(s[key] - reference[key]) / abs(reference[key])
                    bar = error_bar(case["name"], label, n, case["error"])
                    size = s.get("n_particles", s.get("n_dofs"))
                    rate = s.get("particle_steps_per_s", s.get("dof_steps_per_s_per_core"))
                    is_reference = "reference" in case and n == case["reference"][level] and \
                        reference is not None and s[case["error"]] == 0.0
                    row = dict(case=case["name"], title=case["title"], mode=s["mode"],
                               variant=label,
                               resolution="%s = %g%s" % (case["label"], n,
                                                         " (reference)" if is_reference else ""),
                               size=size, unit="particles" if "n_particles" in s else "DoFs",
                               steps=s["n_steps"], error=s[case["error"]],
                               error_name=case.get("error_label", case["error"]),
                               extra=", ".join("%s %.3g" % (k, s[k]) for k in case["extra"]),
                               wall=s["wall_time_s"], rate=rate,
                               bar="+- %.2g %% (%s, %s)" % (100 * bar[0], bar[2], bar[1].split(" (")[0])
                               if bar else "-")
                    rows.append(row)
                    print("%-18s %-24s %-12s error %.3e  wall %.3f s  %.3g /s/core"
                          % (case["name"], label, row["resolution"], row["error"], row["wall"],
                             rate), flush=True)

    revision = rows[0] and subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                                          capture_output=True, text=True).stdout.strip()
    lines = ["# Speed against error (%s run, revision %s, one core per run)" % (level, revision),
             "",
             "Wall time: the whole run, set-up included. Rate: particle-steps/s (SPH) or "
             "DoF-steps/s (FEM) of the step loop, per core.",
             "",
             "Error bar: where a convergence study of the case exists (bench/convergence.py, "
             "docs/convergence/), its error bar on the figure at that resolution (Richardson with "
             "Roache's safety factor, or 3x the spread where the study does not converge).",
             "",
             "| case | mode / variant | resolution | size | steps | error | value | error bar (study) | other figures | wall s | rate /s/core |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %s | %s | %d %s | %d | %s | %.3e | %s | %s | %.3f | %.3g |"
                     % (r["case"], r["variant"], r["resolution"], r["size"], r["unit"], r["steps"],
                        r["error_name"], r["error"], r["bar"], r["extra"], r["wall"], r["rate"]))
    with open(os.path.join(args.outdir, "speed_vs_error.md"), "w") as f:
        f.write("\n".join(lines) + "\n")

    cases = [c for c in CASES if any(r["case"] == c["name"] for r in rows)]
    columns = min(3, len(cases))
    lines_of_panels = (len(cases) + columns - 1) // columns
    figure, axes = plt.subplots(lines_of_panels, columns, figsize=(5 * columns, 4 * lines_of_panels),
                                squeeze=False)
    for k, case in enumerate(cases):
        ax = axes[k // columns][k % columns]
        for variant in case["variants"]:
            label = variant[0]
            points = [(r["wall"], abs(r["error"])) for r in rows
                      if r["case"] == case["name"] and r["variant"] == label]
            points = [p for p in points if p[1] > 0]
            if points:
                ax.loglog([p[0] for p in points], [p[1] for p in points], "o-", label=label)
        ax.set_title(case["title"])
        ax.set_xlabel("wall time (s, one core)")
        ax.set_ylabel(case.get("error_label", case["error"]))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    for k in range(len(cases), lines_of_panels * columns):
        axes[k // columns][k % columns].axis("off")
    figure.tight_layout()
    figure.savefig(os.path.join(args.outdir, "speed_vs_error.png"), dpi=100)
    print("speed_vs_error: wrote %s/speed_vs_error.md and .png (%d runs)" % (args.outdir, len(rows)))


if __name__ == "__main__":
    main()
