#!/usr/bin/python3
"""The three modes on one scene: runs a case folder's sph.prm, fem.prm and hybrid.prm (those that
exist) and writes OUTDIR/modes.md (residual velocity, hole radius, head radius, the plate mass
that left (plug, spall) and the eroded mass, energy error, wall time, particles and elements,
each mode against the pure-SPH run) and OUTDIR/modes.png (each mode's pictures at the scene's
picture times, one row a mode).

    tools/compare_modes.py SCENE_FOLDER OUTDIR [--binary build/bin/sphfem]
                           [--set MODE:Subsection/entry=value]... [--modes sph,fem,hybrid]
                           [--threads 1]

--set passes an override to one mode's run (e.g. 'sph:Materials/steel/Failure=johnson-cook'),
or to every mode without the 'MODE:' prefix. Each run writes its own folder OUTDIR/MODE (with
its summary.json, pictures and used parameters); the table is built from those summaries.
A run that fails stops the comparison with its exit status and the last lines of its output.

Uses Debian's python3-matplotlib (Agg) and the standard library only.
"""
import argparse
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODES = ("sph", "fem", "hybrid")


def run_mode(binary, scene, outdir, overrides, threads):
    command = [binary, scene, "--quiet", "--output", outdir, "--threads", str(threads)]
    for o in overrides:
        command += ["--set", o]
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        sys.stderr.write("compare_modes: %s exited with %d:\n%s\n" %
                         (" ".join(command), result.returncode, result.stdout[-2000:]))
        sys.exit(result.returncode)
    with open(os.path.join(outdir, "summary.json")) as f:
        return json.load(f)


def number(summary, key, scale=1.0):
    value = summary.get(key)
    return None if value is None else float(value) * scale


def cell(value, fmt):
    return "-" if value is None else fmt % value


def relative(value, reference):
    if value is None or reference in (None, 0.0):
        return "-"
    return "%+.1f %%" % (100.0 * (value - reference) / reference)


def table(rows):
    """modes.md: one row a mode; differences against the sph row where there is one."""
    reference = next((s for m, s in rows if m == "sph"), None)
    lines = ["| mode | residual velocity (m/s) | vs sph | hole radius (mm) | vs sph | "
             "head radius (mm) | plate mass out (%) | eroded mass (%) | energy error | "
             "wall time (s) | particles | elements | perforated |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for mode, s in rows:
        v = number(s, "residual_velocity")
        hole = number(s, "hole_radius", 1e3)
        lines.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            mode, cell(v, "%.1f"),
            relative(v, number(reference, "residual_velocity")) if reference and mode != "sph" else "-",
            cell(hole, "%.4f"),
            relative(hole, number(reference, "hole_radius", 1e3)) if reference and mode != "sph" else "-",
            cell(number(s, "projectile_head_radius", 1e3), "%.4f"),
            cell(number(s, "plate_mass_ejected_fraction", 100.0), "%.2f"),
            cell(number(s, "eroded_mass_fraction", 100.0), "%.2f"),
            cell(number(s, "energy_error"), "%.2e"),
            cell(number(s, "wall_time_s"), "%.1f"),
            cell(number(s, "n_particles"), "%.0f"),
            cell(number(s, "n_cells"), "%.0f"),
            cell(number(s, "perforated"), "%.0f")))
    return "\n".join(lines) + "\n"


