#!/usr/bin/env bash
# The side-by-side comparison of issue 11: one 120 s formation run (law (9), constant leader,
# `gain` actuator, noise on) by asmc and by a Python implementation with scipy's solve_ivp
# (RK45, rtol 1e-6 between samples; formation.py), both timed and both compared with a
# fine-step reference run (asmc, RK4 with 256 steps per hold, step 1/7680 s).
#
#   scripts/scipy-compare/run.sh [SEED] [REPEAT]     # defaults: seed 1, best of 5
#
# Installs numpy and scipy with pip into a virtual environment under the target directory (not
# run by CI). asmc is timed as a whole process (start-up, JSON output included), best of REPEAT
# runs; the Python run in process (the interpreter's and scipy's start-up not included), best of
# REPEAT runs. Both see the same noise: asmc's sequence, written by the `noise_sequence` example.
# Prints, for asmc at 4 RK4 steps per hold (the default), at the coarsest RK4 step whose RMSE is
# within 0.01 mm of the reference's, and on the plant's exact flow (`--integrator exact`: the
# unicycles' closed-form flow over each hold, no integrator steps), and for scipy: the RMSE
# (mm), its distance from the reference's, the time, and scipy's time over asmc's.
set -euo pipefail
cd "$(dirname "$0")/../.."
seed="${1:-1}"
repeat="${2:-5}"
target="${CARGO_TARGET_DIR:-target}"
venv="$target/scipy-venv"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import numpy, scipy' 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet numpy scipy
fi
cargo build --release --quiet --bin asmc --example noise_sequence
asmc="$target/release/asmc"
"$target/release/examples/noise_sequence" "$seed" 3601 >"$tmp/noise.txt"

# asmc's run at N RK4 steps per hold (N = exact: on the exact flow): writes $tmp/asmc_N.json,
# prints the best wall time (s).
asmc_run() {
  local n="$1" reps="$2"
  "$venv/bin/python" - "$asmc" "$seed" "$n" "$reps" "$tmp/asmc_$n.json" <<'PY'
import subprocess, sys, time
exe, seed, n, reps, out = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]
method = ["--integrator", "exact"] if n == "exact" else ["--steps-per-hold", n]
cmd = [exe, "run", "--law", "9", "--scenario", "constant", "--actuator", "gain",
       "--seed", seed, *method, "--format", "json"]
best = float("inf")
for _ in range(reps):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, check=True, capture_output=True)
    best = min(best, time.perf_counter() - t0)
open(out, "wb").write(r.stdout)
print(best)
PY
}

rmse() { "$venv/bin/python" -c 'import json,sys; print(json.load(open(sys.argv[1]))["rmse_mm"])' "$1"; }

asmc_run 256 1 >/dev/null
ref="$(rmse "$tmp/asmc_256.json")"
t_default="$(asmc_run 4 "$repeat")"
# The coarsest step that keeps the RMSE within 0.01 mm of the reference's.
coarse=""
for n in 1 2 3 4; do
  t="$(asmc_run "$n" "$repeat")"
  if "$venv/bin/python" -c 'import sys; sys.exit(0 if abs(float(sys.argv[1]) - float(sys.argv[2])) <= 0.01 else 1)' \
      "$(rmse "$tmp/asmc_$n.json")" "$ref"; then
    coarse="$n"
    t_coarse="$t"
    break
  fi
done
[ -n "$coarse" ] || { echo "no step of 1-4 per hold is within 0.01 mm of the reference" >&2; exit 1; }
t_exact="$(asmc_run exact "$repeat")"
"$venv/bin/python" scripts/scipy-compare/formation.py "$tmp/noise.txt" --repeat "$repeat" >"$tmp/scipy.json"

"$venv/bin/python" - "$tmp" "$ref" "$coarse" "$t_default" "$t_coarse" "$t_exact" <<'PY'
import json, os, platform, sys
tmp, ref, coarse, t_default, t_coarse, t_exact = sys.argv[1], float(sys.argv[2]), sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6])
sp = json.load(open(os.path.join(tmp, "scipy.json")))
if sp["metrics"] is None:
    sys.exit(f"the scipy run lost the feature at t = {sp['feature_lost_at']}")
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
print(f"machine: {cpu}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
print(f"reference (asmc, RK4, 256 steps per hold): RMSE {ref:.6f} mm")
rows = [
    ("asmc, RK4, 4 steps per hold (default)", json.load(open(os.path.join(tmp, "asmc_4.json")))["rmse_mm"], t_default),
    (f"asmc, RK4, {coarse} step(s) per hold (coarsest within 0.01 mm)", json.load(open(os.path.join(tmp, f"asmc_{coarse}.json")))["rmse_mm"], t_coarse),
    ("asmc, exact flow (--integrator exact)", json.load(open(os.path.join(tmp, "asmc_exact.json")))["rmse_mm"], t_exact),
    ("scipy solve_ivp RK45, rtol 1e-6", sp["metrics"]["rmse_mm"], sp["best_s"]),
]
for name, r, t in rows:
    print(f"{name}: RMSE {r:.6f} mm ({r - ref:+.2e} mm from the reference), {1000 * t:.2f} ms")
print(f"scipy / asmc (default step): {sp['best_s'] / t_default:.0f}x")
print(f"scipy / asmc ({coarse} step(s) per hold): {sp['best_s'] / t_coarse:.0f}x")
print(f"scipy / asmc (exact flow): {sp['best_s'] / t_exact:.0f}x")
if abs(json.load(open(os.path.join(tmp, "asmc_exact.json")))["rmse_mm"] - ref) > 0.01:
    sys.exit("the exact flow's RMSE is not within 0.01 mm of the reference's")
PY
