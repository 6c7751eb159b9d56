#!/bin/bash
# One shard of a sweep per task of a Slurm job array; submitted by scripts/slurm/submit.sh, which
# exports SWEEP, OUT_DIR and FIBERSWEEP (and SHARD=I/N when it resubmits one shard). A task that
# dies keeps every job it finished: resubmitting the shard resumes it. Set the resources your
# jobs need here (a Table II job of N = 15 takes 1–10 s on one core; see `fibersweep run --dry-run`).
#SBATCH --job-name=fibersweep
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
: "${SWEEP:?set by submit.sh}" "${OUT_DIR:?set by submit.sh}" "${FIBERSWEEP:?set by submit.sh}"
# In the array, --shard slurm reads I and N from Slurm; a resubmitted task is told them.
exec "$FIBERSWEEP" run "$SWEEP" --shard "${SHARD:-slurm}" -o "$OUT_DIR/shard-$SLURM_ARRAY_TASK_ID.h5"
