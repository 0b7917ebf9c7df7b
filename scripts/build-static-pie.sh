#!/usr/bin/env bash
# Builds the `asmc` binary as a static-pie executable and prints its path:
#   scripts/build-static-pie.sh            # -> target/static-pie/release/asmc
# `-C target-feature=+crt-static` on the final link only (`cargo rustc ... --`): build scripts
# and proc macros, which RUSTFLAGS would also reach without an explicit --target and which
# cannot be static, are untouched. Its own target directory, so that the ordinary build is not
# relinked back and forth. No dynamic loader and no shared libraries to map at start-up; still
# position-independent, so the image's address is still randomised. Fails unless the result
# requests no program interpreter (static) and is a position-independent (DYN) image.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${CARGO_TARGET_DIR:-target}/static-pie"
CARGO_TARGET_DIR="$dir" cargo rustc --release --quiet -p asmc-examples --bin asmc \
  -- -C target-feature=+crt-static
exe="$dir/release/asmc"
if readelf -lW "$exe" | grep -q 'INTERP' || ! readelf -hW "$exe" | grep -q 'DYN'; then
  echo "$exe is not a static-pie executable" >&2
  exit 1
fi
echo "$exe"
