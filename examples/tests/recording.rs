//! `Recording::Metrics` (what `asmc run` without `--csv`/`--plots` and a table's runs without
//! figures keep): the same run as `Recording::Trace`, bit for bit in every reported field,
//! with no trace; its metrics are those of the full trace's samples in the window.

use asmc_examples::designs::run_design_recording;
use asmc_examples::run::{metrics, HoldIntegrator, MetricSample, Recording};
use asmc_examples::{Design, GainOverrides, Metrics, RunResult, RunSpec};
use asmc_plants::formation::{ActuatorMode, Scenario};
use proptest::prelude::*;

fn run(design: &Design, spec: &RunSpec, recording: Recording) -> RunResult {
    run_design_recording::<f64>(design, &GainOverrides::default(), spec, recording).unwrap()
}

/// The metrics' bits (NaN-safe, and `-0.0` is not `0.0`).
fn bits(m: &Option<Metrics>) -> Option<[u64; 5]> {
    m.map(|m| {
        [
            m.rmse_mm.to_bits(),
            m.mape_pct.to_bits(),
            m.effort_b.to_bits(),
            m.effort_w.to_bits(),
            m.samples as u64,
        ]
    })
}

/// Both recordings of `spec` agree in everything but the trace; the metrics-only one has none,
/// and the metrics equal those recomputed from the whole trace.
fn check(design: &Design, spec: &RunSpec) -> Result<(), TestCaseError> {
    let full = run(design, spec, Recording::Trace);
    let lean = run(design, spec, Recording::Metrics);
    prop_assert!(lean.trace.is_empty());
    prop_assert!(!full.trace.is_empty());
    prop_assert_eq!(bits(&full.metrics), bits(&lean.metrics));
    prop_assert_eq!(
        RunResult {
            trace: Vec::new(),
            ..full.clone()
        },
        RunResult {
            metrics: full.metrics,
            ..lean
        }
    );
    if let Some(m) = full.metrics {
        let samples: Vec<MetricSample> = full
            .trace
            .iter()
            .map(|r| MetricSample {
                t: r.t,
                r_err: r.r_err,
                u: r.u,
            })
            .collect();
        let norm = {
            let p = asmc_examples::designs::formation_plant::<f64>(spec).unwrap();
            p.desired_position().norm()
        };
        let again = metrics(&samples, spec.t_end - spec.window, spec.t_end, norm);
        prop_assert_eq!(bits(&Some(m)), bits(&Some(again)));
        prop_assert!(m.samples < full.trace.len());
    }
    Ok(())
}

fn designs() -> Vec<Design> {
    Design::all()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn a_metrics_only_run_is_the_traced_run_without_its_trace(
        d in 0..designs().len(),
        varying in any::<bool>(),
        gain in any::<bool>(),
        noise in any::<bool>(),
        seed in 0u64..1000,
        samples in 40u32..600,
        window_frac in 0.05f64..0.95,
        fs in prop::sample::select(vec![20.0, 30.0, 47.0]),
    ) {
        let scenario = if varying { Scenario::Varying } else { Scenario::Constant };
        let actuator = if gain { ActuatorMode::Gain } else { ActuatorMode::Lag };
        let mut spec = RunSpec::paper(scenario, actuator, seed);
        spec.noise = noise;
        // A whole number of periods, as the paper's runs, so that the last sample is at t_end.
        spec.t_end = f64::from(samples) / fs;
        spec.fs = fs;
        spec.window = (spec.t_end * window_frac).max(1.0 / fs);
        prop_assume!(spec.validate().is_ok());
        check(&designs()[d], &spec)?;
    }
}

/// The paper's whole runs, one of which stops early (the barrier function [12] leaves its
/// barrier at 1/6 s: no metrics either way), and the side-by-side comparison's run on the exact
/// flow.
#[test]
fn whole_runs_agree_including_an_early_stop_and_the_exact_flow() {
    let mut exact = RunSpec::paper(Scenario::Constant, ActuatorMode::Gain, 1);
    exact.integrator = HoldIntegrator::Exact;
    let cases = [
        (Design::Law9 { mu: 1.0 }, exact),
        (
            Design::Law9 { mu: 1.0 },
            RunSpec::paper(Scenario::Varying, ActuatorMode::Lag, 2),
        ),
        (
            Design::Bf12 {
                policy: asmc_core::BarrierPolicy::Reject,
            },
            RunSpec::paper(Scenario::Constant, ActuatorMode::Lag, 1),
        ),
    ];
    let mut stopped_early = false;
    for (design, spec) in &cases {
        check(design, spec).unwrap();
        stopped_early |= run(design, spec, Recording::Metrics)
            .feature_lost_at
            .is_some();
    }
    assert!(stopped_early, "one case is meant to stop before t_end");
}
