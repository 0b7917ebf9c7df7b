#!/usr/bin/env bash
# Submits Table 1 as an array of N shards and the merge after it: scripts/slurm/submit.sh N
# (TABLE1_ARGS, ASMC and OUT are passed on to the jobs).
set -euo pipefail
cd "$(dirname "$0")/../.."
n="${1:?usage: scripts/slurm/submit.sh N}"
rm -f "${OUT:-out/shards}"/shard-*.jsonl
array=$(sbatch --parsable --export=ALL --array="0-$((n - 1))" scripts/slurm/table1-array.sbatch)
sbatch --parsable --export=ALL --dependency="afterok:${array%%;*}" scripts/slurm/table1-merge.sbatch
