//! The sampling pre-flight on the paper's experiment: law (9) with the paper's gains at 30 Hz
//! from the formation's initial state, in both scenarios, with the bounds the repository
//! derives for the formation (`asmc-verify/tests/formation.rs`: `alpha_bar = max |b_i| / z_i`
//! over the leader's phases, `beta_hi = mean + |amplitude|` of `beta(t)`) and the `gain`
//! actuator (actual velocity `beta(t) u`, no lag: the pre-flight does not model a lag).
//!
//! The finding: with these bounds the paper's gains at 30 Hz pass in the constant scenario
//! (`alpha_bar = 0.4`), but in the varying scenario (`alpha_bar = 1.0`, the leader's largest
//! motion, reached only after its step at 39 s) the pre-flight **refuses** the rate at step 2:
//! from the worst-side point two holds of the largest perturbation toward the wall leave
//! channel 1 within 0.006 of its wall, and a third can cross it. The first hold, the one the
//! pre-flight guarantees, passes; the refusal is the pre-flight's worst-case hint, not an exit
//! of the paper's runs (which stay inside the box: Table 1).
use asmc_constraints::LogisticBox;
use asmc_core::controller::{PreflightConfig, PreflightError};
use asmc_core::{leakage_law, LeakageLawParams, Plant};
use asmc_plants::formation::{ActuatorMode, FormationPlant, Scenario};

/// `(alpha_bar, beta_hi)` of Assumption 1 for the formation, as `asmc-verify` derives them.
fn bounds(plant: &FormationPlant<f64>, sc: Scenario) -> (f64, f64) {
    let b_max: f64 = sc
        .leader::<f64>()
        .phases()
        .iter()
        .map(|ph| ph.1.abs())
        .fold(0.0, f64::max);
    let beta = plant.params().actuator.beta;
    (
        b_max / plant.params().camera.z_i,
        beta.mean + beta.amplitude.abs(),
    )
}

#[test]
fn the_papers_gains_at_30_hz() {
    for scenario in [Scenario::Constant, Scenario::Varying] {
        let plant = FormationPlant::<f64>::paper(scenario, ActuatorMode::Gain);
        let boxed = LogisticBox::new(plant.box_lower(), plant.box_upper()).unwrap();
        let law = leakage_law(plant.model(), boxed, &LeakageLawParams::paper()).unwrap();
        let x0 = plant.output(0.0, &plant.initial_state()).unwrap();
        let (alpha_bar, beta_hi) = bounds(&plant, scenario);
        let cfg = PreflightConfig::new(30.0, alpha_bar, beta_hi).unwrap();
        let report = law.preflight(0.0, &x0, &cfg);
        println!("{scenario:?}: alpha_bar {alpha_bar}, beta_hi {beta_hi}: {report:?}");
        assert_eq!(beta_hi, 1.0);
        match scenario {
            Scenario::Constant => {
                assert_eq!(alpha_bar, 0.4);
                let report = report.unwrap();
                assert!(report.worst_wall_ratio < 0.5, "{report:?}");
                assert_eq!(report.warning, None, "{report:?}");
            }
            Scenario::Varying => {
                assert_eq!(alpha_bar, 1.0);
                match report {
                    Err(PreflightError::LeavesBox {
                        step: 2,
                        channel: 1,
                        move_bound,
                        distance,
                        ..
                    }) => assert!(move_bound > distance),
                    other => panic!("expected a refusal at step 2, got {other:?}"),
                }
                // The guaranteed first hold (and the second) pass.
                let two = cfg.with_steps(2).unwrap();
                assert!(law.preflight(0.0, &x0, &two).is_ok());
            }
        }
    }
}
