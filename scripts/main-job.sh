#!/usr/bin/env bash
# The main job: the Table 1 reproduction (all configurations, both scenarios, 5 noise seeds) with
# the paper's actuator model and with velocity limits, the figures of every configuration (seed
# 1) in out/figures, and one formation run of law (9) per scenario as JSON.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --quiet --example table1 -- --seeds 5 --plots out/figures
cargo run --release --quiet --example table1 -- --seeds 5 --limits 0.3,0.6
for s in constant varying; do
  cargo run --release --quiet --example formation -- --law 9 --scenario "$s" --format json
done
