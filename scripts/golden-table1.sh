#!/usr/bin/env bash
# Regenerates the Table 1 golden files in examples/tests/golden/ from the table1 program's JSON
# output (5 noise seeds): per row and seed, the stop reason, the time the feature was lost and
# the four metrics. examples/tests/readme_claims.rs compares the program's output with them
# (each row's mean within its seeds' standard deviation) and checks the README's orderings.
#   table1.json         the paper's model (the default lag actuator, no limits)
#   table1_limits.json  the drive limited to 0.3 m/s and 0.6 rad/s
#   table1_gain.json    the memoryless actuator with the time-varying gain beta(t)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin asmc
reduce() {
  python3 -c '
import json, sys
rows = json.load(sys.stdin)
keys = ["rmse_mm", "mape_pct", "effort_b", "effort_w"]
out = [{"design": r["design"], "scenario": r["scenario"], "runs": [
    {"seed": x["spec"]["seed"], "stop_reason": x["stop_reason"], "lost_at": x["feature_lost_at"],
     **{k: (x["metrics"][k] if x["metrics"] else None) for k in keys}} for x in r["runs"]]}
    for r in rows]
print(json.dumps(out, indent=1))
'
}
run() { ./target/release/asmc table1 --seeds 5 --jobs 2 --format json "$@"; }
run | reduce > examples/tests/golden/table1.json
run --limits 0.3,0.6 | reduce > examples/tests/golden/table1_limits.json
run --actuator gain | reduce > examples/tests/golden/table1_gain.json
echo "examples/tests/golden regenerated"
