#!/usr/bin/env bash
# CI: the README's generated results tables must equal what the table1 program prints now, and
# its Gain tuning table must equal docs/tuning/table.md (written by scripts/tune-table.sh), and
# its falsifier table must hold the rows of docs/falsify-bench/table.md (scripts/falsify-bench.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== README tables (scripts/update-readme.sh --check)"
bash scripts/update-readme.sh --check
echo "== README Gain tuning table = docs/tuning/table.md"
python3 - <<'PY'
import sys
s, t = open("README.md").read(), open("docs/tuning/table.md").read()
begin, end = "<!-- tune-table:begin -->", "<!-- tune-table:end -->"
if begin not in s or end not in s:
    sys.exit("README.md lacks the tune-table markers")
old = s.split(begin, 1)[1].split(end, 1)[0]
if old != "\n" + t:
    import difflib
    sys.stdout.writelines(difflib.unified_diff(old.lstrip("\n").splitlines(True), t.splitlines(True), "README.md (tune-table)", "docs/tuning/table.md"))
    sys.exit("README.md's Gain tuning table differs from docs/tuning/table.md: run scripts/tune-table.sh")
PY
echo "README.md Gain tuning table equals docs/tuning/table.md"
echo "== README falsifier table = docs/falsify-bench/table.md"
python3 - <<'PY'
import sys
s = open("README.md").read().splitlines()
rows = [l for l in open("docs/falsify-bench/table.md").read().splitlines() if l.startswith("| (")]
if not rows:
    sys.exit("docs/falsify-bench/table.md has no rows")
missing = [r for r in rows if r not in s]
if missing:
    sys.exit("README.md lacks these rows of docs/falsify-bench/table.md (run scripts/falsify-bench.sh and copy them):\n" + "\n".join(missing))
PY
echo "README.md falsifier table rows equal docs/falsify-bench/table.md"
