//! `RunSpec::integrator = Exact` (`--integrator exact`): a whole 120 s run on the formation
//! plant's closed-form flow agrees with a 256-steps-per-hold RK4 run to 1e-9 mm in the RMSE
//! (constant leader; 1e-8 mm, the reference's own round-off, with the leader's step); the RK4 default is not written to a report; the lag modes and a step
//! count with the exact flow are refused, naming the setting.

use asmc_examples::designs::run_design;
use asmc_examples::run::HoldIntegrator;
use asmc_examples::{Design, GainOverrides, RunSpec};
use asmc_plants::formation::{ActuatorMode, Scenario};

fn spec(scenario: Scenario, actuator: ActuatorMode) -> RunSpec {
    RunSpec::paper(scenario, actuator, 1)
}

fn run(spec: &RunSpec) -> Result<asmc_examples::RunResult, asmc_core::ParamError> {
    run_design::<f64>(&Design::Law9 { mu: 1.0 }, &GainOverrides::default(), spec)
}

#[test]
fn a_whole_run_on_the_exact_flow_is_a_fine_rk4_run() {
    // The RK4 reference's own round-off: its RMSE moves by about 1e-8 mm from 256 to 1,024
    // steps per hold (constant: 48.71554109646 to 48.71554108414; varying: 121.10842030895
    // to 121.10842028596), so the varying run is held to that and the constant one, the
    // side-by-side comparison's run, to 1e-9 mm.
    for (scenario, tol) in [(Scenario::Constant, 1e-9), (Scenario::Varying, 1e-8)] {
        let mut exact = spec(scenario, ActuatorMode::Gain);
        exact.integrator = HoldIntegrator::Exact;
        let mut fine = spec(scenario, ActuatorMode::Gain);
        fine.steps_per_hold = Some(256);
        let (e, f) = (run(&exact).unwrap(), run(&fine).unwrap());
        let (em, fm) = (e.metrics.unwrap(), f.metrics.unwrap());
        assert_eq!(em.samples, fm.samples);
        assert!(
            (em.rmse_mm - fm.rmse_mm).abs() <= tol,
            "{scenario:?}: {} mm against {} mm",
            em.rmse_mm,
            fm.rmse_mm
        );
        // And sample by sample, the follower's pose (m, rad), to round-off of the fine run.
        let worst = e
            .trace
            .iter()
            .zip(&f.trace)
            .flat_map(|(a, b)| (0..3).map(move |i| (a.follower[i] - b.follower[i]).abs()))
            .fold(0.0, f64::max);
        assert!(worst <= 1e-9, "{scenario:?}: {worst:e}");
    }
}

#[test]
fn the_method_is_reported_only_when_it_is_not_rk4() {
    let mut s = spec(Scenario::Constant, ActuatorMode::Gain);
    let json = serde_json::to_value(s).unwrap();
    assert!(json.get("integrator").is_none(), "{json}");
    s.integrator = HoldIntegrator::Exact;
    let json = serde_json::to_value(s).unwrap();
    assert_eq!(json["integrator"], "exact");
    let back: RunSpec = serde_json::from_value(json).unwrap();
    assert_eq!(back, s);
}

#[test]
fn the_lag_modes_and_a_step_count_are_refused() {
    for mode in [ActuatorMode::Lag, ActuatorMode::LagBeta] {
        let mut s = spec(Scenario::Constant, mode);
        s.integrator = HoldIntegrator::Exact;
        let e = run(&s).expect_err("refused");
        assert_eq!(
            (e.name.as_str(), e.value.as_str()),
            ("integrator", "ExactFlow")
        );
        assert!(e.allowed.contains("gain"), "{e}");
    }
    let mut s = spec(Scenario::Constant, ActuatorMode::Gain);
    s.integrator = HoldIntegrator::Exact;
    s.steps_per_hold = Some(2);
    assert_eq!(s.validate().unwrap_err().name, "steps_per_hold");
}

/// `asmc run --integrator exact`: the report is the library run's (same keys, the same RMSE as
/// `RunSpec::integrator = Exact`) and names its method (`integrator`, `steps_per_hold`); the
/// lag actuator and `--steps-per-hold` with it exit 2, naming the setting.
#[test]
fn the_run_command_takes_the_integrator_option() {
    use std::process::Command;
    let asmc = |extra: &[&str]| {
        let mut args = vec!["run", "--law", "9", "--scenario", "constant", "--seed", "1"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--t-end", "30", "--format", "json"]);
        Command::new(env!("CARGO_BIN_EXE_asmc"))
            .args(&args)
            .output()
            .unwrap()
    };
    let exact = asmc(&["--actuator", "gain", "--integrator", "exact"]);
    assert!(exact.status.success(), "{exact:?}");
    let rk4 = asmc(&["--actuator", "gain", "--integrator", "rk4"]);
    let default = asmc(&["--actuator", "gain"]);
    assert_eq!(rk4.stdout, default.stdout);
    let (e, d): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&exact.stdout).unwrap(),
        serde_json::from_slice(&default.stdout).unwrap(),
    );
    let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&e), keys(&d));
    // The report names its method: the exact flow, or RK4 with its steps per hold.
    assert_eq!(
        (&e["integrator"], &e["steps_per_hold"]),
        (&"exact".into(), &serde_json::Value::Null)
    );
    assert_eq!(
        (&d["integrator"], &d["steps_per_hold"]),
        (&"rk4".into(), &4.into())
    );
    let two = asmc(&["--actuator", "gain", "--steps-per-hold", "2"]);
    let two: serde_json::Value = serde_json::from_slice(&two.stdout).unwrap();
    assert_eq!(
        (&two["integrator"], &two["steps_per_hold"]),
        (&"rk4".into(), &2.into())
    );
    let mut s = spec(Scenario::Constant, ActuatorMode::Gain);
    s.t_end = 30.0;
    s.integrator = HoldIntegrator::Exact;
    let lib = run(&s).unwrap().metrics.unwrap().rmse_mm;
    assert_eq!(e["rmse_mm"].as_f64().unwrap(), lib);
    for (extra, named) in [
        (&["--integrator", "exact"][..], "`integrator` = ExactFlow"),
        (
            &[
                "--actuator",
                "gain",
                "--integrator",
                "exact",
                "--steps-per-hold",
                "2",
            ][..],
            "`steps_per_hold` = 2",
        ),
    ] {
        let out = asmc(extra);
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(named), "{extra:?}: {err}");
    }
}
