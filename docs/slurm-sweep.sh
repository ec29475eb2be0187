#!/usr/bin/env bash
# A shockjet sweep as a Slurm job array: each array task runs one shard of
# the sweep, a last job merges the shards' tables once all have finished.
#
#   sbatch --array=1-8 docs/slurm-sweep.sh cases/sweeps/laptop-mach.toml /scratch/$USER/laptop-mach
#   # when the array is done (or chained: sbatch --dependency=afterok:JOBID ...):
#   shockjet sweep --collect /scratch/$USER/laptop-mach
#
# Every task writes into the same folder (a shared file system): members are
# in members/<name>/, each shard's table in results-shard-I-of-N.json, the
# shared packings in packings/ (the first task to need one makes it; a task
# that finds it reuses it; both write the same bytes, atomically). A task
# that is killed (time limit, pre-emption) is simply resubmitted: members
# that finished are skipped, the one that was running continues from its
# last checkpoint (--checkpoint-every; without it, it starts again).
#
# Without a shared file system give each task its own folder, copy the
# folders back and collect them together:
#   shockjet sweep --collect run-1 run-2 ... --out merged
#
#SBATCH --job-name=shockjet-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
SWEEP=${1:?usage: sbatch --array=1-N docs/slurm-sweep.sh SWEEP.toml OUT}
OUT=${2:?usage: sbatch --array=1-N docs/slurm-sweep.sh SWEEP.toml OUT}
BIN=${SHOCKJET:-shockjet}
I=${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=1-N}
N=${SLURM_ARRAY_TASK_COUNT:?run this with sbatch --array=1-N}
# One member at a time per task, on the task's cores (results do not depend
# on the thread count).
"$BIN" --threads "${SLURM_CPUS_PER_TASK:-1}" sweep "$SWEEP" --out "$OUT" \
  --shard "$I/$N" --checkpoint-every "${CHECKPOINT_TAU:-5}" --quiet
