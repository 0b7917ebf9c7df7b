//! One full 120 s formation run of law (9) at 30 Hz (3601 samples, RMSE metrics included).

use asmc_examples::designs::run_design;
use asmc_examples::{Design, GainOverrides, RunSpec};
use asmc_plants::formation::{ActuatorMode, Scenario};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let gains = GainOverrides::default();
    for (name, scenario) in [
        ("formation_120s_law9_constant", Scenario::Constant),
        ("formation_120s_law9_varying", Scenario::Varying),
    ] {
        let spec = RunSpec::paper(scenario, ActuatorMode::Lag, 1);
        c.bench_function(name, |b| {
            b.iter(|| {
                run_design::<f64>(
                    black_box(&Design::Law9 { mu: 1.0 }),
                    &gains,
                    black_box(&spec),
                )
                .unwrap()
                .metrics
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
