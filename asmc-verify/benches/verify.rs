//! Verified closed-loop cases per second: one case = a 20 s continuous-time run of law (9) on a
//! random plant with every Theorem 1 claim, invariance and the horizon checked at 10 Hz
//! (Dopri5 at two tolerances).
use asmc_core::sim::Integrator;
use asmc_verify::check::CheckConfig;
use asmc_verify::{case::*, strategy::*};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

fn bench(c: &mut Criterion) {
    let strat = cases::<2, _>(
        &CaseSpace::standard(),
        leakage_gains::<2>(&LeakageGainSpace::informative()),
    );
    let mut runner = TestRunner::deterministic();
    let cases: Vec<_> = (0..16)
        .map(|_| strat.new_tree(&mut runner).unwrap().current())
        .collect();
    let mut g = c.benchmark_group("verify");
    g.throughput(Throughput::Elements(cases.len() as u64));
    // rtol 1e-5: the fast setting (law (9)'s worst margins move by up to 5e-3 against a 1e-11
    // reference); rtol 1e-7: the tests' setting (1.5e-4), see examples/integrator_accuracy.rs.
    for (name, rtol, atol) in [
        ("law9_theorem1_20s_x16_rtol1e-5", 1e-5, 1e-7),
        ("law9_theorem1_20s_x16_rtol1e-7", 1e-7, 1e-9),
    ] {
        let cfg = CheckConfig::<f64, 2>::new(20.0, 0.1).with_integrator(Integrator::Dopri5 {
            rtol,
            atol,
            max_step: 0.1,
        });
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
