//! The sampling pre-flight on the paper's experiment: law (9) with the paper's gains at 30 Hz
//! passes from the formation's initial state, in both scenarios.
use asmc_constraints::LogisticBox;
use asmc_core::controller::PreflightConfig;
use asmc_core::{leakage_law, LeakageLawParams, Plant};
use asmc_plants::formation::{ActuatorMode, FormationPlant, Scenario};

#[test]
fn the_papers_gains_at_30_hz_pass() {
    for scenario in [Scenario::Constant, Scenario::Varying] {
        let plant = FormationPlant::<f64>::paper(scenario, ActuatorMode::Lag);
        let boxed = LogisticBox::new(plant.box_lower(), plant.box_upper()).unwrap();
        let law = leakage_law(plant.model(), boxed, &LeakageLawParams::paper()).unwrap();
        let x0 = plant.output(0.0, &plant.initial_state()).unwrap();
        // Bounds of the order of the leader's motion seen in the image (alpha_bar) and of the
        // actuator's gain (beta_hi); the default 3 samples.
        let cfg = PreflightConfig::new(30.0, 0.1, 1.5).unwrap();
        let report = law.preflight(0.0, &x0, &cfg).unwrap();
        assert!(report.worst_wall_ratio < 0.5, "{report:?}");
        assert_eq!(report.warning, None, "{report:?}");
    }
}
