//! The formation under law (9) through the core simulator: the plant, model and sensor fit the
//! framework, in f64 and in f32.

use asmc_constraints::LogisticBox;
use asmc_core::sim::{run_sampled, Sample, SampledConfig, Stop};
use asmc_core::{leakage_law, LeakageLawParams, Plant, Real};
use asmc_plants::{
    ActuatorMode, FormationPlant, FormationState, GaussianSensor, Scenario, CONTROL_RATE_HZ,
};

struct Summary {
    stop: Stop,
    samples: usize,
    /// Max |r_ij - r_d| over the last 20 s (m).
    tail_error: f64,
    /// Max |x| over the last 20 s.
    tail_x: f64,
    x_at_10s: [f64; 2],
}

fn run<T: Real>(scenario: Scenario, mode: ActuatorMode, t_end: f64, seed: u64) -> Summary {
    let c = asmc_core::real::c::<T>;
    let plant = FormationPlant::<T>::paper(scenario, mode);
    let map = LogisticBox::new(plant.box_lower(), plant.box_upper()).unwrap();
    let ctrl = leakage_law(plant.model(), map, &LeakageLawParams::<T, 2>::paper()).unwrap();
    let mut sensor = GaussianSensor::<T, 2>::paper(seed);
    let mut tail_error: f64 = 0.0;
    let mut tail_x: f64 = 0.0;
    let mut x_at_10s = [f64::NAN; 2];
    let mut obs = |s: &Sample<'_, T, 2, FormationState<T>, _>| {
        let t = asmc_core::real::to_f64(s.t);
        if (t - 10.0).abs() < 1e-4 {
            x_at_10s = [
                asmc_core::real::to_f64(s.x[0]),
                asmc_core::real::to_f64(s.x[1]),
            ];
        }
        if t >= t_end - 20.0 {
            let e = plant.formation_error(s.plant);
            tail_error = tail_error.max(asmc_core::real::to_f64(e.norm()));
            tail_x = tail_x.max(asmc_core::real::to_f64(s.x.amax()));
        }
    };
    let cfg = SampledConfig::new(c(t_end), c(CONTROL_RATE_HZ)).unwrap();
    assert!(!plant.memoryless_input() || mode == ActuatorMode::Gain);
    let out = run_sampled(
        &plant,
        &ctrl,
        &mut sensor,
        &mut obs,
        plant.initial_state(),
        &cfg,
    )
    .unwrap();
    Summary {
        stop: out.stop,
        samples: out.samples,
        tail_error,
        tail_x,
        x_at_10s,
    }
}

#[test]
fn law9_holds_the_formation_in_f64_for_every_scenario_and_actuator() {
    for scenario in [Scenario::Constant, Scenario::Varying] {
        for mode in [ActuatorMode::Lag, ActuatorMode::Gain, ActuatorMode::LagBeta] {
            let s = run::<f64>(scenario, mode, 120.0, 1);
            eprintln!(
                "{scenario:?}/{mode:?}: {} after {} samples, tail |r_ij - r_d| <= {:.4} m, |x| <= {:.4}",
                s.stop, s.samples, s.tail_error, s.tail_x
            );
            assert_eq!(s.stop, Stop::Completed, "{scenario:?}/{mode:?}: {}", s.stop);
            assert_eq!(s.samples, 3601);
            if mode == ActuatorMode::Lag {
                // Unit-gain lag: the formation is held to about a centimetre (measured 8.4 mm
                // constant, 11.4 mm varying; asserted within about 2x of that).
                assert!(s.tail_error < 0.025, "{scenario:?}: {}", s.tail_error);
            }
        }
    }
}

#[test]
fn f32_smoke_run_tracks_f64() {
    let a = run::<f32>(Scenario::Varying, ActuatorMode::LagBeta, 60.0, 3);
    let b = run::<f64>(Scenario::Varying, ActuatorMode::LagBeta, 60.0, 3);
    eprintln!(
        "f32: {} tail {:.4}; f64: {} tail {:.4}",
        a.stop, a.tail_error, b.stop, b.tail_error
    );
    assert_eq!(a.stop, Stop::Completed, "{}", a.stop);
    // The simulator counts samples in f64, so f32 round-off in `k/30` keeps the last one.
    assert_eq!(a.samples, 1801);
    for k in 0..2 {
        assert!(
            (a.x_at_10s[k] - b.x_at_10s[k]).abs() < 1e-3,
            "{:?} vs {:?}",
            a.x_at_10s,
            b.x_at_10s
        );
    }
}
