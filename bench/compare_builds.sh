#!/usr/bin/env bash
# Speed of one micro-benchmark in two builds (say, before and after a change), on one thread:
# the two run in turn, ROUNDS rounds, since rates on a shared machine drift by tens of per cent
# within minutes; prints each round's two rates (k items/s) and their ratio, and the median ratio.
#
#   bash bench/compare_builds.sh OLD/bin/sph_bench NEW/bin/sph_bench 'step<2.*/100000/' [ROUNDS]
#
# (A build of an earlier revision: git worktree add /tmp/old REV && cmake -S /tmp/old -B
# /tmp/old/build -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/old/build --target sph_bench.)
set -euo pipefail
old="$1" new="$2" filter="$3" rounds="${4:-8}"
rate() {
  DEAL_II_NUM_THREADS=1 "$1" --benchmark_filter="$filter" --benchmark_min_time=0.5 2>&1 |
    sed -n 's/.*items_per_second=\([0-9.]*\)\([kM]\)\/s.*/\1 \2/p' | head -1 |
    awk '{print ($2 == "M") ? $1 * 1000 : $1}'
}
for r in $(seq "$rounds"); do
  a=$(rate "$old")
  b=$(rate "$new")
  echo "$a $b" | awk '{printf "%s %s %.3f\n", $1, $2, $2 / $1}'
done | sort -k3 -n | awk '{r[NR] = $3; print} END {print "median ratio", r[int((NR + 1) / 2)]}'
