//! One full 120 s formation run of law (9) at 30 Hz (3601 samples, RMSE metrics included): the
//! paper's `lag` actuator in both scenarios, and the side-by-side comparison's run
//! (`scripts/scipy-compare/`: constant leader, `gain` actuator) at the default 4 RK4 steps per
//! hold, at 1 (`--steps-per-hold 1`) and on the plant's exact flow (`--integrator exact`), the
//! last also keeping only the metrics' samples, as `asmc run` does without `--csv`/`--plots`.

use asmc_examples::designs::{run_design, run_design_recording};
use asmc_examples::run::{HoldIntegrator, Recording};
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
    for (name, steps, integrator) in [
        (
            "formation_120s_law9_gain_4_steps_per_hold",
            None,
            HoldIntegrator::Rk4,
        ),
        (
            "formation_120s_law9_gain_1_step_per_hold",
            Some(1),
            HoldIntegrator::Rk4,
        ),
        (
            "formation_120s_law9_gain_exact_flow",
            None,
            HoldIntegrator::Exact,
        ),
    ] {
        let mut spec = RunSpec::paper(Scenario::Constant, ActuatorMode::Gain, 1);
        spec.steps_per_hold = steps;
        spec.integrator = integrator;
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

/// The exact-flow run as `asmc run` makes it: no trace, the metrics window's samples only.
fn bench_metrics_only(c: &mut Criterion) {
    let gains = GainOverrides::default();
    let mut spec = RunSpec::paper(Scenario::Constant, ActuatorMode::Gain, 1);
    spec.integrator = HoldIntegrator::Exact;
    c.bench_function("formation_120s_law9_gain_exact_flow_metrics_only", |b| {
        b.iter(|| {
            run_design_recording::<f64>(
                black_box(&Design::Law9 { mu: 1.0 }),
                &gains,
                black_box(&spec),
                Recording::Metrics,
            )
            .unwrap()
            .metrics
        })
    });
}

criterion_group!(benches, bench, bench_metrics_only);
criterion_main!(benches);
