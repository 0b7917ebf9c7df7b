//! The README's claims on \[12\] and PPC \[1\] at other controller rates ("Where simulation and
//! paper agree, and where not"), pinned on the program's own output (`asmc run --law L
//! --scenario S --fs HZ [--actuator gain] --seed N --format json`, run as a user runs it), for
//! both scenarios and seeds 1 to 5 at the rates that bound each claim:
//!
//! - "on the memoryless `gain` actuator without limits \[12\] holds at 1 kHz and above, and
//!   fails at 300 Hz and below";
//! - "with the 0.15 s lag it fails within 0.2 s at every rate up to 600 Hz (the fastest the
//!   0.05 s delay line of the plant admits; faster rates are refused with a typed error)";
//! - PPC \[1\]: "On the memoryless actuator at 1 kHz it holds."

use serde_json::Value;
use std::process::{Command, Output};

const SCENARIOS: [&str; 2] = ["constant", "varying"];
const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

fn asmc(law: &str, scenario: &str, fs: u32, gain_actuator: bool, seed: u64) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_asmc"));
    cmd.args([
        "run",
        "--law",
        law,
        "--scenario",
        scenario,
        "--format",
        "json",
        "-q",
    ])
    .args(["--fs", &fs.to_string(), "--seed", &seed.to_string()]);
    if gain_actuator {
        cmd.args(["--actuator", "gain"]);
    }
    cmd.output().expect("run asmc")
}

/// How a run ended: the stop reason and when the feature was lost.
fn run(
    law: &str,
    scenario: &str,
    fs: u32,
    gain_actuator: bool,
    seed: u64,
) -> (String, Option<f64>) {
    let out = asmc(law, scenario, fs, gain_actuator, seed);
    let tag = format!("{law} {scenario} {fs} Hz gain={gain_actuator} seed {seed}");
    assert!(
        out.status.success(),
        "{tag}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let reason = v["stop_reason"].as_str().expect("stop_reason").to_string();
    (reason, v["feature_lost_at"].as_f64())
}

/// Every seed of both scenarios completes with the feature kept.
fn holds(law: &str, fs: u32, gain_actuator: bool, seeds: &[u64]) {
    for s in SCENARIOS {
        for &seed in seeds {
            let r = run(law, s, fs, gain_actuator, seed);
            assert_eq!(
                r,
                ("completed".to_string(), None),
                "{law} {s} {fs} Hz seed {seed}"
            );
        }
    }
}

/// Every seed of both scenarios loses the feature within `within` s, at \[12\]'s barrier or
/// (below 300 Hz on the memoryless actuator, where one sample's command carries the feature
/// past the wall before the barrier is seen) at the image box.
fn bf12_fails(fs: u32, gain_actuator: bool, within: f64, seeds: &[u64]) {
    for s in SCENARIOS {
        for &seed in seeds {
            let (reason, lost) = run("bf12", s, fs, gain_actuator, seed);
            let tag = format!("{s} {fs} Hz gain={gain_actuator} seed {seed}");
            let expected: &[&str] = if gain_actuator && fs < 300 {
                &["barrier_exceeded", "constraint_violated"]
            } else {
                &["barrier_exceeded"]
            };
            assert!(expected.contains(&reason.as_str()), "{tag}: {reason}");
            let t = lost.unwrap_or_else(|| panic!("{tag}: no loss time"));
            assert!(t <= within, "{tag}: lost at {t} s");
        }
    }
}

#[test]
fn bf12_on_the_memoryless_actuator_holds_at_1_khz_and_fails_at_300_hz() {
    holds("bf12", 1000, true, &SEEDS);
    holds("bf12", 2000, true, &SEEDS[..1]);
    // At 300 Hz and below the barrier is crossed in the first samples.
    bf12_fails(300, true, 0.2, &SEEDS);
    bf12_fails(100, true, 0.2, &SEEDS[..1]);
}

#[test]
fn bf12_with_the_lag_fails_within_0_2_s_at_every_rate_up_to_600_hz() {
    bf12_fails(600, false, 0.2, &SEEDS);
    for fs in [30, 100, 300] {
        bf12_fails(fs, false, 0.2, &SEEDS[..1]);
    }
    // Faster than the delay line admits: refused, naming the rate and the rule
    // (`floor(0.05 fs) + 2 > 32`, i.e. from 620 Hz).
    let out = asmc("bf12", "constant", 650, false, 1);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("`fs` = 650") && err.contains("< 620 Hz"),
        "{err}"
    );
}

#[test]
fn ppc_on_the_memoryless_actuator_at_1_khz_keeps_its_funnel() {
    holds("ppc1", 1000, true, &SEEDS);
}
