//! Law (9) on the formation plant, both scenarios, default actuator: the constraint holds for
//! the whole run and the steady-state error is of the paper's order; f32 tracks f64.

use asmc_examples::designs::run_design;
use asmc_examples::{Design, GainOverrides, RunResult, RunSpec};
use asmc_plants::formation::{ActuatorMode, Scenario};

fn run<T: asmc_core::Real>(scenario: Scenario, mu: f64, seed: u64) -> RunResult {
    run_design::<T>(
        &Design::Law9 { mu },
        &GainOverrides::default(),
        &RunSpec::paper(scenario, ActuatorMode::Lag, seed),
    )
    .unwrap()
}

/// The paper's box on `x = pi - pi_d`.
const LOWER: [f64; 2] = [-0.38, -0.47];
const UPPER: [f64; 2] = [0.40, 0.11];

fn check_law9(scenario: Scenario, mu: f64) {
    for seed in [1, 2, 3] {
        let r = run::<f64>(scenario, mu, seed);
        assert!(
            r.held(),
            "{scenario:?} mu={mu} seed={seed}: {}",
            r.stop_detail
        );
        assert!(!r.constraint_violated);
        assert_eq!(r.trace.len(), 3601, "one sample per 1/30 s over 120 s");
        // Constraint kept at every sample, with the smallest margin to a wall reported.
        let margin = r
            .trace
            .iter()
            .flat_map(|s| (0..2).map(move |k| (s.x[k] - LOWER[k]).min(UPPER[k] - s.x[k])))
            .fold(f64::INFINITY, f64::min);
        assert!(margin > 0.0, "{scenario:?} mu={mu}: wall margin {margin}");
        let m = r.metrics.unwrap();
        // Tens of millimetres at most (paper: 13-17 mm on robots).
        assert!(
            m.rmse_mm < 30.0,
            "{scenario:?} mu={mu} seed={seed}: RMSE {} mm",
            m.rmse_mm
        );
        assert!(m.mape_pct < 2.0, "MAPE {}", m.mape_pct);
        assert_eq!(m.samples, 601);
    }
}

#[test]
fn law9_constant_mu1() {
    check_law9(Scenario::Constant, 1.0);
}

#[test]
fn law9_constant_mu075() {
    check_law9(Scenario::Constant, 0.75);
}

#[test]
fn law9_varying_mu1() {
    check_law9(Scenario::Varying, 1.0);
}

#[test]
fn law9_varying_mu075() {
    check_law9(Scenario::Varying, 0.75);
}

#[test]
fn f32_run_stays_within_tolerance_of_f64() {
    // Tolerance: the image-plane error is tracked to ~1e-3 (noise std 8e-4) and f32 rounds
    // at ~6e-8 relative; over 3600 samples of a contracting loop the two runs must agree on
    // the trajectory to 0.5 mm in position and 0.2 mm in steady-state RMSE.
    for (scenario, mu) in [(Scenario::Constant, 1.0), (Scenario::Varying, 0.75)] {
        let a = run::<f64>(scenario, mu, 7);
        let b = run::<f32>(scenario, mu, 7);
        assert!(b.held(), "{}", b.stop_detail);
        assert_eq!(
            b.trace.len(),
            a.trace.len(),
            "f32 must not drop the final sample"
        );
        let (ma, mb) = (a.metrics.unwrap(), b.metrics.unwrap());
        assert!(
            (ma.rmse_mm - mb.rmse_mm).abs() < 0.2,
            "{scenario:?}: f64 {} mm vs f32 {} mm",
            ma.rmse_mm,
            mb.rmse_mm
        );
        let worst = a
            .trace
            .iter()
            .zip(&b.trace)
            .map(|(p, q)| {
                ((p.r_err[0] - q.r_err[0]).powi(2) + (p.r_err[1] - q.r_err[1]).powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        println!(
            "{scenario:?}: RMSE f64 {:.4} mm, f32 {:.4} mm; worst trajectory gap {worst:e} m",
            ma.rmse_mm, mb.rmse_mm
        );
        assert!(
            worst < 5e-4,
            "{scenario:?}: f32 departs from f64 by {worst} m"
        );
    }
}

#[test]
fn same_seed_same_run_bit_for_bit() {
    let a = run::<f64>(Scenario::Varying, 1.0, 11);
    let b = std::thread::spawn(|| run::<f64>(Scenario::Varying, 1.0, 11))
        .join()
        .unwrap();
    assert_eq!(a.trace, b.trace);
    let c = run::<f64>(Scenario::Varying, 1.0, 12);
    assert_ne!(
        a.trace, c.trace,
        "a different seed must give different noise"
    );
}
