//! Verified closed-loop cases per second: one case = a 20 s continuous-time run of law (9) on a
//! random plant with every Theorem 1 claim, invariance and the horizon checked at 10 Hz
//! (Dopri5 at two tolerances, `max_step = 0.1`).
//!
//! Before timing, the bench checks the accuracy of its own cases once, outside the timed loop:
//! each tolerance's claims against a `rtol = 1e-11` (`atol = 1e-13`) reference run of the same
//! 16 cases, printed as the largest error of a claim's worst margin relative to the
//! inequality's scale (`|margin - reference| / max(|lhs|, |rhs|)` of the reference, as
//! `campaign compare` measures it), and asserted: no claim's verdict differs from the
//! reference's, and the relative error stays below a bound that a tenfold loss of accuracy
//! would cross (`5e-3` at `1e-5`, `6e-5` at `1e-7`; measured: `4.7e-4` and `5.6e-6`).
use asmc_core::sim::Integrator;
use asmc_verify::check::{CheckConfig, TrajectoryReport};
use asmc_verify::{case::*, strategy::*};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

fn config(rtol: f64, atol: f64) -> CheckConfig<f64, 2> {
    CheckConfig::<f64, 2>::new(20.0, 0.1).with_integrator(Integrator::Dopri5 {
        rtol,
        atol,
        max_step: 0.1,
    })
}

/// The largest relative error of a claim's worst margin against the reference, the claim and
/// case where it is, and the number of claims whose verdict differs.
fn accuracy(reference: &[TrajectoryReport], got: &[TrajectoryReport]) -> (f64, String, usize) {
    let (mut rel, mut worst, mut differ) = (0.0f64, String::new(), 0);
    for (i, (r, g)) in reference.iter().zip(got).enumerate() {
        assert_eq!(r.claims.len(), g.claims.len(), "case {i}: the same claims");
        for (a, b) in r.claims.iter().zip(&g.claims) {
            differ += (a.holds() != b.holds()) as usize;
            if a.evaluations() == 0 || b.evaluations() == 0 {
                continue;
            }
            let scale = a
                .worst_lhs
                .abs()
                .max(a.worst_rhs.abs())
                .max(f64::MIN_POSITIVE);
            let d = (a.worst_margin - b.worst_margin).abs() / scale;
            // A NaN error (a margin that is NaN on one side) counts as the worst.
            if d > rel || d.is_nan() {
                rel = d;
                worst = format!("{} of case {i}", a.name);
            }
        }
    }
    (rel, worst, differ)
}

fn bench(c: &mut Criterion) {
    let strat = cases::<2, _>(
        &CaseSpace::standard(),
        leakage_gains::<2>(&LeakageGainSpace::informative()),
    );
    let mut runner = TestRunner::deterministic();
    let cases: Vec<_> = (0..16)
        .map(|_| strat.new_tree(&mut runner).unwrap().current())
        .collect();
    let run = |cfg: &CheckConfig<f64, 2>| -> Vec<TrajectoryReport> {
        cases
            .iter()
            .map(|case| verify_law9(case, cfg).unwrap().trajectory)
            .collect()
    };
    let reference = run(&config(1e-11, 1e-13));
    let settings = [
        ("law9_theorem1_20s_x16_rtol1e-5", 1e-5, 1e-7, 5e-3),
        ("law9_theorem1_20s_x16_rtol1e-7", 1e-7, 1e-9, 6e-5),
    ];
    for (name, rtol, atol, bound) in settings {
        let (rel, worst, differ) = accuracy(&reference, &run(&config(rtol, atol)));
        println!(
            "{name}: against rtol 1e-11, max |margin - reference| / max(|lhs|, |rhs|) = {rel:.2e} ({worst}), claims whose verdict differs: {differ}"
        );
        assert_eq!(differ, 0, "{name}: verdicts differ from the reference");
        assert!(
            rel < bound,
            "{name}: relative error {rel:e}, not below {bound:e}"
        );
    }
    let mut g = c.benchmark_group("verify");
    g.throughput(Throughput::Elements(cases.len() as u64));
    for (name, rtol, atol, _) in settings {
        let cfg = config(rtol, atol);
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut ok = 0;
                for case in &cases {
                    let r = verify_law9(case, &cfg).unwrap();
                    ok += r.trajectory.claim("invariance").unwrap().holds() as usize;
                }
                ok
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
