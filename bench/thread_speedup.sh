#!/usr/bin/env bash
# Thread speed-up of the SPH and FEM steps: the step micro-benchmarks (bench/sph_bench.cc,
# bench/fem_bench.cc) on 1 and on 2 threads, median of 5 repetitions each, as a Markdown table
# (rate per second of wall time; per core is the 1-thread column).
#
#   bash bench/thread_speedup.sh [BUILD_DIR]      (default: build)
set -euo pipefail
build="${1:-build}"
cmake --build "$build" --target sph_bench fem_bench > /dev/null
for b in sph_bench fem_bench; do
  if [ ! -x "$build/bin/$b" ]; then
    echo "thread_speedup: no $build/bin/$b (needs libbenchmark-dev; bash scripts/build.sh)" >&2
    exit 1
  fi
done

# Rates on this shared machine drift by tens of per cent within minutes, so the 1- and 2-thread
# runs alternate, 5 rounds, and the table gives the medians (and the median of the per-round
# ratios as the speed-up). One "name<TAB>rate" line per benchmark and run.
rates() {
  DEAL_II_NUM_THREADS="$1" "$build/bin/$2" --benchmark_filter="$3" --benchmark_min_time=0.5 \
    --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c '
import json, sys
for b in json.load(sys.stdin)["benchmarks"]:
    print("%s\t%s" % (b["run_name"].replace("/real_time", ""), b["items_per_second"]))'
}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for round in 1 2 3 4 5; do
  for spec in "sph_bench step<2" "fem_bench fem_step"; do
    set -- $spec
    for threads in 1 2; do
      rates "$threads" "$1" "$2" | sed "s/^/$round\t$threads\t/" >> "$tmp/rates"
    done
  done
done
/usr/bin/python3 - "$tmp/rates" <<'PY'
import collections, statistics, sys
rate = collections.defaultdict(dict)
for line in open(sys.argv[1]):
    round_, threads, name, value = line.rstrip("\n").split("\t")
    rate[name][(round_, threads)] = float(value)
print("| benchmark | 1 thread (/s) | 2 threads (/s) | speed-up (median of 5 alternating rounds) |")
print("|---|---|---|---|")
for name, r in rate.items():
    rounds = sorted({k[0] for k in r})
    one = [r[(k, "1")] for k in rounds]
    two = [r[(k, "2")] for k in rounds]
    ratio = [b / a for a, b in zip(one, two)]
    print("| %s | %.3g | %.3g | %.2f (%.2f-%.2f) |" % (name, statistics.median(one),
          statistics.median(two), statistics.median(ratio), min(ratio), max(ratio)))
PY
