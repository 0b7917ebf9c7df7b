#!/usr/bin/env bash
# The main job: the Table 1 reproduction (all configurations, both scenarios, 5 noise seeds)
# and one formation run of law (9) in each scenario, as the README describes.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --quiet --example table1 -- --seeds 5
for s in constant varying; do
  cargo run --release --quiet --example formation -- --law 9 --scenario "$s" --format json
done
