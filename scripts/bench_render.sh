#!/usr/bin/env bash
# Render benchmark: delta_obstacle at 1280x720 for the whole run (1501 frames, PNGs on
# disk), three runs each, median frames/s and ms/frame: as shipped, with every sensor
# sector filled (render.sensor_fill = "always", the costlier look), and on one device
# (FORMATION_SIM_LANES=1). Then the peak memory of a 1920x1080 run at 1500 and at 300
# frames (it must not grow with the frame count), and the frame rate of swarm_10k
# (10 000 robots) at 1920x1080.
# First, side by side in the same minutes: this build against IR-SIM (pip ir-sim,
# scripts/irsim_frames.py: 5 robots and a disc, one saved 1280x720 PNG per step) and,
# with BASELINE_BIN=path/to/an/older/formation-sim, against that build, interleaved.
# Usage: scripts/bench_render.sh [extra render flags]; WGPU_BACKEND=gl in the env
# measures llvmpipe through GL instead; SIDE_BY_SIDE_ONLY=1 stops after the first part.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/formation-sim
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
sed 's/^\[avoidance\]/[render]\nsensor_fill = "always"\n\n[avoidance]/' \
  scenarios/delta_obstacle.toml > "$out/delta_obstacle_always.toml"
median_of_three() { # label, then the command's environment and scenario
  local label=$1 scn=$2; shift 2
  local fps=()
  for i in 1 2 3; do
    line=$(env "$@" "$bin" render "$scn" --out "$out/r" --force "${extra[@]}" 2>&1 | grep '^Wrote')
    echo "  $label run $i: $line"
    fps+=("$(sed -E 's/.*\(([0-9.]+) frames\/s.*/\1/' <<<"$line")")
  done
  local m
  m=$(printf '%s\n' "${fps[@]}" | sort -n | sed -n 2p)
  awk -v f="$m" -v l="$label" 'BEGIN { printf "%s: median %.0f frames/s, %.2f ms/frame\n", l, f, 1000 / f }'
}
extra=("$@")
venv=${IRSIM_VENV:-/tmp/irsim-venv}
if [[ ! -x $venv/bin/python ]]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q ir-sim
fi
whole_run_ms() { # binary: ms per frame of the whole process, 1501 frames
  local t0 t1
  t0=$(date +%s.%N)
  "$1" render scenarios/delta_obstacle.toml --out "$out/side" --force "${extra[@]}" >/dev/null 2>&1
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", (b - a) * 1000 / 1501 }'
}
for i in 1 2 3; do
  ours=$(whole_run_ms "$bin")
  line="round $i: delta_obstacle whole process $ours ms/frame"
  if [[ -n ${BASELINE_BIN:-} ]]; then
    line+=", baseline $(whole_run_ms "$BASELINE_BIN") ms/frame"
  fi
  irsim=$("$venv/bin/python" scripts/irsim_frames.py 200 "$out/irsim" 2>/dev/null | grep '^irsim' | sed -E 's/.* ([0-9.]+) ms per saved frame/\1/')
  echo "$line, IR-SIM $irsim ms per saved frame: $(awk -v a="$irsim" -v b="$ours" 'BEGIN { printf "%.0fx", a / b }')"
done
[[ -n ${SIDE_BY_SIDE_ONLY:-} ]] && exit 0
median_of_three "as shipped" scenarios/delta_obstacle.toml X=1
median_of_three "sensor_fill = always" "$out/delta_obstacle_always.toml" X=1
median_of_three "one device" scenarios/delta_obstacle.toml FORMATION_SIM_LANES=1
for frames in 0..1500 0..300; do
  /usr/bin/time -v "$bin" render scenarios/delta_obstacle.toml --out "$out/big" --force \
    --width 1920 --height 1080 --frames "$frames" "$@" 2>"$out/time.txt" >/dev/null || { cat "$out/time.txt"; exit 1; }
  rss=$(grep 'Maximum resident' "$out/time.txt" | awk '{print $NF}')
  echo "1920x1080 frames $frames: peak RSS $((rss / 1024)) MiB"
done
# The 10 000-robot swarm at 1920x1080, whole run, level of detail, telemetry off.
"$bin" render scenarios/swarm_10k.toml --out "$out/swarm" --force --telemetry-every 0 "$@" 2>&1 | grep '^Wrote'
