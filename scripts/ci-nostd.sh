#!/usr/bin/env bash
# CI: the no_std builds (issue 12, part 1). asmc-core and asmc-constraints without the standard
# library (with and without serde), the #![no_std] crate nostd-check that runs the law (9) and
# law (21) steps in f32, a check that nothing in its dependency tree turns std on, and its
# tests: the libm f32 step against the stored std build's (and the std build against the same),
# and the controller/state sizes the README states.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never

echo "== no_std builds"
cargo build --quiet -p asmc-core --no-default-features
cargo build --quiet -p asmc-core --no-default-features --features serde
cargo build --quiet -p asmc-constraints --no-default-features
cargo build --quiet -p asmc-constraints --no-default-features --features serde
cargo build --quiet -p nostd-check

echo "== clippy and rustdoc of the no_std configuration (its cfg'd code is not in the workspace's)"
cargo clippy --quiet -p asmc-core -p asmc-constraints -p nostd-check --no-default-features -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --quiet -p asmc-core -p asmc-constraints -p nostd-check \
    --no-default-features --no-deps

echo "== no std or alloc feature under nostd-check"
if cargo tree -p nostd-check -e normal,features | grep -E 'feature "(std|alloc)"'; then
    echo "a dependency of nostd-check turns std or alloc on"
    exit 1
fi

# Only the host target can be installed on the CI machine; a bare-metal target is used if present.
if rustup target list --installed 2>/dev/null | grep -qx x86_64-unknown-none; then
    echo "== nostd-check for x86_64-unknown-none"
    cargo build --quiet -p nostd-check --target x86_64-unknown-none
fi

echo "== nostd-check tests: libm build, then std build"
cargo test --quiet -p nostd-check
cargo test --quiet -p nostd-check --features std
