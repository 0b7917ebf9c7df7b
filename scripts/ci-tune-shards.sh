#!/usr/bin/env bash
# The tuning campaign shards (issue 14 item 1): scripts/tune-table.sh run whole, and as two
# shards in separate processes then merged, with small budgets, gives the same table and the
# same reports byte for byte; a merge with a row missing, or with a row made with other
# options, is refused. Needs the release binary (the main job builds it); about 5 s.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== tuning campaign: sharded = unsharded"
export ASMC="${CARGO_TARGET_DIR:-$PWD/target}/release/asmc"
[ -x "$ASMC" ] || cargo build --release --quiet --bin asmc
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
small=(--iterations 2 --certify-budget 3 --tune-seeds 1 --validation-seeds 2)
TUNE_OUT="$tmp/whole" scripts/tune-table.sh "${small[@]}" > "$tmp/whole.txt"
TUNE_OUT="$tmp/sharded" scripts/tune-table.sh --shard 1/3 "${small[@]}"
TUNE_OUT="$tmp/sharded" scripts/tune-table.sh --shard 0/3 "${small[@]}"
TUNE_OUT="$tmp/sharded" scripts/tune-table.sh --shard 2/3 "${small[@]}"
TUNE_OUT="$tmp/sharded" scripts/tune-table.sh --merge > "$tmp/sharded.txt"
cmp "$tmp/whole.txt" "$tmp/sharded.txt"
diff -r "$tmp/whole" "$tmp/sharded"
[ "$(grep -c '^| (' "$tmp/whole.txt")" -eq 8 ] || { echo "expected 8 rows" >&2; exit 1; }
# A row missing: refused, naming it.
rm -r "$tmp/sharded/law21-varying-gain"
if TUNE_OUT="$tmp/sharded" scripts/tune-table.sh --merge > /dev/null 2> "$tmp/err"; then
  echo "a merge with a missing row was accepted" >&2; exit 1
fi
grep -q "law21-varying-gain/report.json: missing" "$tmp/err"
# A row made with other options: refused, naming it.
TUNE_OUT="$tmp/other" scripts/tune-table.sh --shard 7/8 --iterations 2 --certify-budget 3 --tune-seeds 1 --validation-seeds 3
cp -r "$tmp/other/law21-varying-gain" "$tmp/sharded/"
if TUNE_OUT="$tmp/sharded" scripts/tune-table.sh --merge > /dev/null 2> "$tmp/err"; then
  echo "a merge with a foreign row was accepted" >&2; exit 1
fi
grep -q "law21-varying-gain/report.json: made with other options" "$tmp/err"
# Bad shard specifications.
for bad in 3/3 x/2 1/0; do
  if scripts/tune-table.sh --shard "$bad" > /dev/null 2>&1; then echo "--shard $bad accepted" >&2; exit 1; fi
done
echo "tuning campaign: 3 shards merged = the whole run (8 rows, reports identical); missing and foreign rows refused"
