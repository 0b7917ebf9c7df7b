#!/usr/bin/env bash
# Any sharded campaign as a Slurm array job: task K of N runs shard K/N of CAMPAIGN and writes
# its JSON lines to $OUT/shard-K.jsonl; campaign-merge.sbatch (afterok) merges them.
#
#   CAMPAIGN=table1   "$ASMC" table1 $ARGS --jobs C --shard K/N          (ARGS default --seeds 5)
#   CAMPAIGN=verify   "$CAMPAIGN_BIN" verify $ARGS --threads C --shard K/N   (default --cases 200)
#   CAMPAIGN=falsify  "$CAMPAIGN_BIN" falsify $ARGS --threads C --shard K/N  (default --searches 50)
#   CAMPAIGN=tune     scripts/tune-table.sh --shard K/N $ARGS (the 8 rows of the tuning table;
#                     each row's report directory under $OUT; no JSON lines)
#
# C is SLURM_CPUS_PER_TASK (default 1). ASMC defaults to target/release/asmc
# (`cargo build --release --bin asmc`), CAMPAIGN_BIN to target/release/examples/campaign
# (`cargo build --release -p asmc-verify --example campaign`), OUT to out/<CAMPAIGN>; all on a
# shared file system. Submit both with scripts/slurm/submit.sh N. Every task must get the same
# ARGS and binary (the merge refuses a foreign shard). Shards count from 0: --array=0-(N-1).
#SBATCH --job-name=asmc-campaign
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=asmc-campaign-%A_%a.log
set -euo pipefail
CAMPAIGN="${CAMPAIGN:-table1}"
OUT="${OUT:-out/$CAMPAIGN}"
: "${SLURM_ARRAY_TASK_ID:?run as an array job: sbatch --array=0-(N-1) ...}"
: "${SLURM_ARRAY_TASK_COUNT:?run as an array job: sbatch --array=0-(N-1) ...}"
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ]; then
  echo "the array must start at 0 (shards count from 0): --array=0-$((SLURM_ARRAY_TASK_COUNT - 1))" >&2
  exit 2
fi
shard="$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
cpus="${SLURM_CPUS_PER_TASK:-1}"
mkdir -p "$OUT"
tmp="$OUT/shard-$SLURM_ARRAY_TASK_ID.jsonl.tmp"
# shellcheck disable=SC2086 # ARGS is a list of options
case "$CAMPAIGN" in
  table1) "${ASMC:-target/release/asmc}" table1 ${ARGS:---seeds 5} --jobs "$cpus" --shard "$shard" > "$tmp" ;;
  verify) "${CAMPAIGN_BIN:-target/release/examples/campaign}" verify ${ARGS:---cases 200} --threads "$cpus" --shard "$shard" > "$tmp" ;;
  falsify) "${CAMPAIGN_BIN:-target/release/examples/campaign}" falsify ${ARGS:---searches 50} --threads "$cpus" --shard "$shard" > "$tmp" ;;
  tune) ASMC="${ASMC:-target/release/asmc}" TUNE_OUT="$OUT" scripts/tune-table.sh --shard "$shard" ${ARGS:-}; exit 0 ;;
  *) echo "CAMPAIGN=$CAMPAIGN: must be table1, verify, falsify or tune" >&2; exit 2 ;;
esac
mv "$tmp" "$OUT/shard-$SLURM_ARRAY_TASK_ID.jsonl"
