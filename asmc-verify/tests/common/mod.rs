//! Shared helpers for the property tests.
#![allow(dead_code)]

use asmc_verify::check::CheckConfig;
use proptest::test_runner::{Config, FileFailurePersistence};

/// `PROPTEST_CASES` if set, else `default`.
pub fn case_count(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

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
pub fn check_config() -> CheckConfig<2> {
    CheckConfig::new(20.0, 0.02)
}
