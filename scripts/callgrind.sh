#!/usr/bin/env bash
# Instruction counts, a figure for regressions that does not depend on the machine's load:
# builds examples/examples/instructions.rs (release) and counts, under
# `valgrind --tool=callgrind`, the instructions of one law (9) control step (10,000 steps, at
# mu = 1 and mu = 0.75) and of
# one 120 s formation run (law (9), constant leader, `gain` actuator, noise on; 4 and 1 RK4 steps
# per hold, and on the plant's exact flow, `--integrator exact`). Each figure is
# (count with K repetitions - count with none) / K, so process start-up is not counted.
#   scripts/callgrind.sh            # prints instructions per step and per run
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "valgrind not found (apt-get install valgrind)" >&2; exit 1; }
cargo build --release --quiet --example instructions
exe="${CARGO_TARGET_DIR:-target}/release/examples/instructions"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Instructions (Ir) of `instructions ARGS...` under callgrind.
count() {
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$exe" "$@" >/dev/null 2>"$tmp/cg.err"
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$tmp/cg.err"
}

per() { # per WHAT K
  local base with
  base="$(count "$1" 0)"
  with="$(count "$1" "$2")"
  echo $(((with - base) / $2))
}

step="$(per step 10000)"
step075="$(per step075 10000)"
run="$(per run 1)"
run1="$(per run1 1)"
run_exact="$(per run-exact 1)"
echo "law (9) control step, N = 2, f64, mu = 1: $step instructions"
echo "law (9) control step, N = 2, f64, mu = 0.75: $step075 instructions"
echo "120 s formation run, law (9), constant leader, gain actuator, noise on: $run instructions"
echo "the same run with 1 RK4 step per hold (--steps-per-hold 1): $run1 instructions"
echo "the same run on the exact flow (--integrator exact): $run_exact instructions"
