//! Verification from Python: Theorem 1 (laws (9), (19)) and Theorem 2 (law (21)) checked on
//! random cases, on a given case (a report's `case` replays), and the falsifier
//! ([`asmc_verify::falsify`]) minimising one claim's margin from a base case. Cases and reports
//! cross as JSON (plain data); the dimension of a case is 1 to 3.

use crate::value_error;
use asmc_core::{BarrierLawParams, LeakageLawParams};
use asmc_verify::case::{verify_law19, verify_law21, verify_law9, Case, CaseSpace, Report};
use asmc_verify::check::CheckConfig;
use asmc_verify::falsify::{minimize, perturbation_point, perturbation_search, SearchConfig};
use asmc_verify::strategy::{
    barrier_gains, cases, leakage_gains, BarrierGainSpace, LeakageGainSpace,
};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use pyo3::prelude::*;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// The check settings: claims every 20 ms over each case's horizon (as the Rust tests).
fn check_config<const N: usize>() -> CheckConfig<f64, N> {
    CheckConfig::new(20.0, 0.02)
}

/// A report as JSON with its verdict: `holds` and the `failed` claims next to it.
fn report_json<const N: usize, G: Serialize>(r: &Report<N, G>) -> PyResult<serde_json::Value> {
    let mut v = serde_json::to_value(r).map_err(value_error)?;
    let obj = v.as_object_mut().expect("a report serializes as an object");
    obj.insert("holds".into(), r.holds().into());
    obj.insert("failed".into(), r.trajectory.failed().into());
    Ok(v)
}

/// A deterministic runner: the same seed draws the same cases.
fn runner(seed: u64) -> TestRunner {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &bytes),
    )
}

fn draw<V>(s: &impl Strategy<Value = V>, r: &mut TestRunner) -> PyResult<V> {
    Ok(s.new_tree(r).map_err(value_error)?.current())
}

/// One law's cases, verification and falsification at dimension `N`.
trait Law<const N: usize> {
    type Gains: Serialize + DeserializeOwned + Clone + std::fmt::Debug;
    fn random(space: &CaseSpace, r: &mut TestRunner) -> PyResult<Case<N, Self::Gains>>;
    fn verify(c: &Case<N, Self::Gains>) -> PyResult<Report<N, Self::Gains>>;
}

struct Law9;
struct Law19;
struct Law21;

impl<const N: usize> Law<N> for Law9 {
    type Gains = LeakageLawParams<f64, N>;
    fn random(space: &CaseSpace, r: &mut TestRunner) -> PyResult<Case<N, Self::Gains>> {
        draw(
            &cases::<N, _>(space, leakage_gains::<N>(&LeakageGainSpace::informative())),
            r,
        )
    }
    fn verify(c: &Case<N, Self::Gains>) -> PyResult<Report<N, Self::Gains>> {
        verify_law9(c, &check_config()).map_err(value_error)
    }
}

impl<const N: usize> Law<N> for Law19 {
    type Gains = LeakageLawParams<f64, N>;
    fn random(space: &CaseSpace, r: &mut TestRunner) -> PyResult<Case<N, Self::Gains>> {
        <Law9 as Law<N>>::random(space, r)
    }
    fn verify(c: &Case<N, Self::Gains>) -> PyResult<Report<N, Self::Gains>> {
        verify_law19(c, &check_config()).map_err(value_error)
    }
}

impl<const N: usize> Law<N> for Law21 {
    type Gains = BarrierLawParams<f64, N>;
    fn random(space: &CaseSpace, r: &mut TestRunner) -> PyResult<Case<N, Self::Gains>> {
        draw(
            &cases::<N, _>(space, barrier_gains::<N>(&BarrierGainSpace::moderate())),
            r,
        )
    }
    fn verify(c: &Case<N, Self::Gains>) -> PyResult<Report<N, Self::Gains>> {
        verify_law21(c, &check_config()).map_err(value_error)
    }
}

fn random_n<const N: usize, L: Law<N>>(count: usize, seed: u64, t_end: f64) -> PyResult<String> {
    let mut space = CaseSpace::standard();
    space.t_end = t_end;
    space.validate().map_err(value_error)?;
    let mut r = runner(seed);
    let mut out = Vec::new();
    for _ in 0..count {
        let c = L::random(&space, &mut r)?;
        out.push(report_json(&L::verify(&c)?)?);
    }
    serde_json::to_string(&out).map_err(value_error)
}

