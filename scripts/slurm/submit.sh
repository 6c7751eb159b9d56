#!/usr/bin/env bash
# Submit a sweep to Slurm as a job array of SHARDS shards and, depending on it, the merge:
#
#   scripts/slurm/submit.sh SWEEP.toml SHARDS [OUT_DIR]
#
# writes OUT_DIR/shard-I.h5 (I = 0 … SHARDS−1) and then OUT_DIR/<sweep name>.h5 (OUT_DIR defaults to
# results/<sweep name>). A shard that died (time limit, node failure) resumes when resubmitted:
#
#   scripts/slurm/submit.sh --task I SWEEP.toml SHARDS [OUT_DIR]
#
# submits shard I alone and the merge after it (the first merge never runs: its dependency
# failed). Extra sbatch options go in SBATCH_OPTIONS (for example "--partition=short"); the
# resources are in scripts/slurm/array.sbatch. Prints the two job ids.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
task=""
if [[ "${1:-}" == "--task" ]]; then
    task="${2:?--task needs a shard index}"
    shift 2
fi
if [[ $# -lt 2 || $# -gt 3 ]]; then
    sed -n '2,14p' "$0" >&2
    exit 2
fi
sweep="$(realpath "$1")"
shards="$2"
name="$(basename "$sweep" .toml)"
out_dir="$(realpath -m "${3:-results/$name}")"
[[ -f "$sweep" ]] || { echo "submit.sh: $1: no such sweep file" >&2; exit 2; }
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: SHARDS = $shards: expected a positive integer" >&2; exit 2; }
[[ -z "$task" || ( "$task" =~ ^[0-9]+$ && "$task" -lt "$shards" ) ]] || { echo "submit.sh: --task $task: expected a shard index below $shards" >&2; exit 2; }
fibersweep="${FIBERSWEEP:-$(command -v fibersweep || echo "$here/../../target/release/fibersweep")}"
[[ -x "$fibersweep" ]] || { echo "submit.sh: no fibersweep binary at $fibersweep: cargo build --release, or set FIBERSWEEP" >&2; exit 2; }
fibersweep="$(realpath "$fibersweep")"
# Every job of the sweep is checked here, before anything is queued.
"$fibersweep" run "$sweep" --dry-run > /dev/null
mkdir -p "$out_dir"
cd "$out_dir"
export SWEEP="$sweep" OUT_DIR="$out_dir" SHARDS="$shards" OUT="$out_dir/$name.h5" FIBERSWEEP="$fibersweep"
if [[ -n "$task" ]]; then
    array=$(sbatch --parsable ${SBATCH_OPTIONS:-} --export=ALL,SHARD="$task/$shards" --array="$task" "$here/array.sbatch")
else
    array=$(sbatch --parsable ${SBATCH_OPTIONS:-} --export=ALL --array="0-$((shards - 1))" "$here/array.sbatch")
fi
array="${array%%;*}"
merge=$(sbatch --parsable ${SBATCH_OPTIONS:-} --export=ALL --dependency="afterok:$array" "$here/merge.sbatch")
echo "array $array, merge ${merge%%;*}"
