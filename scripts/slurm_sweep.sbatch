#!/usr/bin/env bash
# One shard of a sweep per Slurm array task (docs/cluster.md). Submit with
#
#   jobid=$(sbatch --parsable --array=1-16 scripts/slurm_sweep.sbatch)
#   sbatch --dependency=afterany:$jobid --export=ALL,SHARDS=16 scripts/slurm_merge.sh
#
# SWEEP, OUT and FORMATION_SIM may be set in the environment (sbatch --export=ALL,...).
# A pre-empted or requeued task runs this again and --resume continues its shard.
#SBATCH --job-name=formation-sweep
#SBATCH --array=1-16
#SBATCH --cpus-per-task=8
#SBATCH --mem=1G
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=formation-sweep-%A_%a.log
set -euo pipefail

SWEEP=${SWEEP:-sweeps/global_stability.toml}
OUT=${OUT:-output/global_stability}
FORMATION_SIM=${FORMATION_SIM:-formation-sim}
K=${SLURM_ARRAY_TASK_ID:?run under sbatch --array, or set SLURM_ARRAY_TASK_ID}
N=${SLURM_ARRAY_TASK_COUNT:?run under sbatch --array, or set SLURM_ARRAY_TASK_COUNT}

"$FORMATION_SIM" sweep "$SWEEP" --shard "$K/$N" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$OUT/shard-$K-of-$N" --resume
