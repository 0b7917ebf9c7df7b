#!/usr/bin/env bash
# CI: the hostile-input suites (issue 9, item 6) with their tallies printed. `cargo test
# --workspace` runs them too; here each prints its summary line (calls, typed errors, ok,
# panics, non-finite or invalid Ok, skipped) and the step fails on any panic or bad Ok.
# ASMC_HOSTILE_CASES=N scales the cases (CI: each suite's default, a few thousand per property;
# ASMC_HOSTILE_CASES=32000 makes about a million calls).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-20261212}"

echo "== hostile-input suites"
for suite in "asmc-core hostile" "asmc-constraints hostile" "asmc-plants hostile" \
    "asmc-examples hostile_files"; do
    set -- $suite
    cargo test --quiet -p "$1" --test "$2" -- --nocapture 2>&1 | grep -E '^hostile |test result' || {
        echo "hostile suite $1/$2 failed"
        cargo test --quiet -p "$1" --test "$2" 2>&1 | tail -40
        exit 1
    }
done
