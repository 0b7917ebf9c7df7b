#!/usr/bin/env bash
# Mutation testing of one scope (README, Testing): not in CI (minutes to tens of minutes).
#
#   scripts/mutants.sh SCOPE [cargo-mutants options, e.g. --shard 0/2 or --re REGEX]
#
# SCOPE is one of: signals, gains, laws, monitor-stop, locate, logistic, funnel, issue15. The mutants are made
# in a copy of HEAD (target/mutants-tree, its own target dir), so the work tree is never
# mutated; the copy builds its test profile at opt-level 1 (a mutant rebuilds in ~10-25 s
# instead of ~80 s at opt-level 2, and the tests still run in seconds) and the central
# properties at ASMC_CASES=8. Only the scope's test targets are built and run. Results go to
# target/mutants-SCOPE/mutants.out (caught.txt, missed.txt, unviable.txt, timeout.txt).
set -euo pipefail
root=$(git rev-parse --show-toplevel)
scope=${1:?usage: scripts/mutants.sh SCOPE [cargo-mutants options]}
shift
case $scope in
signals)
    pkg=asmc-core files='asmc-core/src/signals.rs'
    tests='signals parts smoke comparison' ;;
issue15)
    # The parts added for the lab's PLASMC (not run yet: see the README's Testing section).
    pkg=asmc-core files='asmc-core/src/gain/per_channel.rs asmc-core/src/controller/cascade.rs asmc-core/src/known_drift.rs'
    tests='per_channel cascade known_drift constraint_policy no_alloc' ;;
gains)
    pkg=asmc-core files='asmc-core/src/gain/*.rs'
    tests='parts composition serde_validation barrier comparison preflight gains' ;;
laws)
    pkg=asmc-core files='asmc-core/src/laws/*.rs'
    tests='parts composition comparison smoke barrier rejections refused_input preflight sim serde_validation laws' ;;
monitor-stop)
    pkg=asmc-core files='asmc-core/src/sim/monitor.rs asmc-core/src/sim/stop.rs'
    tests='sim sim_events sim_limits simulator sim_stops' ;;
locate)
    pkg=asmc-core files='asmc-core/src/sim/locate.rs'
    tests='sim sim_events sim_limits simulator' ;;
logistic | funnel)
    pkg=asmc-constraints files="asmc-constraints/src/$scope.rs"
    tests='logistic funnel hostile serde_validation' ;;
*)
    echo "unknown scope $scope" >&2
    exit 2 ;;
esac
tree=$root/target/mutants-tree
rm -rf "$tree"
mkdir -p "$tree"
git -C "$root" archive HEAD | tar -x -C "$tree"
# Test profile at opt-level 1 in the copy only.
sed -i '/^\[profile.test\]/,/^\[/ s/^opt-level = 2$/opt-level = 1/' "$tree/Cargo.toml"
args=()
for f in $files; do args+=(--file "$f"); done
for t in $tests; do args+=(-C "--test=$t"); done
cd "$tree"
CARGO_TARGET_DIR=$root/target/mutants-target ASMC_CASES=8 PROPTEST_RNG_SEED=20261212 \
    cargo mutants --in-place --timeout 60 -p "$pkg" "${args[@]}" \
    -o "$root/target/mutants-$scope" "$@"