def picture(rows, outdir, field, path):
    """modes.png: each mode's FIELD_sequence.png, one row a mode, its label on the left."""
    images = []
    for mode, _ in rows:
        sequence = os.path.join(outdir, mode, "pictures", "%s_sequence.png" % field)
        if os.path.exists(sequence):
            images.append((mode, mpimg.imread(sequence)))
    if not images:
        return False
    width = max(im.shape[1] for _, im in images)
    height = sum(im.shape[0] for _, im in images)
    dpi = 100
    fig, axes = plt.subplots(len(images), 1, figsize=(width / dpi, height / dpi), dpi=dpi)
    if len(images) == 1:
        axes = [axes]
    for ax, (mode, im) in zip(axes, images):
        ax.imshow(im)
        ax.set_axis_off()
        ax.text(-0.005, 0.5, mode, transform=ax.transAxes, rotation=90, ha="right", va="center",
                fontsize=14)
    fig.subplots_adjust(left=0.03, right=1.0, top=1.0, bottom=0.0, hspace=0.02)
    fig.savefig(path)
    plt.close(fig)
    return True


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene_folder")
    parser.add_argument("outdir")
    parser.add_argument("--binary", default=os.path.join(ROOT, "build", "bin", "sphfem"))
    parser.add_argument("--set", action="append", default=[], dest="overrides",
                        help="MODE:Subsection/entry=value, or Subsection/entry=value for every mode")
    parser.add_argument("--modes", default=",".join(MODES))
    parser.add_argument("--threads", type=int, default=1, help="threads a run (default 1: the "
                        "wall times are on one core)")
    parser.add_argument("--field", default="density", help="the pictures' field (the scenes' "
                        "'Output/Picture field')")
    args = parser.parse_args()

    modes = [m for m in args.modes.split(",") if m]
    for m in modes:
        if m not in MODES:
            sys.exit("compare_modes: unknown mode '%s' (sph, fem, hybrid)" % m)
    for o in args.overrides:
        prefix = o.split(":", 1)[0] if ":" in o.split("=", 1)[0] else None
        if prefix is not None and prefix not in MODES:
            sys.exit("compare_modes: --set '%s': unknown mode '%s'" % (o, prefix))
    scenes = [(m, os.path.join(args.scene_folder, m + ".prm")) for m in modes
              if os.path.exists(os.path.join(args.scene_folder, m + ".prm"))]
    if not scenes:
        sys.exit("compare_modes: %s has none of %s" % (args.scene_folder,
                                                      ", ".join(m + ".prm" for m in modes)))
    os.makedirs(args.outdir, exist_ok=True)
    rows = []
    for mode, scene in scenes:
        overrides = []
        for o in args.overrides:
            head = o.split("=", 1)[0]
            if ":" in head:
                target, entry = o.split(":", 1)
                if target == mode:
                    overrides.append(entry)
            else:
                overrides.append(o)
        print("compare_modes: %s (%s)%s" % (mode, scene, "".join(" --set " + o for o in overrides)))
        rows.append((mode, run_mode(args.binary, scene, os.path.join(args.outdir, mode), overrides,
                                    args.threads)))

    text = "# %s in %s\n\n" % (os.path.basename(os.path.normpath(args.scene_folder)),
                               ", ".join(m for m, _ in rows))
    for mode, scene in scenes:
        extra = [o for o in args.overrides if o.startswith(mode + ":") or ":" not in o.split("=", 1)[0]]
        text += "- %s: `%s`%s\n" % (mode, os.path.relpath(scene, ROOT),
                                    "".join(" `--set %s`" % o.split(":", 1)[-1] if ":" in o.split("=", 1)[0]
                                            else " `--set %s`" % o for o in extra))
    text += "\n" + table(rows)
    text += ("\nresidual velocity: the projectile's momentum over its mass at the end; hole radius: "
             "the innermost point of the plate that remains; head radius: the projectile's widest "
             "point; plate mass out: the plate's mass that left the plate that remains (plug, "
             "spall, spray); eroded mass: the FEM elements eroded, of all the mass (it stays at "
             "their nodes); energy error: the worst relative balance over the run; wall time: the "
             "whole run, on %d thread(s).\n" % args.threads)
    with open(os.path.join(args.outdir, "modes.md"), "w") as f:
        f.write(text)
    drawn = picture(rows, args.outdir, args.field, os.path.join(args.outdir, "modes.png"))
    print(text)
    print("compare_modes: wrote %s%s" % (os.path.join(args.outdir, "modes.md"),
                                         " and modes.png" if drawn else " (no pictures: the scenes "
                                         "have no picture times)"))


if __name__ == "__main__":
    main()