fn case_n<const N: usize, L: Law<N>>(case: &str) -> PyResult<String> {
    let c: Case<N, L::Gains> =
        serde_json::from_str(case).map_err(|e| value_error(format!("case: {e}")))?;
    serde_json::to_string(&report_json(&L::verify(&c)?)?).map_err(value_error)
}

fn falsify_n<const N: usize, L: Law<N>>(
    case: &str,
    claim: &str,
    budget: usize,
    seed: u64,
    max_fraction: f64,
) -> PyResult<String> {
    let base: Case<N, L::Gains> =
        serde_json::from_str(case).map_err(|e| value_error(format!("case: {e}")))?;
    if !(max_fraction > 0.0 && max_fraction < 1.0) {
        return Err(value_error(format!(
            "invalid max_fraction = {max_fraction}: in (0, 1)"
        )));
    }
    if budget == 0 {
        return Err(value_error("invalid budget = 0: at least 1 run"));
    }
    // The claim must exist: check it on the base case first.
    let first = L::verify(&base)?;
    if first.trajectory.claim(claim).is_none() {
        return Err(value_error(format!(
            "unknown claim `{claim}` for law {}",
            first.law
        )));
    }
    let mut error = None;
    let res = minimize(
        &perturbation_point(&base, max_fraction),
        |z| match L::verify(&perturbation_search(&base, z, max_fraction)) {
            Ok(r) => r
                .trajectory
                .claim(claim)
                .map_or(f64::INFINITY, |c| c.worst_margin),
            Err(e) => {
                error.get_or_insert(e);
                f64::INFINITY
            }
        },
        &SearchConfig::new(budget, seed),
    );
    if let Some(e) = error {
        return Err(e);
    }
    let found = perturbation_search(&base, &res.best_z, max_fraction);
    let report = report_json(&L::verify(&found)?)?;
    let out = serde_json::json!({
        "search": res,
        "claim": claim,
        "counterexample": res.best_value < 0.0,
        "case": found,
        "report": report,
    });
    serde_json::to_string(&out).map_err(value_error)
}

macro_rules! by_law_and_dim {
    ($law:expr, $dim:expr, $f:ident, $($arg:expr),*) => {
        match ($law, $dim) {
            ("9", 1) => $f::<1, Law9>($($arg),*),
            ("9", 2) => $f::<2, Law9>($($arg),*),
            ("9", 3) => $f::<3, Law9>($($arg),*),
            ("19", 1) => $f::<1, Law19>($($arg),*),
            ("19", 2) => $f::<2, Law19>($($arg),*),
            ("19", 3) => $f::<3, Law19>($($arg),*),
            ("21", 1) => $f::<1, Law21>($($arg),*),
            ("21", 2) => $f::<2, Law21>($($arg),*),
            ("21", 3) => $f::<3, Law21>($($arg),*),
            ("9" | "19" | "21", d) => Err(value_error(format!(
                "invalid dim = {d}: 1 to 3 (a case's state dimension)"
            ))),
            (other, _) => Err(value_error(format!(
                "unknown law `{other}`: expected one of 9, 19, 21"
            ))),
        }
    };
}

/// `count` random cases (seeded) of law `law` at dimension `dim`, each verified: reports as
/// JSON.
#[pyfunction]
pub fn verify_random(
    py: Python<'_>,
    law: &str,
    dim: usize,
    count: usize,
    seed: u64,
    t_end: f64,
) -> PyResult<String> {
    py.detach(|| by_law_and_dim!(law, dim, random_n, count, seed, t_end))
}

/// Verifies one case (JSON, as a report's `case`): its report as JSON.
#[pyfunction]
pub fn verify_case(py: Python<'_>, law: &str, dim: usize, case: &str) -> PyResult<String> {
    py.detach(|| by_law_and_dim!(law, dim, case_n, case))
}

/// Minimises `claim`'s margin over the initial state and perturbation of `case` (JSON) with
/// `budget` runs: the search, the case found and its report, as JSON.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn falsify(
    py: Python<'_>,
    law: &str,
    dim: usize,
    case: &str,
    claim: &str,
    budget: usize,
    seed: u64,
    max_fraction: f64,
) -> PyResult<String> {
    py.detach(|| by_law_and_dim!(law, dim, falsify_n, case, claim, budget, seed, max_fraction))
}
