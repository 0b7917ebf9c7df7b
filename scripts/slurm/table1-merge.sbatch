#!/usr/bin/env bash
# The merge step of scripts/slurm/table1-array.sbatch: run after the array (afterok), it prints
# the table from all shards' lines into $OUT/table1.json and $OUT/table1.md, byte-identical to
# the unsharded run (the Markdown summary says "merged from N shards" instead of the wall time).
# A missing, duplicate or foreign shard fails the job with the shard named.
#SBATCH --job-name=asmc-table1-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:05:00
#SBATCH --output=asmc-table1-merge-%j.log
set -euo pipefail
ASMC="${ASMC:-target/release/asmc}"
OUT="${OUT:-out/shards}"
"$ASMC" table1 --merge "$OUT"/shard-*.jsonl --format json > "$OUT/table1.json"
"$ASMC" table1 --merge "$OUT"/shard-*.jsonl --format markdown > "$OUT/table1.md"
cat "$OUT/table1.md"
