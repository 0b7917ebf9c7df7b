#!/usr/bin/env bash
# Instructions per verified case (law (9), 20 s, every Theorem 1 claim; the `verify` bench's
# cases), a figure for regressions that does not depend on the machine's load: builds
# asmc-verify/examples/verify_instructions.rs (release) and counts, under
# `valgrind --tool=callgrind`, (count with K cases - count with none) / K, at Dopri5 rtol 1e-5
# and 1e-7, claims every 0.1 s and 0.02 s.
#   scripts/callgrind-verify.sh [K] [MODE]   # K cases per figure, default 16; MODE dense or
#                                            # segments (verify_instructions' MODE; default: CheckConfig's)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "valgrind not found (apt-get install valgrind)" >&2; exit 1; }
k="${1:-16}"
mode="${2:-}"
cargo build --release --quiet -p asmc-verify --example verify_instructions
exe="${CARGO_TARGET_DIR:-target}/release/examples/verify_instructions"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

count() {
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$exe" "$@" >/dev/null 2>"$tmp/cg.err"
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$tmp/cg.err"
}

for dt in 0.1 0.02; do
  for rtol in 1e-5 1e-7; do
    base="$(count "$rtol" "$dt" 0 $mode)"
    with="$(count "$rtol" "$dt" "$k" $mode)"
    echo "rtol $rtol, claims every $dt s${mode:+, $mode}: $(((with - base) / k)) instructions per case"
  done
done
