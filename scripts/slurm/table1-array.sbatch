#!/usr/bin/env bash
# Table 1 as a Slurm array job: task K of N runs `asmc table1 --shard K/N` (the runs i with
# i % N == K) and writes its JSON lines to $OUT/shard-K.jsonl; a dependent job merges them.
#
#   cargo build --release --bin asmc            # once, on a shared file system
#   sbatch --array=0-7 scripts/slurm/table1-array.sbatch          # 8 shards
#   sbatch --dependency=afterok:<JOBID> scripts/slurm/table1-merge.sbatch
#
# or both in one go: scripts/slurm/submit.sh 8. Every task must get the same TABLE1_ARGS (the
# merge refuses shards of another campaign) and the same binary. Shards count from 0, so the
# array starts at 0; SLURM_ARRAY_TASK_COUNT is N.
#SBATCH --job-name=asmc-table1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=asmc-table1-%A_%a.log
set -euo pipefail
ASMC="${ASMC:-target/release/asmc}"
OUT="${OUT:-out/shards}"
: "${SLURM_ARRAY_TASK_ID:?run as an array job: sbatch --array=0-(N-1) ...}"
: "${SLURM_ARRAY_TASK_COUNT:?run as an array job: sbatch --array=0-(N-1) ...}"
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ]; then
  echo "the array must start at 0 (shards count from 0): --array=0-$((SLURM_ARRAY_TASK_COUNT - 1))" >&2
  exit 2
fi
mkdir -p "$OUT"
# shellcheck disable=SC2086 # TABLE1_ARGS is a list of options
"$ASMC" table1 ${TABLE1_ARGS:---seeds 5} --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" \
  > "$OUT/shard-$SLURM_ARRAY_TASK_ID.jsonl.tmp"
mv "$OUT/shard-$SLURM_ARRAY_TASK_ID.jsonl.tmp" "$OUT/shard-$SLURM_ARRAY_TASK_ID.jsonl"
