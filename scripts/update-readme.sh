#!/usr/bin/env bash
# Regenerates the README's results tables from the table1 program's output, between the markers
# <!-- NAME:begin --> and <!-- NAME:end -->, so the README never holds a hand-typed number:
#   table1         the paper's model (no velocity limits)
#   table1-limits  the same with the drive limited to 0.3 m/s and 0.6 rad/s
# With --check (CI) the README is left alone and the script fails, showing the difference, when
# a table differs from what the program prints now (the wall time under each table is ignored).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=write
case "${1:-}" in
  "") ;;
  --check) mode=check ;;
  *) echo "usage: $0 [--check]" >&2; exit 2 ;;
esac
cargo build --release --quiet --example table1
replace() {
  python3 - "$mode" "$1" "$2" <<'PY'
import re, sys
mode, name, out = sys.argv[1], sys.argv[2], sys.argv[3]
p = "README.md"
s = open(p).read()
begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
if begin not in s or end not in s:
    sys.exit(f"README.md lacks the {name} markers")
head, rest = s.split(begin, 1)
old, tail = rest.split(end, 1)
new = "\n" + out.strip() + "\n"
if mode == "write":
    open(p, "w").write(head + begin + new + end + tail)
    sys.exit(0)
wall = lambda t: re.sub(r"wall time [0-9.]+ s", "wall time (ignored) s", t)
if wall(old) != wall(new):
    import difflib
    sys.stdout.writelines(difflib.unified_diff(
        wall(old).splitlines(True), wall(new).splitlines(True),
        f"README.md ({name})", f"table1 output ({name})"))
    sys.exit(f"README.md's {name} table differs from the program's output: run scripts/update-readme.sh")
PY
}
replace table1 "$(./target/release/examples/table1 --seeds 5 --jobs 2)"
replace table1-limits "$(./target/release/examples/table1 --seeds 5 --jobs 2 --limits 0.3,0.6)"
if [ "$mode" = write ]; then
  echo "README.md results tables regenerated"
else
  echo "README.md results tables equal the program's output"
fi
