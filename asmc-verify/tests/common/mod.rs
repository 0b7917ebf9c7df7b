//! Shared helpers for the property tests.
#![allow(dead_code)]

use asmc_verify::check::{CheckConfig, TrajectoryReport};
use proptest::test_runner::{Config, FileFailurePersistence};

/// The number of cases of a property: `ASMC_CASES` if set (e.g. `ASMC_CASES=2000` for a long
/// local run), else `PROPTEST_CASES` if set, else `default` (what CI runs).
pub fn case_count(default: u32) -> u32 {
    ["ASMC_CASES", "PROPTEST_CASES"]
        .iter()
        .find_map(|k| std::env::var(k).ok().and_then(|v| v.parse().ok()))
        .unwrap_or(default)
}

/// The number of cases the central properties run in CI (`ASMC_CASES` overrides it).
pub const CENTRAL_CASES: u32 = 64;

/// A runner config persisting failures next to the crate (`proptest-regressions/<name>.txt`).
pub fn config(default_cases: u32, name: &'static str) -> Config {
    Config {
        cases: case_count(default_cases),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(name))),
        max_shrink_iters: 200,
        ..Config::default()
    }
}

/// The check settings used by the tests: claims every 20 ms, Dopri5 at rtol 1e-7.
pub fn check_config() -> CheckConfig<f64, 2> {
    CheckConfig::new(20.0, 0.02)
}

/// Asserts that Theorem 1's printed (17) is violated only inside the boundary layer
/// `||sigma|| < eps`. At every point outside the layer `T1.17.printed` and
/// `T1.17.outside_layer` check the same inequality with the same tolerance, so their verdicts
/// agree there: the printed claim's violations lie inside the layer exactly when the
/// outside-the-layer claim has none, and they fit in the points the latter did not evaluate
/// (the points inside the layer).
pub fn assert_violations_inside_layer(tag: &str, r: &TrajectoryReport) {
    let printed = r.claim("T1.17.printed").unwrap();
    let outside = r.claim("T1.17.outside_layer").unwrap();
    assert!(printed.outcome.is_violated(), "{tag}: {printed:?}");
    assert_eq!(
        outside.violations(),
        0,
        "{tag}: (17) is violated outside the layer: {outside:?}"
    );
    let inside = printed.evaluations().saturating_sub(outside.evaluations());
    println!(
        "{tag}: (17) printed violated at {} of the {inside} points inside the layer ({} points outside, none violated)",
        printed.violations(),
        outside.evaluations()
    );
    assert!(
        inside >= printed.violations(),
        "{tag}: {} violations, {inside} points inside the layer",
        printed.violations()
    );
}

/// A case stored as data in `tests/data/NAME.json`: drawn once from a strategy (the docs of
/// each file's user say which) and kept, so that a change of proptest's generator or of a
/// strategy cannot shift a base case silently.
pub fn stored<T: serde::de::DeserializeOwned>(name: &str) -> T {
    let path = format!("{}/tests/data/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}
