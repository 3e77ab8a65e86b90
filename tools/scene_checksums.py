#!/usr/bin/env python3
"""Runs every shipped scene (cases/*/*.prm) with one sphfem binary and records, per scene, the
state checksum and the summary figures without the timings; with --compare, lists what differs
from an earlier record. A refactoring that must not change results runs it before and after:

    tools/scene_checksums.py BINARY OUTDIR [--compare EARLIER/checksums.json] [--threads N]

Writes OUTDIR/checksums.json (scene -> figures) and OUTDIR/checksums.md (scene, checksum, wall
time); every run's output folder is OUTDIR/<scene>. Exit status 1 if a run fails or differs.
"""
import argparse
import json
import pathlib
import subprocess
import sys
import time

# Figures that are timings or name the run: they differ between any two runs by design.
TIMING_KEYS = ("wall_time", "per_s", "n_threads", "output_directory", "git_revision", "pictures")


def figures(summary):
    return {k: v for k, v in summary.items() if not any(t in k for t in TIMING_KEYS)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("binary")
    parser.add_argument("outdir")
    parser.add_argument("--compare", help="an earlier checksums.json")
    parser.add_argument("--threads", default="2")
    args = parser.parse_args()
    root = pathlib.Path(__file__).resolve().parent.parent
    out = pathlib.Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)
    record, rows, failed = {}, [], False
    for scene in sorted((root / "cases").glob("*/*.prm")):
        name = f"{scene.parent.name}/{scene.stem}"
        run_dir = out / name.replace("/", "_")
        start = time.time()
        result = subprocess.run([args.binary, str(scene), "--quiet", "--threads", args.threads,
                                 "--output", str(run_dir)], capture_output=True, text=True)
        wall = time.time() - start
        if result.returncode != 0:
            print(f"{name}: exit status {result.returncode}\n{result.stdout}{result.stderr}")
            failed = True
            continue
        summary = json.loads((run_dir / "summary.json").read_text())
        record[name] = figures(summary)
        rows.append(f"| {name} | {summary['state_checksum']} | {wall:.1f} |")
        print(rows[-1], flush=True)
    (out / "checksums.json").write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    (out / "checksums.md").write_text("| scene | state_checksum | wall s |\n|---|---|---|\n" +
                                      "\n".join(rows) + "\n")
    if args.compare:
        earlier = json.loads(pathlib.Path(args.compare).read_text())
        for name in sorted(set(earlier) | set(record)):
            a, b = earlier.get(name), record.get(name)
            if a is None or b is None:
                print(f"{name}: only in {'the new' if a is None else 'the earlier'} record")
                failed = True
                continue
            added = sorted(set(b) - set(a))
            if added:
                print(f"{name}: new figures {', '.join(added)}")
            for key in sorted(set(a)):
                if a.get(key) != b.get(key):
                    print(f"{name}: {key}: {a.get(key)!r} -> {b.get(key)!r}")
                    failed = True
        print("same figures in every scene" if not failed else "differences found")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
