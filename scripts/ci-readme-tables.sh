#!/usr/bin/env bash
# CI: the README's generated results tables must equal what the table1 program prints now.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== README tables (scripts/update-readme.sh --check)"
bash scripts/update-readme.sh --check
