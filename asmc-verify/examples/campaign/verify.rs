//! The verification campaign: random admissible cases drawn as the tests draw them, each run
//! with its theorem's certificate checked, one result line per case, and the summary.

use asmc_core::sim::Integrator;
use asmc_verify::check::{CheckConfig, TrajectoryReport, Verdict};
use asmc_verify::{case::*, strategy::*, ClaimOutcome};
use proptest::prelude::Rng;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRng, TestRunner};
use serde::{Deserialize, Serialize};

/// Everything a verification campaign's results depend on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerifySettings {
    /// `"9"` (Theorem 1, `tests/theorem1.rs`'s space) or `"21"` (Theorem 2, `tests/theorem2.rs`'s).
    pub law: String,
    /// Cases.
    pub cases: usize,
    /// The proptest RNG seed (`PROPTEST_RNG_SEED`) the cases are drawn with.
    pub seed: u64,
    /// Dopri5's relative tolerance.
    pub rtol: f64,
    /// Dopri5's absolute tolerance.
    pub atol: f64,
    /// Spacing of the checked points (s).
    pub record_dt: f64,
    /// Dopri5's largest step (s).
    pub max_step: f64,
    /// Whether the checked points are interpolated inside Dopri5's steps
    /// (`CheckConfig::dense_output`) rather than ending a step.
    pub dense_output: bool,
}

/// One claim of one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClaimLine {
    /// Identifier.
    pub name: String,
    /// `held`, `violated` or `not_evaluated`.
    pub outcome: String,
    /// Whether it is established ([`asmc_verify::ClaimReport::holds`]).
    pub holds: bool,
    /// Points evaluated.
    pub evaluations: usize,
    /// Points violated.
    pub violations: usize,
    /// The worst `rhs - lhs` (absent when not evaluated).
    pub worst_margin: Option<f64>,
    /// `lhs` there.
    pub worst_lhs: Option<f64>,
    /// `rhs` there.
    pub worst_rhs: Option<f64>,
}

/// One case's result line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseLine {
    /// The case's index in the draw.
    pub index: usize,
    /// `held`, `failed` or `inconclusive` ([`Verdict`]).
    pub verdict: String,
    /// The claims not established.
    pub failed: Vec<String>,
    /// How the run stopped.
    pub stop: String,
    /// Points checked.
    pub points: usize,
    /// Accepted integrator steps.
    pub steps: usize,
    /// Every claim.
    pub claims: Vec<ClaimLine>,
}

/// The cases `0..=last` of a proptest runner seeded with `seed`, drawn as `TestRunner::run`
/// draws them: the cases of a test that runs `strategy` with `PROPTEST_RNG_SEED=seed` (and no
/// persisted regression to replay), in its order.
fn draw<S: Strategy>(strategy: &S, seed: u64, last: usize) -> Vec<S::Value> {
    let config = Config {
        rng_seed: RngSeed::Fixed(seed),
        rng_algorithm: RngAlgorithm::ChaCha,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    (0..=last)
        .map(|_| {
            // As `TestRunner::run` does before each case: reseed from the runner's own stream
            // (a ChaCha seed of 32 `u8` draws). `tests/campaign.rs` checks the equality.
            let seed: [u8; 32] = std::array::from_fn(|_| runner.rng().next_u32() as u8);
            *runner.rng() = TestRng::from_seed(RngAlgorithm::ChaCha, &seed);
            strategy.new_tree(&mut runner).expect("a case").current()
        })
        .collect()
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn case_line(index: usize, t: &TrajectoryReport) -> CaseLine {
    let (verdict, failed) = match t.verdict() {
        Verdict::Held => ("held", vec![]),
        Verdict::Failed { claims } => ("failed", claims),
        Verdict::Inconclusive { failed, .. } => ("inconclusive", failed),
    };
    CaseLine {
        index,
        verdict: verdict.into(),
        failed,
        stop: t.stop.clone(),
        points: t.points,
        steps: t.steps,
        claims: t
            .claims
            .iter()
            .map(|c| ClaimLine {
                name: c.name.clone(),
                outcome: match c.outcome {
                    ClaimOutcome::Held { .. } => "held",
                    ClaimOutcome::Violated { .. } => "violated",
                    ClaimOutcome::NotEvaluated => "not_evaluated",
                }
                .into(),
                holds: c.holds(),
                evaluations: c.evaluations(),
                violations: c.violations(),
                worst_margin: finite(c.worst_margin).filter(|_| c.evaluations() > 0),
                worst_lhs: finite(c.worst_lhs).filter(|_| c.evaluations() > 0),
                worst_rhs: finite(c.worst_rhs).filter(|_| c.evaluations() > 0),
            })
            .collect(),
    }
}

/// Runs the cases `items` of the campaign and returns their result lines as JSON, in order.
pub fn run(s: &VerifySettings, items: &[usize], threads: usize) -> Result<Vec<String>, String> {
    if !matches!(s.law.as_str(), "9" | "21") {
        return Err(format!("--law {}: must be 9 or 21", s.law));
    }
    let Some(&last) = items.iter().max() else {
        return Ok(vec![]);
    };
    let base = CheckConfig::<f64, 2>::new(20.0, s.record_dt)
        .with_integrator(Integrator::Dopri5 {
            rtol: s.rtol,
            atol: s.atol,
            max_step: s.max_step,
        })
        .with_dense_output(s.dense_output);
    let space = CaseSpace::standard();
    let lines = match s.law.as_str() {
        "9" => {
            let cases = draw(
                &cases::<2, _>(&space, leakage_gains::<2>(&LeakageGainSpace::informative())),
                s.seed,
                last,
            );
            super::lines::parallel(items, threads, |i| {
                verify_law9(&cases[i], &base).map(|r| case_line(i, &r.trajectory))
            })
        }
        "21" => {
            let cases = draw(
                &cases::<2, _>(&space, barrier_gains::<2>(&BarrierGainSpace::moderate())),
                s.seed,
                last,
            );
            super::lines::parallel(items, threads, |i| {
                verify_law21(&cases[i], &base).map(|r| case_line(i, &r.trajectory))
            })
        }
        other => return Err(format!("--law {other}: must be 9 or 21")),
    };
    lines
        .into_iter()
        .map(|r| {
            r.map(|l| serde_json::to_string(&l).expect("a case line serializes"))
                .map_err(|e| e.to_string())
        })
        .collect()
}

/// One claim over the campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClaimSummary {
    /// Identifier.
    pub name: String,
    /// Cases on which it is established.
    pub established: usize,
    /// Cases on which it was violated.
    pub violated: usize,
    /// Cases on which it was never evaluated.
    pub not_evaluated: usize,
    /// The smallest worst margin over the cases.
    pub worst_margin: Option<f64>,
    /// The case of that margin.
    pub worst_case: Option<usize>,
}

/// The campaign's last line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerifySummary {
    /// The settings.
    pub settings: VerifySettings,
    /// Cases held, failed, inconclusive.
    pub held: usize,
    /// Failed cases.
    pub failed: usize,
    /// Inconclusive cases.
    pub inconclusive: usize,
    /// Every claim, in the reports' order.
    pub claims: Vec<ClaimSummary>,
}

