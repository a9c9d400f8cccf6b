#!/usr/bin/env bash
# Sweep throughput, side by side: `formation-sim sweep` over RUNS random starts of
# scenarios/delta_obstacle.toml (5 robots, 50 s) against a loop of `simulate`
# processes over the same runs' scenarios (each written once with --print-scenario,
# outside the timing). Rounds interleave the two; medians are printed. Then peak memory
# of a sweep of 10^3 and of 10^5 runs (MEMORY=0 skips it: the 10^5 sweep takes minutes).
#
# With BASELINE_BIN=path/to/an/older/formation-sim, each round also runs the same sweep
# with that build, interleaved.
#
# Usage: scripts/bench_sweep.sh [RUNS] [LOOP_RUNS] [ROUNDS]   (defaults 10000 300 3;
# ROUNDS 0 measures only the memory)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-10000}
loop_runs=${2:-300}
rounds=${3:-3}
cargo build --release --quiet
bin=$PWD/target/release/formation-sim
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mk() { printf 'base = "%s/scenarios/delta_obstacle.toml"\nreplicates = %d\nmaster_seed = 1\n' "$PWD" "$1" >"$work/$2.toml"; }
mk "$runs" sweep
mk "$loop_runs" loop
for ((r = 0; r < loop_runs; r++)); do
  "$bin" sweep "$work/loop.toml" --print-scenario "0:$r" >"$work/run$r.toml"
done
now() { date +%s.%N; }
sweep_rates=() loop_rates=()
for ((k = 1; k <= rounds; k++)); do
  t0=$(now)
  "$bin" sweep "$work/sweep.toml" --out "$work/out" --force 2>/dev/null
  t1=$(now)
  for ((r = 0; r < loop_runs; r++)); do
    "$bin" simulate "$work/run$r.toml" --out "$work/sim" --force 2>/dev/null
  done
  t2=$(now)
  s=$(awk -v n="$runs" -v a="$t0" -v b="$t1" 'BEGIN { printf "%.0f", n / (b - a) }')
  l=$(awk -v n="$loop_runs" -v a="$t1" -v b="$t2" 'BEGIN { printf "%.0f", n / (b - a) }')
  base=""
  if [[ -n ${BASELINE_BIN:-} ]]; then
    t3=$(now)
    "$BASELINE_BIN" sweep "$work/sweep.toml" --out "$work/base" --force 2>/dev/null
    t4=$(now)
    base=", baseline build $(awk -v n="$runs" -v a="$t3" -v b="$t4" 'BEGIN { printf "%.0f", n / (b - a) }') runs/s"
  fi
  echo "round $k: sweep $s runs/s (whole process, $runs runs), simulate loop $l runs/s ($loop_runs processes)$base"
  sweep_rates+=("$s") loop_rates+=("$l")
done
median() { printf '%s\n' "$@" | sort -n | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }
if ((rounds > 0)); then
  ms=$(median "${sweep_rates[@]}") ml=$(median "${loop_rates[@]}")
  echo "median: sweep $ms runs/s, simulate loop $ml runs/s, ratio $(awk -v a="$ms" -v b="$ml" 'BEGIN { printf "%.1fx", a / b }')"
fi
if [[ ${MEMORY:-1} != 0 ]]; then
  for n in 1000 100000; do
    mk "$n" mem
    rss=$(/usr/bin/time -f '%M' "$bin" sweep "$work/mem.toml" --out "$work/mem" --force 2>&1 >/dev/null | tail -1)
    echo "peak RSS, sweep of $n runs: $((rss / 1024)) MiB"
  done
fi
