#!/usr/bin/env bash
# Regenerates the README's results table from the table1 program's output (between the
# markers <!-- table1:begin --> and <!-- table1:end -->), so the README never holds a hand-typed
# number.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(cargo run --release --quiet --example table1 -- --seeds 5 --jobs 2)
python3 - "$out" <<'PY'
import re, sys
out = sys.argv[1]
p = "README.md"
s = open(p).read()
begin, end = "<!-- table1:begin -->", "<!-- table1:end -->"
if begin not in s or end not in s:
    sys.exit("README.md lacks the table1 markers")
head, rest = s.split(begin, 1)
_, tail = rest.split(end, 1)
open(p, "w").write(head + begin + "\n" + out.strip() + "\n" + end + tail)
PY
echo "README.md results table regenerated"
