#!/usr/bin/env bash
# The merge step of campaign-array.sbatch (run afterok on the array): merges $OUT/shard-*.jsonl
# into the unsharded run's output, byte for byte: $OUT/table1.json and table1.md for table1
# (the Markdown summary says "merged from N shards" instead of the wall time), $OUT/verify.jsonl
# or $OUT/falsify.jsonl (one line per item, then the summary line) for the others. A missing,
# duplicate or foreign shard fails the job with the file and line named.
#SBATCH --job-name=asmc-campaign-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:05:00
#SBATCH --output=asmc-campaign-merge-%j.log
set -euo pipefail
CAMPAIGN="${CAMPAIGN:-table1}"
OUT="${OUT:-out/$CAMPAIGN}"
case "$CAMPAIGN" in
  table1)
    "${ASMC:-target/release/asmc}" table1 --merge "$OUT"/shard-*.jsonl --format json > "$OUT/table1.json"
    "${ASMC:-target/release/asmc}" table1 --merge "$OUT"/shard-*.jsonl --format markdown > "$OUT/table1.md"
    cat "$OUT/table1.md" ;;
  verify | falsify)
    "${CAMPAIGN_BIN:-target/release/examples/campaign}" "$CAMPAIGN" --merge "$OUT"/shard-*.jsonl > "$OUT/$CAMPAIGN.jsonl"
    tail -n 1 "$OUT/$CAMPAIGN.jsonl" ;;
  tune)
    TUNE_OUT="$OUT" scripts/tune-table.sh --merge ;;
  *) echo "CAMPAIGN=$CAMPAIGN: must be table1, verify, falsify or tune" >&2; exit 2 ;;
esac
