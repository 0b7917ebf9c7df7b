//! How the verdicts depend on the integrator: every claim's worst margin under a candidate
//! integrator against a tight reference (Dopri5, rtol 1e-11, atol 1e-13), over random cases of
//! laws (9) and (21) drawn as the tests and the bench draw them, with the wall time per case.
//!
//! `cargo run --release -p asmc-verify --example integrator_accuracy [cases] [record_dt]`
use asmc_core::sim::Integrator;
use asmc_verify::check::{CheckConfig, TrajectoryReport};
use asmc_verify::{case::*, strategy::*};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;
use std::time::Instant;

fn draw<S: Strategy>(s: &S, n: usize) -> Vec<S::Value> {
    let mut runner = TestRunner::deterministic();
    (0..n)
        .map(|_| s.new_tree(&mut runner).unwrap().current())
        .collect()
}

fn compare(name: &str, reference: &[TrajectoryReport], got: &[TrajectoryReport], secs: f64) {
    let mut worst: f64 = 0.0;
    let mut worst_claim = String::new();
    let mut verdicts = 0;
    let mut steps = 0usize;
    for (r, g) in reference.iter().zip(got) {
        steps += g.steps;
        for (a, b) in r.claims.iter().zip(&g.claims) {
            if a.holds() != b.holds() {
                verdicts += 1;
            }
            if a.evaluations() == 0 && b.evaluations() == 0 {
                continue;
            }
            let d = if a.worst_margin.is_finite() && b.worst_margin.is_finite() {
                (a.worst_margin - b.worst_margin).abs()
            } else if a.worst_margin == b.worst_margin {
                0.0
            } else {
                f64::INFINITY
            };
            if d > worst {
                worst = d;
                worst_claim = a.name.clone();
            }
        }
    }
    println!(
        "{name:<28} max |margin - reference| = {worst:.2e} ({worst_claim}), verdicts differing: {verdicts}, mean steps {:.0}, {:.3} ms/case",
        steps as f64 / got.len() as f64,
        1e3 * secs / got.len() as f64
    );
}

/// Claim margins under candidate integrators against a tight reference (see the file's
/// documentation).
#[derive(clap::Parser)]
#[command(version)]
struct Args {
    /// Random cases per law.
    #[arg(default_value_t = 64)]
    cases: usize,
    /// Record period of the checks, seconds.
    #[arg(default_value_t = 0.1)]
    record_dt: f64,
}

fn main() {
    let Args {
        cases: n,
        record_dt,
    } = <Args as clap::Parser>::parse();
    let c9 = draw(
        &cases::<2, _>(
            &CaseSpace::standard(),
            leakage_gains::<2>(&LeakageGainSpace::informative()),
        ),
        n,
    );
    let c21 = draw(
        &cases::<2, _>(
            &CaseSpace::standard(),
            barrier_gains::<2>(&BarrierGainSpace::moderate()),
        ),
        n,
    );
    let base = CheckConfig::<f64, 2>::new(20.0, record_dt);
    let tight = base.with_integrator(Integrator::Dopri5 {
        rtol: 1e-11,
        atol: 1e-13,
        max_step: record_dt,
    });
    let candidates: Vec<(String, Integrator<f64>)> = vec![
        (
            "dopri5 1e-5/1e-7".into(),
            Integrator::Dopri5 {
                rtol: 1e-5,
                atol: 1e-7,
                max_step: record_dt,
            },
        ),
        (
            "dopri5 1e-7/1e-9".into(),
            Integrator::Dopri5 {
                rtol: 1e-7,
                atol: 1e-9,
                max_step: record_dt,
            },
        ),
        ("rk4 h=0.02".into(), Integrator::Rk4 { max_step: 0.02 }),
        ("rk4 h=0.01".into(), Integrator::Rk4 { max_step: 0.01 }),
        ("rk4 h=0.005".into(), Integrator::Rk4 { max_step: 0.005 }),
        ("rk4 h=0.0025".into(), Integrator::Rk4 { max_step: 0.0025 }),
    ];
    println!("{n} cases per law, 20 s, claims every {record_dt} s");
    for (law, run) in [("law (9)", 9), ("law (21)", 21)] {
        let go = |cfg: &CheckConfig<f64, 2>| -> (Vec<TrajectoryReport>, f64) {
            let t0 = Instant::now();
            let r = if run == 9 {
                c9.iter()
                    .map(|c| verify_law9(c, cfg).unwrap().trajectory)
                    .collect()
            } else {
                c21.iter()
                    .map(|c| verify_law21(c, cfg).unwrap().trajectory)
                    .collect()
            };
            (r, t0.elapsed().as_secs_f64())
        };
        println!("{law}:");
        let (reference, secs) = go(&tight);
        compare("reference dopri5 1e-11", &reference, &reference, secs);
        for (name, i) in &candidates {
            let (got, secs) = go(&base.with_integrator(*i));
            compare(name, &reference, &got, secs);
        }
    }
}
