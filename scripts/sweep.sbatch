#!/bin/bash
# Slurm job array: one shard of a 64-way sweep per task (docs/sweeps.md, "Clusters").
#   sbatch scripts/sweep.sbatch            # from the repository root, build/capsim built
#   then: build/capsim sweep merge sweeps/stiffness/shard_* --out sweeps/stiffness/all
# Resubmitting the same array redoes only the runs that are not complete.
#SBATCH --job-name=capsim-sweep
#SBATCH --array=0-63
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=sweeps/stiffness/slurm-%A_%a.out
set -euo pipefail
OUT=sweeps/stiffness/shard_${SLURM_ARRAY_TASK_ID}
mkdir -p sweeps/stiffness
build/capsim sweep scenes/sine.yaml --out "$OUT" \
  --set tether.bending_stiffness=log:1e-5:1e-3:9 --trials 4 \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "${SLURM_ARRAY_TASK_ID}/64"
