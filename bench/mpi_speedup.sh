#!/usr/bin/env bash
# Particles on MPI: the particle step of bench/scenes/gas_2d.prm (1e6 particles as shipped) on
# 1 rank x 1 thread, 2 ranks x 1 thread and 1 rank x 2 threads, alternating, ROUNDS rounds
# (default 3), the rate of the step loop (particles x steps / loop wall time, setup excluded)
# and its median ratio to 1 x 1; then the halo (ghost) counts and bytes per evaluation on 1, 2
# and 3 ranks (3 oversubscribes a 2-core machine: its counts, not its speed). Markdown tables.
# The 1 x 1 run goes on core 0 and, in the same round, on core 1 (1x1c1): the two cores of a
# virtual machine need not be equally fast, and two ranks run at the pace of the slower one
# (the particles are balanced by count). The parallel efficiency is the 2 x 1 rate over the sum
# of the two cores' own 1 x 1 rates (1 for perfect scaling, whatever the cores' speeds).
# Binding: a 1-thread rank is bound to its core (Open MPI's default for np <= 2, given
# explicitly: 1.86x for 2 x 1 against 1.68x unbound, 2026-12-18); a rank with threads is not
# (`--bind-to none`: bound to one core, the 1 x 2 run's two threads shared it, 1.05x), nor
# are more ranks than cores (the 3-rank count run).
#
#   bash bench/mpi_speedup.sh [BUILD_DIR] [SPACING] [ROUNDS]    (default: build 0.001 3)
set -euo pipefail
build="${1:-build}"
spacing="${2:-0.001}"
rounds="${3:-3}"
root="$(cd "$(dirname "$0")/.." && pwd)"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# run TAG RANKS THREADS [CORE]: one run into $tmp/TAG_round (CORE: a 1 x 1 run on that core).
run() {
  local bind=core pin=()
  [ "$3" -gt 1 ] || [ "$2" -gt "$(nproc)" ] && bind=none
  [ -n "${4:-}" ] && bind=none && pin=(taskset -c "$4")
  mpirun --oversubscribe --bind-to "$bind" -np "$2" "${pin[@]}" "$build/bin/sphfem" "$root/bench/scenes/gas_2d.prm" --quiet \
    --threads "$3" --set "Bodies/gas/Spacing=$spacing" --output "$tmp/$1_$round" > "$tmp/log" 2>&1 ||
    { cat "$tmp/log" >&2; exit 1; }
}
for round in $(seq 1 "$rounds"); do
  run 1x1 1 1 0
  run 2x1 2 1
  run 1x2 1 2
  run 1x1c1 1 1 1
done
round=1
run 3x1 3 1

/usr/bin/python3 - "$tmp" "$rounds" <<'PY'
import json, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
def summary(tag, r):
    return json.load(open("%s/%s_%d/summary.json" % (tmp, tag, r)))
def rate(s):
    return s["n_particles"] * s["n_steps"] / s["step_loop_wall_time_s"]
s0 = summary("1x1", 1)
print("%d particles, %d steps (the step loop's rate; medians of %d alternating rounds)\n"
      % (s0["n_particles"], s0["n_steps"], rounds))
print("| ranks x threads | particle-steps/s | per core | speed-up over 1 x 1 (median of rounds) |")
print("|---|---|---|---|")
for tag, cores in (("1x1", 1), ("2x1", 2), ("1x2", 2)):
    rates = [rate(summary(tag, r)) for r in range(1, rounds + 1)]
    ratios = [rate(summary(tag, r)) / rate(summary("1x1", r)) for r in range(1, rounds + 1)]
    print("| %s | %.3g | %.3g | %.2f (%.2f-%.2f) |" % (tag.replace("x", " x "), statistics.median(rates),
          statistics.median(rates) / cores, statistics.median(ratios), min(ratios), max(ratios)))
r0 = [rate(summary("1x1", r)) for r in range(1, rounds + 1)]
r1 = [rate(summary("1x1c1", r)) for r in range(1, rounds + 1)]
r2 = [rate(summary("2x1", r)) for r in range(1, rounds + 1)]
print("\nThe two cores alone (1 x 1 on core 0, on core 1) and 2 x 1's parallel efficiency, its rate over the"
      " sum of the two (per round: %s):\n" % ", ".join("%.2f" % (c / a) for a, c in zip(r0, r1)))
print("| 1 x 1 on core 0 | 1 x 1 on core 1 | core 1 / core 0 | 2 x 1 / (core 0 + core 1), median (range) | 2 x 1 / slower core |")
print("|---|---|---|---|---|")
eff = [c / (a + b) for a, b, c in zip(r0, r1, r2)]
slow = [c / min(a, b) for a, b, c in zip(r0, r1, r2)]
print("| %.3g | %.3g | %.2f | %.3f (%.3f-%.3f) | %.2f (%.2f-%.2f) |" % (statistics.median(r0), statistics.median(r1),
      statistics.median([b / a for a, b in zip(r0, r1)]), statistics.median(eff), min(eff), max(eff),
      statistics.median(slow), min(slow), max(slow)))
print("\n| ranks | halo particles (all ranks) | largest halo of a rank | halo / particles | bytes sent per evaluation (all ranks) | per particle of the halo |")
print("|---|---|---|---|---|---|")
for tag, ranks in (("1x1", 1), ("2x1", 2), ("3x1", 3)):
    s = summary(tag, 1)
    halo = s.get("n_halo_particles", 0)
    sent = s.get("halo_bytes_per_evaluation", 0)
    print("| %d | %d | %d | %.4f | %.3g | %s |" % (ranks, halo, s.get("max_halo_particles_per_rank", 0),
          halo / s["n_particles"], sent, "%d" % (sent / halo) if halo else "-"))
PY
