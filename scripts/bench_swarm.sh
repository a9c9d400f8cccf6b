#!/usr/bin/env bash
# swarm_10k side by side, whole processes, in the same minutes: `simulate
# scenarios/swarm_10k.toml` as typed (10^4 robots around 0.5 m slots, a talk every 2
# steps, 80 s, Parquet telemetry every second) against the numpy + scipy baseline at the
# same set-up (scripts/formation_numpy.py 10000 400 2 slots: 400 steps, so it finishes
# in a minute; its rate is per robot-step), and, with BASELINE_BIN=path/to/an/older/
# formation-sim, against that build. RENDER=1 also renders swarm_10k as typed
# (1920x1080, 2401 frames) with each build.
# Usage: scripts/bench_swarm.sh [ROUNDS]   (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-2}
venv=${VENV:-/tmp/formation-bench-venv}
if [[ ! -x $venv/bin/python ]]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q numpy scipy
fi
cargo build --release --quiet
bin=$PWD/target/release/formation-sim
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
rate() { # binary: M robot-steps/s of simulate swarm_10k, whole process
  local t0 t1
  t0=$(date +%s.%N)
  "$1" simulate scenarios/swarm_10k.toml --out "$out/s" --force >/dev/null 2>&1
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", 10000 * 8000 / (b - a) / 1e6 }'
}
frames() { # binary: frames/s of render swarm_10k, whole process
  local t0 t1
  t0=$(date +%s.%N)
  "$1" render scenarios/swarm_10k.toml --out "$out/r" --force >/dev/null 2>&1
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", 2401 / (b - a) }'
}
for ((k = 1; k <= rounds; k++)); do
  ours=$(rate "$bin")
  py=$("$venv/bin/python" scripts/formation_numpy.py 10000 400 2 slots | sed -E 's/.* ([0-9.]+) M robot-steps.*/\1/')
  line="round $k: simulate swarm_10k $ours M robot-steps/s, numpy $py M: $(awk -v a="$ours" -v b="$py" 'BEGIN { printf "%.1fx", a / b }')"
  if [[ -n ${BASELINE_BIN:-} ]]; then
    line+="; baseline build $(rate "$BASELINE_BIN") M"
  fi
  echo "$line"
  if [[ -n ${RENDER:-} ]]; then
    line="round $k: render swarm_10k $(frames "$bin") frames/s"
    if [[ -n ${BASELINE_BIN:-} ]]; then
      line+="; baseline build $(frames "$BASELINE_BIN") frames/s"
    fi
    echo "$line"
  fi
done
