#!/usr/bin/env bash
# Regenerates the README's "Gain tuning" table (issue 14 items 1-5): laws (9) and (21) tuned
# with `asmc tune` for each of the paper's scenarios (constant, varying) with the `lag` and the
# time-varying-gain (`gain`) actuators, against the paper's gains. Tuning on seeds 1-3,
# validation on the held-out seeds 101-110, certification by the falsifier (200 cases per
# design and scenario, the same attack on the paper's gains for comparison). Writes
# docs/tuning/law<L>-<scenario>-<actuator>/{report.json,report.md,gains.json} (gains.json only
# for a certified result) and docs/tuning/table.md, and prints the table. Extra arguments go to
# every `asmc tune` run (e.g. `--iterations 20`). About a minute in release mode on this
# machine (2 shared cores).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin asmc
asmc="${CARGO_TARGET_DIR:-target}/release/asmc"
out=docs/tuning
mkdir -p "$out"
for law in 9 21; do
  for scenario in constant varying; do
    for actuator in lag gain; do
      dir="$out/law$law-$scenario-$actuator"
      mkdir -p "$dir"
      rm -f "$dir/gains.json"
      "$asmc" tune --law "$law" --scenario "$scenario" --actuator "$actuator" \
        --tune-seeds 1-3 --validation-seeds 101-110 --iterations 60 --certify-budget 200 \
        --report "$dir" --out "$dir/gains.json" --quiet "$@" > /dev/null
    done
  done
done
python3 - "$out" > "$out/table.md" <<'PY'
import json, os, sys
out = sys.argv[1]
def f(x, d=2):
    return "—" if x is None else f"{x:.{d}f}"
def effort(a):
    return None if a["effort_b"] is None else a["effort_b"] + a["effort_w"]
def cert(records):
    bad = [r for r in records if r["result"]["result"] != "certified"]
    if not bad:
        return "certified"
    ce = bad[0]["result"]["counterexample"]
    return f"not certified ({ce['violated']})"
print("| law | scenario | actuator | status | J tuning seeds: paper → result | J held-out: paper → result | RMSE (mm) held-out: paper → result | ‖b‖+‖w‖ held-out: paper → result | held-out constraints (result) | paper's gains under the attack |")
print("|---|---|---|---|---|---|---|---|---|---|")
for law in ["9", "21"]:
    for scenario in ["constant", "varying"]:
        for actuator in ["lag", "gain"]:
            r = json.load(open(os.path.join(out, f"law{law}-{scenario}-{actuator}", "report.json")))
            t, v = r["tuning"], r["validation"]
            held = "kept" if v["result"]["feasible"] else "; ".join(v["result"]["violations"])
            print(f"| ({law}) | {scenario} | {actuator} | {r['status'].replace('_', ' ')} "
                  f"| {f(t['paper']['objective'])} → {f(t['result']['objective'])} "
                  f"| {f(v['paper']['objective'])} → {f(v['result']['objective'])} "
                  f"| {f(v['paper']['rmse_mm'])} → {f(v['result']['rmse_mm'])} "
                  f"| {f(effort(v['paper']), 3)} → {f(effort(v['result']), 3)} "
                  f"| {held} | {cert(r['paper_certification'])} |")
PY
cat "$out/table.md"
