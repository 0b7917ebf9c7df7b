#!/usr/bin/env bash
# Regenerates the README's results tables from the table1 program's output, between the markers
# <!-- NAME:begin --> and <!-- NAME:end -->, so the README never holds a hand-typed number:
#   table1         the paper's model (no velocity limits)
#   table1-limits  the same with the drive limited to 0.3 m/s and 0.6 rad/s
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --example table1
replace() {
  python3 - "$1" "$2" <<'PY'
import sys
name, out = sys.argv[1], sys.argv[2]
p = "README.md"
s = open(p).read()
begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
if begin not in s or end not in s:
    sys.exit(f"README.md lacks the {name} markers")
head, rest = s.split(begin, 1)
_, tail = rest.split(end, 1)
open(p, "w").write(head + begin + "\n" + out.strip() + "\n" + end + tail)
PY
}
replace table1 "$(./target/release/examples/table1 --seeds 5 --jobs 2)"
replace table1-limits "$(./target/release/examples/table1 --seeds 5 --jobs 2 --limits 0.3,0.6)"
echo "README.md results tables regenerated"
