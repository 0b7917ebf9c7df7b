#!/usr/bin/env bash
# Instruction counts, a figure for regressions that does not depend on the machine's load:
# builds examples/examples/instructions.rs (release) and counts, under
# `valgrind --tool=callgrind`, the instructions of one law (9) control step (10,000 steps, at
# mu = 1 and mu = 0.75) and of
# one 120 s formation run (law (9), constant leader, `gain` actuator, noise on; 4 and 1 RK4 steps
# per hold, and on the plant's exact flow, `--integrator exact`, with its trace and with only the
# metrics' samples, as `asmc run` keeps them). Each figure is (count with K repetitions - count
# with none) / K, so process start-up is not counted. Then the whole `asmc run` process of the
# scipy comparison (exact flow, JSON report), from its first instruction (the dynamic loader's)
# to its exit, and what it adds to the run in process (loader, start-up, arguments, report),
# for the ordinary build and for the static-pie build of scripts/scipy-compare/run.sh.
#   scripts/callgrind.sh            # prints instructions per step and per run
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "valgrind not found (apt-get install valgrind)" >&2; exit 1; }
cargo build --release --quiet --example instructions --bin asmc
exe="${CARGO_TARGET_DIR:-target}/release/examples/instructions"
asmc="${CARGO_TARGET_DIR:-target}/release/asmc"
# The static-pie build of scripts/scipy-compare/run.sh (its own target directory: a second
# build of the dependencies on a fresh checkout).
asmc_static="$(bash scripts/build-static-pie.sh)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Instructions (Ir) of `instructions ARGS...` under callgrind.
count() {
  count_of "$exe" "$@"
}

# Instructions (Ir) of the process `PROGRAM ARGS...` under callgrind.
count_of() {
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$@" >/dev/null 2>"$tmp/cg.err"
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
run_exact_metrics="$(per run-exact-metrics 1)"
whole_args=(run --law 9 --scenario constant --actuator gain --integrator exact --format json)
whole="$(count_of "$asmc" "${whole_args[@]}")"
whole_static="$(count_of "$asmc_static" "${whole_args[@]}")"
echo "law (9) control step, N = 2, f64, mu = 1: $step instructions"
echo "law (9) control step, N = 2, f64, mu = 0.75: $step075 instructions"
echo "120 s formation run, law (9), constant leader, gain actuator, noise on: $run instructions"
echo "the same run with 1 RK4 step per hold (--steps-per-hold 1): $run1 instructions"
echo "the same run on the exact flow (--integrator exact): $run_exact instructions"
echo "the same keeping only the metrics' samples (as asmc run does): $run_exact_metrics instructions"
echo "the whole process asmc run --law 9 --scenario constant --actuator gain --integrator exact --format json: $whole instructions ($((whole - run_exact_metrics)) more than its run)"
echo "the same process, static-pie build: $whole_static instructions ($((whole_static - run_exact_metrics)) more than its run)"