/// The summary of the result lines (parsed from their text, so that a merge and the unsharded
/// run agree to the bit).
pub fn summary(s: &VerifySettings, lines: &[String]) -> Result<String, String> {
    let mut out = VerifySummary {
        settings: s.clone(),
        held: 0,
        failed: 0,
        inconclusive: 0,
        claims: vec![],
    };
    for (k, text) in lines.iter().enumerate() {
        let l: CaseLine = serde_json::from_str(text).map_err(|e| format!("line {k}: {e}"))?;
        match l.verdict.as_str() {
            "held" => out.held += 1,
            "failed" => out.failed += 1,
            _ => out.inconclusive += 1,
        }
        for c in &l.claims {
            let i = match out.claims.iter().position(|x| x.name == c.name) {
                Some(i) => i,
                None => {
                    out.claims.push(ClaimSummary {
                        name: c.name.clone(),
                        established: 0,
                        violated: 0,
                        not_evaluated: 0,
                        worst_margin: None,
                        worst_case: None,
                    });
                    out.claims.len() - 1
                }
            };
            let x = &mut out.claims[i];
            x.established += c.holds as usize;
            x.violated += (c.outcome == "violated") as usize;
            x.not_evaluated += (c.outcome == "not_evaluated") as usize;
            if let Some(m) = c.worst_margin {
                if x.worst_margin.is_none_or(|w| m < w) {
                    x.worst_margin = Some(m);
                    x.worst_case = Some(l.index);
                }
            }
        }
    }
    Ok(serde_json::to_string(&serde_json::json!({ "summary": out })).expect("serializes"))
}

/// How far `other`'s checked quantities are from `reference`'s (the same cases at another
/// tolerance): the largest `|margin - margin_ref| / max(|lhs_ref|, |rhs_ref|)` (the error
/// relative to the inequality's own scale), the largest absolute `|margin - margin_ref|`, and
/// the number of claims whose `holds` differ.
pub fn compare(reference: &[String], other: &[String]) -> Result<String, String> {
    if reference.len() != other.len() {
        return Err(format!(
            "{} cases against {} in the reference: not the same campaign",
            other.len(),
            reference.len()
        ));
    }
    let (mut rel, mut abs, mut differ, mut compared) = (0.0f64, 0.0f64, 0usize, 0usize);
    let mut worst = String::new();
    for (k, (a, b)) in reference.iter().zip(other).enumerate() {
        let a: CaseLine =
            serde_json::from_str(a).map_err(|e| format!("reference line {k}: {e}"))?;
        let b: CaseLine = serde_json::from_str(b).map_err(|e| format!("line {k}: {e}"))?;
        if a.index != b.index || a.claims.len() != b.claims.len() {
            return Err(format!("case {k}: not the same case or claims"));
        }
        for (x, y) in a.claims.iter().zip(&b.claims) {
            differ += (x.holds != y.holds) as usize;
            if let (Some(mx), Some(my)) = (x.worst_margin, y.worst_margin) {
                compared += 1;
                let scale = x
                    .worst_lhs
                    .unwrap_or(0.0)
                    .abs()
                    .max(x.worst_rhs.unwrap_or(0.0).abs())
                    .max(f64::MIN_POSITIVE);
                let d = (mx - my).abs();
                abs = abs.max(d);
                if d / scale > rel {
                    rel = d / scale;
                    worst = format!("{} of case {}", x.name, a.index);
                }
            }
        }
    }
    Ok(format!(
        "{compared} worst margins compared over {} cases: max |margin - reference| / max(|lhs|, |rhs|) = {rel:.2e} ({worst}), max |margin - reference| = {abs:.2e}, claims whose verdict differs: {differ}",
        reference.len()
    ))
}
