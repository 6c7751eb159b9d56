#!/bin/bash
# The merge of a sweep's shards, run by Slurm once every array task succeeded
# (submit.sh: --dependency=afterok). Exports: OUT_DIR, SHARDS, OUT, FIBERSWEEP.
#SBATCH --job-name=fibersweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=%x-%j.out
set -euo pipefail
: "${OUT_DIR:?set by submit.sh}" "${SHARDS:?set by submit.sh}" "${OUT:?set by submit.sh}" "${FIBERSWEEP:?set by submit.sh}"
shards=()
for ((i = 0; i < SHARDS; i++)); do shards+=("$OUT_DIR/shard-$i.h5"); done
exec "$FIBERSWEEP" merge "$OUT" "${shards[@]}" --force
