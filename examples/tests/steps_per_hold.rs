//! `RunSpec::steps_per_hold` (`--steps-per-hold`): the default is the 4 RK4 steps per hold the
//! runs always had (bit for bit, and not written to a report); a coarser or finer step keeps
//! the Table 1 metrics of the comparison run within 0.01 mm; out-of-range values are refused.

use asmc_examples::designs::run_design;
use asmc_examples::run::{check_steps_per_hold, MAX_STEPS_PER_HOLD};
use asmc_examples::{Design, GainOverrides, RunSpec};
use asmc_plants::formation::{ActuatorMode, Scenario};

fn run(steps: Option<u32>, t_end: f64) -> asmc_examples::RunResult {
    let mut spec = RunSpec::paper(Scenario::Constant, ActuatorMode::Gain, 1);
    spec.t_end = t_end;
    spec.steps_per_hold = steps;
    run_design::<f64>(&Design::Law9 { mu: 1.0 }, &GainOverrides::default(), &spec).unwrap()
}

#[test]
fn the_default_is_four_steps_per_hold_and_is_not_reported() {
    let (default, four) = (run(None, 30.0), run(Some(4), 30.0));
    assert_eq!(default.trace, four.trace);
    assert_eq!(default.metrics, four.metrics);
    let json = serde_json::to_value(default.spec).unwrap();
    assert!(json.get("steps_per_hold").is_none(), "{json}");
    let json = serde_json::to_value(four.spec).unwrap();
    assert_eq!(json["steps_per_hold"], 4);
    let back: RunSpec = serde_json::from_value(json).unwrap();
    assert_eq!(back, four.spec);
}

#[test]
fn one_step_per_hold_is_within_a_hundredth_of_a_millimetre_of_a_fine_step() {
    let fine = run(Some(64), 120.0).metrics.unwrap();
    for n in [1, 2] {
        let coarse = run(Some(n), 120.0).metrics.unwrap();
        assert!(
            (coarse.rmse_mm - fine.rmse_mm).abs() <= 0.01,
            "{n} steps: {} mm against {} mm",
            coarse.rmse_mm,
            fine.rmse_mm
        );
        assert_eq!(coarse.samples, fine.samples);
    }
}

#[test]
fn steps_per_hold_out_of_range_are_refused() {
    for n in [0, MAX_STEPS_PER_HOLD + 1] {
        let e = check_steps_per_hold(n).unwrap_err();
        assert_eq!(e.name, "steps_per_hold");
        let mut spec = RunSpec::paper(Scenario::Constant, ActuatorMode::Gain, 1);
        spec.steps_per_hold = Some(n);
        assert_eq!(spec.validate().unwrap_err().name, "steps_per_hold");
    }
    assert_eq!(
        check_steps_per_hold(MAX_STEPS_PER_HOLD).unwrap(),
        MAX_STEPS_PER_HOLD
    );
}
