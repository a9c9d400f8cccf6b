#!/usr/bin/env bash
# Merges the shards that scripts/slurm_sweep.sbatch wrote (docs/cluster.md): run it as
# a job that depends on the array (sbatch --dependency=afterany:JOBID), or by hand.
# Exit 1 names the runs that are missing; rerun their shards (they resume) and merge
# again.
#SBATCH --job-name=formation-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:30:00
#SBATCH --output=formation-merge-%j.log
set -euo pipefail

OUT=${OUT:-output/global_stability}
FORMATION_SIM=${FORMATION_SIM:-formation-sim}
N=${SHARDS:?set SHARDS to the array size}

shards=()
for ((k = 1; k <= N; k++)); do
  shards+=("$OUT/shard-$k-of-$N")
done
# Writes runs.csv, runs.parquet, stats.json, stats.md and plots/ into $OUT/merged.
"$FORMATION_SIM" merge "${shards[@]}" --out "$OUT/merged" --force
