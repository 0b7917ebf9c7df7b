//! Shared by the hostile-input suites of every crate (`tests/hostile*.rs`, included with
//! `#[path]`): the hostile values, the case count and the tally of outcomes.
//!
//! Every call of a suite runs under `catch_unwind` and is counted as a typed error, an `Ok`
//! whose outputs are finite, an `Ok` with a non-finite output, or a panic. The suites assert
//! the last two are zero; each prints one summary line on stderr (`cargo test -- --nocapture`
//! is not needed: the line goes to stderr of the test binary, shown with `--nocapture` or on
//! failure; CI's script runs with `--nocapture`).
#![allow(dead_code)]

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::cell::RefCell;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Cases per property: `ASMC_HOSTILE_CASES` if set (e.g. 100000 for a million-call run), else
/// `default`.
pub fn cases(default: u32) -> u32 {
    std::env::var("ASMC_HOSTILE_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A runner with `cases(default)` cases, no failure persistence (a failing case is printed,
/// shrunk, with the seed of `PROPTEST_RNG_SEED`), and panics left to our `catch_unwind`.
pub fn runner(default: u32) -> TestRunner {
    TestRunner::new(Config {
        cases: cases(default),
        failure_persistence: None,
        ..Config::default()
    })
}

/// Values that break numerical code: NaN, infinities, zeros of both signs, subnormals, the
/// largest finite values, the paper box's walls and their neighbours one ulp away.
pub const SPECIAL: &[f64] = &[
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    5e-324,
    -5e-324,
    f64::MIN_POSITIVE,
    -f64::MIN_POSITIVE,
    f64::MAX,
    f64::MIN,
    1e308,
    -1e308,
    1e-300,
    1e300,
    1.0,
    -1.0,
    0.5,
    1e-8,
    -1e-8,
    1e8,
    -0.38,
    0.40,
    -0.47,
    0.11,
    // One ulp beyond the walls (outside) and one ulp inside them.
    (-0.38f64).next_down(),
    0.40f64.next_up(),
    (-0.47f64).next_up(),
    0.11f64.next_down(),
    -0.390,
    0.41,
];

/// A hostile `f64`: a special value, a moderate one, or any bit pattern.
pub fn hostile() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        4 => prop::sample::select(SPECIAL),
        3 => -2.0..2.0f64,
        1 => any::<f64>(),
    ]
}

/// A coordinate of the paper's box `(-0.38, 0.40) x (-0.47, 0.11)` most of the time (so
/// that a law's evaluation is reached), else a hostile value.
pub fn near_box() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        3 => -0.37..0.10f64,
        1 => hostile(),
    ]
}

/// A hostile `f32`.
pub fn hostile_f32() -> impl Strategy<Value = f32> + Clone {
    hostile().prop_map(|v| v as f32)
}

/// Whether every value is finite.
pub fn all_finite<'a>(v: impl IntoIterator<Item = &'a f64>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

/// Counts of one property's calls.
#[derive(Debug, Default)]
pub struct Tally {
    /// Calls made.
    pub calls: u64,
    /// Calls that returned a typed error.
    pub errors: u64,
    /// Calls that returned `Ok` with finite outputs.
    pub ok: u64,
    /// Calls that returned `Ok` with a non-finite output or an accepted invalid value.
    pub bad_ok: u64,
    /// Calls that panicked.
    pub panics: u64,
    /// Cases skipped (work beyond the suite's span, see the property).
    pub skipped: u64,
    /// The first bad or panicking call, described.
    pub first_failure: Option<String>,
}

/// How a call ended.
pub enum Verdict {
    /// A typed error.
    Error,
    /// `Ok`, outputs finite and valid.
    Ok,
    /// `Ok`, but a non-finite output or an invalid value: the description.
    Bad(String),
}

impl Tally {
    /// Runs `call` under `catch_unwind` and counts its verdict; `what` describes the call
    /// for the failure report.
    pub fn call(&mut self, what: impl Fn() -> String, call: impl FnOnce() -> Verdict) {
        self.calls += 1;
        match catch_unwind(AssertUnwindSafe(call)) {
            Ok(Verdict::Error) => self.errors += 1,
            Ok(Verdict::Ok) => self.ok += 1,
            Ok(Verdict::Bad(why)) => {
                self.bad_ok += 1;
                self.first_failure
                    .get_or_insert_with(|| format!("{}: {why}", what()));
            }
            Err(_) => {
                self.panics += 1;
                self.first_failure
                    .get_or_insert_with(|| format!("{}: panicked", what()));
            }
        }
    }

    /// The verdict of a result: `Err` is a typed error, `Ok(v)` is checked by `valid`
    /// (`None` if valid, else why not).
    pub fn judge<T, E>(r: Result<T, E>, valid: impl FnOnce(&T) -> Option<String>) -> Verdict {
        match r {
            Err(_) => Verdict::Error,
            Ok(v) => match valid(&v) {
                None => Verdict::Ok,
                Some(why) => Verdict::Bad(why),
            },
        }
    }
}

/// Runs a property with `default` cases (scaled by `ASMC_HOSTILE_CASES`): `body` makes its
/// calls through the tally. Prints the summary line and fails on any panic or bad `Ok`.
pub fn property<S: Strategy>(
    name: &str,
    default: u32,
    strategy: S,
    body: impl Fn(&mut Tally, S::Value),
) where
    S::Value: std::fmt::Debug,
{
    let tally = RefCell::new(Tally::default());
    let mut runner = runner(default);
    let result = runner.run(&strategy, |input| {
        let mut t = tally.borrow_mut();
        let before = (t.bad_ok, t.panics);
        body(&mut t, input);
        let failed = (t.bad_ok, t.panics) != before;
        drop(t);
        prop_assert!(
            !failed,
            "bad Ok or panic: {:?}",
            tally.borrow().first_failure
        );
        Ok(())
    });
    let t = tally.into_inner();
    eprintln!(
        "hostile {name}: {} calls, {} typed errors, {} ok, {} panics, {} non-finite or invalid Ok, {} skipped",
        t.calls, t.errors, t.ok, t.panics, t.bad_ok, t.skipped
    );
    if let Err(e) = result {
        panic!("hostile {name}: {e}\nfirst failure: {:?}", t.first_failure);
    }
    assert_eq!((t.panics, t.bad_ok), (0, 0), "{:?}", t.first_failure);
}
