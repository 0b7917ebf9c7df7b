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

/// A lower bound on the smallest wall margin of law (9)'s runs (measured 0.0717 in every run
/// of the tests below: the initial transient sets it).
const WALL_MARGIN: f64 = 0.07;

/// The golden Table 1 run (`tests/golden/table1.json`) of law (9) at `mu`, `scenario`, `seed`:
/// RMSE (mm) and MAPE (%), and the standard deviation of both over the row's five seeds.
fn golden(scenario: Scenario, mu: f64, seed: u64) -> ([f64; 2], [f64; 2]) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/table1.json");
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let design = format!("(9) mu={mu}");
    let name = format!("{scenario:?}").to_lowercase();
    let row = rows
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["design"] == design.as_str() && r["scenario"] == name.as_str())
        .unwrap();
    let runs = row["runs"].as_array().unwrap();
    let of = |k: &str| -> Vec<f64> { runs.iter().map(|r| r[k].as_f64().unwrap()).collect() };
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    let run = runs
        .iter()
        .find(|r| r["seed"].as_u64() == Some(seed))
        .unwrap();
    let (rmse, mape) = (of("rmse_mm"), of("mape_pct"));
    (
        [
            run["rmse_mm"].as_f64().unwrap(),
            run["mape_pct"].as_f64().unwrap(),
        ],
        [sd(&rmse), sd(&mape)],
    )
}

fn check_law9(scenario: Scenario, mu: f64) {
    for seed in [1, 2, 3] {
        let r = run::<f64>(scenario, mu, seed);
        // `held()` (no loss) implies the box was kept at every sample: the run stops on an exit.
        assert!(
            r.held(),
            "{scenario:?} mu={mu} seed={seed}: {}",
            r.stop_detail
        );
        assert_eq!(r.trace.len(), 3601, "one sample per 1/30 s over 120 s");
        // The smallest margin to a wall: "the constraint is kept with margin".
        let margin = r
            .trace
            .iter()
            .flat_map(|s| (0..2).map(move |k| (s.x[k] - LOWER[k]).min(UPPER[k] - s.x[k])))
            .fold(f64::INFINITY, f64::min);
        println!("{scenario:?} mu={mu} seed={seed}: wall margin {margin:.4}");
        assert!(
            margin > WALL_MARGIN,
            "{scenario:?} mu={mu}: wall margin {margin}"
        );
        let m = r.metrics.unwrap();
        // The README's Table 1 row, per seed: within the row's spread over its five seeds.
        let (want, spread) = golden(scenario, mu, seed);
        assert!(
            (m.rmse_mm - want[0]).abs() <= spread[0],
            "{scenario:?} mu={mu} seed={seed}: RMSE {} mm, Table 1 {} ± {}",
            m.rmse_mm,
            want[0],
            spread[0]
        );
        assert!(
            (m.mape_pct - want[1]).abs() <= spread[1],
            "{scenario:?} mu={mu} seed={seed}: MAPE {} %, Table 1 {} ± {}",
            m.mape_pct,
            want[1],
            spread[1]
        );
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
    // at ~6e-8 relative; over 3600 samples of a contracting loop the two runs agree on the
    // trajectory to 0.12 mm in position and 0.035 mm in steady-state RMSE (measured), asserted
    // within about 3x: 0.3 mm and 0.1 mm.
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
            (ma.rmse_mm - mb.rmse_mm).abs() < 0.1,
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
            worst < 3e-4,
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
