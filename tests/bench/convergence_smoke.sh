#!/bin/bash
# The convergence study (bench/convergence.py) at small size, run by ctest:
#   convergence_smoke.sh SOURCE_DIR BINARY
# Sod (errors against the exact solution: the orders) and the plate impact (figures without an
# exact value: the Richardson estimate or the verdict that there is none) at three resolutions
# each; the tables have one row a resolution, the orders are those of a first-to-second-order
# scheme at shocks, the plot has its size.
set -e
source_dir=$1
binary=$2
out=convergence_smoke
rm -rf "$out"
/usr/bin/python3 "$source_dir/bench/convergence.py" sod "$out" --levels 3 --coarsest 100 --threads 1 --binary "$binary"
/usr/bin/python3 "$source_dir/bench/convergence.py" plate_impact "$out" --levels 3 --threads 1 --binary "$binary"
test "$(grep -c '^| [0-9.]\+ ' "$out/sod.md")" -eq 3
test "$(grep -c '^| [0-9.]\+ ' "$out/plate_impact.md")" -eq 3
/usr/bin/python3 - "$out" <<'PY'
import json, sys
import matplotlib.image
out = sys.argv[1]
sod = json.load(open(out + "/sod.json"))["analysis"]["l1_density"]
assert 0.5 < sod["order_three_finest"] < 1.5, sod
assert all(b < a for a, b in zip(sod["values"], sod["values"][1:])), sod
impact = json.load(open(out + "/plate_impact.json"))["analysis"]["hugoniot_velocity"]
assert impact["verdict"] and len(impact["error_bars"]) == 3, impact
if impact["safety"] == 1.25:  # monotone: the estimate lies beyond the finest value
    v = impact["values"]
    assert (impact["estimate"] - v[-1]) * (v[-1] - v[-2]) >= 0, impact
image = matplotlib.image.imread(out + "/sod.png")
assert image.shape[:2] == (400, 1000), image.shape
print("convergence smoke: sod order %.2f, plate impact %s" % (sod["order_three_finest"], impact["verdict"]))
PY
