#!/usr/bin/env bash
# Submits a campaign as an array of N shards and the merge after it: scripts/slurm/submit.sh N.
# Without CAMPAIGN: Table 1 (table1-array.sbatch and table1-merge.sbatch; TABLE1_ARGS, ASMC and
# OUT are passed on to the jobs). With CAMPAIGN=table1|verify|falsify|tune: campaign-array.sbatch and
# campaign-merge.sbatch (ARGS, ASMC, CAMPAIGN_BIN and OUT are passed on).
set -euo pipefail
cd "$(dirname "$0")/../.."
n="${1:?usage: [CAMPAIGN=table1|verify|falsify|tune] scripts/slurm/submit.sh N}"
if [ -z "${CAMPAIGN:-}" ]; then
  rm -f "${OUT:-out/shards}"/shard-*.jsonl
  array=$(sbatch --parsable --export=ALL --array="0-$((n - 1))" scripts/slurm/table1-array.sbatch)
  sbatch --parsable --export=ALL --dependency="afterok:${array%%;*}" scripts/slurm/table1-merge.sbatch
else
  rm -f "${OUT:-out/$CAMPAIGN}"/shard-*.jsonl
  array=$(sbatch --parsable --export=ALL --array="0-$((n - 1))" scripts/slurm/campaign-array.sbatch)
  sbatch --parsable --export=ALL --dependency="afterok:${array%%;*}" scripts/slurm/campaign-merge.sbatch
fi
