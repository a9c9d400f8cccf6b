#!/usr/bin/env bash
# Side-by-side simulation benchmark: this crate against the numpy + scipy baseline in
# scripts/formation_numpy.py, same n, same steps, same density, same machine.
# Prints robot-steps/s of both and the ratio; with BASELINE_BIN=path/to/an/older
# build's sim_throughput example, that build's figure in the same minutes too.
# Usage: scripts/bench_sim.sh [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-200}
baseline=${BASELINE:-scripts/formation_numpy.py}
venv=${VENV:-/tmp/formation-bench-venv}
if [[ ! -x $venv/bin/python ]]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q numpy scipy
fi
cargo build --release --quiet --example sim_throughput
printf '%-9s %-10s %16s %16s %8s %16s\n' n obstacles "rust Mrs/s" "numpy Mrs/s" ratio "baseline Mrs/s"
for n in 1000 10000 100000; do
  for obst in 0 100; do
    rust=$(target/release/examples/sim_throughput "$n" "$steps" "$obst" | sed -E 's/.* ([0-9.]+) M robot-steps.*/\1/')
    if [[ $obst == 0 ]]; then
      py=$("$venv/bin/python" "$baseline" "$n" "$steps" | sed -E 's/.* ([0-9.]+) M robot-steps.*/\1/')
      ratio=$(awk -v a="$rust" -v b="$py" 'BEGIN { printf "%.1fx", a / b }')
    else
      py="-"; ratio="-"
    fi
    base="-"
    if [[ -n ${BASELINE_BIN:-} ]]; then
      base=$("$BASELINE_BIN" "$n" "$steps" "$obst" | sed -E 's/.* ([0-9.]+) M robot-steps.*/\1/')
    fi
    printf '%-9s %-10s %16s %16s %8s %16s\n' "$n" "$obst" "$rust" "$py" "$ratio" "$base"
  done
done
# The floor: the law and the move alone (no talk in the run), one thread, against the
# full step on one thread, and the full step robot by robot (the step before the
# branch-free passes, same bits).
bin=target/release/examples/sim_throughput
for n in 10000 100000; do
  floor=$($bin "$n" "$steps" 0 1 0 "$steps" | sed -E 's/.* ([0-9.]+) M robot-steps.*/\1/')
  full=$($bin "$n" "$steps" 0 1 | sed -E 's/.* ([0-9.]+) M robot-steps.*/\1/')
  reference=$($bin "$n" "$steps" 0 1 0 10 1 | sed -E 's/.* ([0-9.]+) M robot-steps.*/\1/')
  echo "n=$n one thread: law + move alone (the floor) $floor M/s; full step $full M/s, taking $(awk -v a="$floor" -v b="$full" 'BEGIN { printf "%.2fx", a / b }') the floor's time; robot by robot $reference M/s"
done
# 10^6 robots: it runs, and at what rate (fewer steps).
target/release/examples/sim_throughput 1000000 20 0
/usr/bin/time -v target/release/examples/sim_throughput 1000000 20 0 2>&1 | grep -E 'robot-steps|Maximum resident'
