#!/usr/bin/env bash
# The side-by-side comparison of issue 11: one 120 s formation run (law (9), constant leader,
# `gain` actuator, noise on) by asmc and by a Python implementation with scipy's solve_ivp
# (RK45, rtol 1e-6 between samples; formation.py), both timed and both compared with a
# fine-step reference run (asmc, RK4 with 256 steps per hold, step 1/7680 s).
#
#   scripts/scipy-compare/run.sh [SEED] [REPEAT]     # defaults: seed 1, best of 5
#
# Installs numpy and scipy with pip into a virtual environment under the target directory (not
# run by CI). asmc is built twice: as `cargo build --release` builds it (dynamically linked
# against glibc, libm and libgcc_s) and as a static-pie executable (scripts/build-static-pie.sh:
# no dynamic loader and no shared libraries to map at start-up, address-space randomisation
# kept). Both print the same bytes (checked). asmc is timed as a whole process (exec to exit:
# start-up, JSON output included),
# best of REPEAT runs, by two launchers (launch.py: posix_spawn + waitpid, and
# subprocess.run(capture_output=True)), each also timing /bin/true; the Python run in process
# (the interpreter's and scipy's start-up not included), best of REPEAT runs. Both see the same
# noise: asmc's sequence, written by the `noise_sequence` example.
# Prints, for asmc at 4 RK4 steps per hold (the default), at the coarsest RK4 step whose RMSE is
# within 0.01 mm of the reference's, and on the plant's exact flow (`--integrator exact`: the
# unicycles' closed-form flow over each hold, no integrator steps), the first and the last also
# for the static-pie build, and for scipy: the RMSE
# (mm), its distance from the reference's, the time per launcher, and scipy's time over
# asmc's.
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
# The static-pie build (scripts/build-static-pie.sh; checked to be one).
asmc_static="$(bash scripts/build-static-pie.sh)"
"$target/release/examples/noise_sequence" "$seed" 3601 >"$tmp/noise.txt"

# The launchers that time a whole process, from its start to its exit (scripts/scipy-compare/
# launch.py): `spawn` is os.posix_spawn + waitpid with stdout to a file (the least the
# launcher adds), `subprocess` Python's subprocess.run(capture_output=True) (the launcher of
# the first comparisons, kept so that their figures stay comparable). Both also time /bin/true,
# the cost of a process that does nothing, printed beside.
launch() { "$venv/bin/python" scripts/scipy-compare/launch.py "$@"; }

# asmc's run at N RK4 steps per hold (N = exact: on the exact flow): writes $tmp/asmc_N.json
# and $tmp/time_N.json (the best wall time of REPS runs per launcher, s).
# With a third argument `static`, the same for the static-pie build: writes
# $tmp/asmc_N_static.json and $tmp/time_N_static.json, and fails unless its report is the
# dynamic build's, byte for byte.
asmc_run() {
  local n="$1" reps="$2" build="${3:-}"
  local method=(--steps-per-hold "$n")
  [ "$n" = exact ] && method=(--integrator exact)
  local exe="$asmc" tag="$n"
  [ "$build" = static ] && exe="$asmc_static" tag="${n}_static"
  launch "$reps" "$tmp/asmc_$tag.json" "$exe" run --law 9 --scenario constant --actuator gain \
    --seed "$seed" "${method[@]}" --format json >"$tmp/time_$tag.json"
  if [ "$build" = static ]; then
    cmp -s "$tmp/asmc_$n.json" "$tmp/asmc_$tag.json" \
      || { echo "the static-pie build's report differs from the dynamic build's" >&2; exit 1; }
  fi
}

rmse() { "$venv/bin/python" -c 'import json,sys; print(json.load(open(sys.argv[1]))["rmse_mm"])' "$1"; }

asmc_run 256 1
ref="$(rmse "$tmp/asmc_256.json")"
asmc_run 4 "$repeat"
asmc_run 4 "$repeat" static
# The coarsest step that keeps the RMSE within 0.01 mm of the reference's.
coarse=""
for n in 1 2 3 4; do
  asmc_run "$n" "$repeat"
  if "$venv/bin/python" -c 'import sys; sys.exit(0 if abs(float(sys.argv[1]) - float(sys.argv[2])) <= 0.01 else 1)' \
      "$(rmse "$tmp/asmc_$n.json")" "$ref"; then
    coarse="$n"
    break
  fi
done
[ -n "$coarse" ] || { echo "no step of 1-4 per hold is within 0.01 mm of the reference" >&2; exit 1; }
asmc_run exact "$repeat"
asmc_run exact "$repeat" static
launch "$repeat" "$tmp/true.out" /bin/true >"$tmp/time_true.json"
"$venv/bin/python" scripts/scipy-compare/formation.py "$tmp/noise.txt" --repeat "$repeat" >"$tmp/scipy.json"

"$venv/bin/python" - "$tmp" "$ref" "$coarse" <<'PY'
import json, os, platform, sys
tmp, ref, coarse = sys.argv[1], float(sys.argv[2]), sys.argv[3]
load = lambda name: json.load(open(os.path.join(tmp, name)))
sp = load("scipy.json")
if sp["metrics"] is None:
    sys.exit(f"the scipy run lost the feature at t = {sp['feature_lost_at']}")
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
print(f"machine: {cpu}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
print(f"reference (asmc, RK4, 256 steps per hold): RMSE {ref:.6f} mm")
print("asmc is timed as a whole process, best of the runs, by two launchers: posix_spawn + waitpid"
      " with stdout to a file (spawn), and subprocess.run(capture_output=True) (subprocess)")
ms = lambda t: f"{1000 * t:.2f} ms"
true = load("time_true.json")
print(f"/bin/true: spawn {ms(true['spawn'])}, subprocess {ms(true['subprocess'])}")
rows = [
    ("asmc, RK4, 4 steps per hold (default)", "4"),
    ("asmc, RK4, 4 steps per hold, static-pie build", "4_static"),
    (f"asmc, RK4, {coarse} step(s) per hold (coarsest within 0.01 mm)", coarse),
    ("asmc, exact flow (--integrator exact)", "exact"),
    ("asmc, exact flow, static-pie build", "exact_static"),
]
for name, n in rows:
    r, t = load(f"asmc_{n}.json")["rmse_mm"], load(f"time_{n}.json")
    print(f"{name}: RMSE {r:.6f} mm ({r - ref:+.2e} mm from the reference), spawn {ms(t['spawn'])}"
          f" ({sp['best_s'] / t['spawn']:.0f}x), subprocess {ms(t['subprocess'])}"
          f" ({sp['best_s'] / t['subprocess']:.0f}x)")
r = sp["metrics"]["rmse_mm"]
print(f"scipy solve_ivp RK45, rtol 1e-6, in process: RMSE {r:.6f} mm ({r - ref:+.2e} mm from the"
      f" reference), {ms(sp['best_s'])}")
if abs(load("asmc_exact.json")["rmse_mm"] - ref) > 0.01:
    sys.exit("the exact flow's RMSE is not within 0.01 mm of the reference's")
PY
