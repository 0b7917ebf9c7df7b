#!/usr/bin/env bash
# Regenerates the falsification benchmark (issue 14 item 6): planted failures with a known
# cause, the repository's falsifier against uniform random search at the same budget over the
# same cube. Writes docs/falsify-bench/table.md (the README's table) and
# docs/falsify-bench/bench.json (every seed's first-violation index, one counterexample per
# method). Extra arguments go to the program, e.g. `--seeds 20 --threads 2`; defaults: 50 seeds,
# a budget of 300 simulations, 2000 uniform points for the difficulty, 50-point initial design.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet -p asmc-verify --example falsify_bench
out=docs/falsify-bench
mkdir -p "$out"
"${CARGO_TARGET_DIR:-target}"/release/examples/falsify_bench --json "$out/bench.json" "$@" > "$out/table.md"
cat "$out/table.md"
