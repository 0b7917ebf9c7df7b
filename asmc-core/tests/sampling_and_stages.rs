//! What a sampled loop and an integrator stage may and may not do: rates that would break a
//! forward-Euler state update are refused, trial stages take no discrete transitions, trial
//! points outside the domain shorten the step, and a time-varying map's motion is fed forward.

mod common;
use asmc_constraints::{FunnelMap, IdentityMap, LogisticBox};
use asmc_core::sim::{
    integrate, run_sampled, IntegrateError, Integrator, SampledConfig, StepStats,
};
use asmc_core::{
    leakage_law, obeid_law, ConstraintMap, Controller, ControllerParams, FeedbackController,
    FnModel, LeakageGain, LeakageLawParams, ObeidParams, PerfectSensor, PlainSurface, Saturation,
    ZeroReference,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

fn identity_model() -> impl asmc_core::Model<f64, 2> + Copy {
    FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |_x: &Vector2<f64>| 0.0,
        0.5,
    )
    .unwrap()
}

#[test]
fn leakage_rate_too_fast_for_the_sample_period_is_refused() {
    // rho eta = 12.5 1/s at the paper's gains: 30 Hz is fine, 12 Hz would flip Kbar's sign.
    let bx = LogisticBox::new(Vector2::new(-1.0, -1.0), Vector2::new(1.0, 1.0)).unwrap();
    let law = leakage_law(identity_model(), bx, &LeakageLawParams::paper()).unwrap();
    assert!(law.check_step(1.0 / 30.0).is_ok());
    let e = law.check_step(1.0 / 12.0).unwrap_err();
    assert_eq!(e.name, "fs");
    assert!(e.allowed.contains("rho * eta = 12.5"), "{e}");
    let plant = common::TestPlant {
        amp: 0.1,
        beta_min: 0.5,
    };
    let x0 = (Vector2::new(0.1, 0.1), Vector2::zeros());
    let err = run_sampled(
        &plant,
        &law,
        &mut PerfectSensor,
        &mut (),
        x0,
        &SampledConfig::new(5.0, 12.0).unwrap(),
    )
    .unwrap_err();
    assert_eq!(err.name, "fs");
    // At exactly the boundary, one Euler step maps Kbar to eta dt h||sigma|| ||f|| >= 0 only by
    // luck: the rule is strict.
    assert!(law.check_step(1.0 / 12.5).is_err());
}

#[test]
fn stages_take_no_discrete_transitions() {
    // [12]: a state in the reaching phase with |s_a| <= eps_a/2 switches at an evaluation, but
    // not at an integrator stage.
    let law = obeid_law(
        identity_model(),
        IdentityMap,
        &ObeidParams::<f64, 2>::paper(),
    )
    .unwrap();
    let x = Vector2::new(0.01, 0.001);
    let st = law.initial_state(0.0, &Vector2::new(0.3, 0.3)).unwrap();
    let at_point = law.evaluate(1.0, &x, &st).unwrap();
    let at_stage = law.evaluate_stage(1.0, &x, &st).unwrap();
    assert_eq!(at_point.state.gain.switched_count(), 2);
    assert_eq!(at_stage.state, st, "a stage must not change the state");
    assert_ne!(at_point.u, at_stage.u);
}

#[test]
fn trial_points_outside_the_domain_shorten_the_step() {
    // y' = -y from 1 with a first trial step of 10: the first stage lands at y = -1, outside
    // the "domain" y > 0 of this right-hand side. Dopri5 must reject and shorten, not stop.
    let m = Integrator::Dopri5 {
        rtol: 1e-9,
        atol: 1e-12,
        max_step: 10.0,
    };
    let mut h = 10.0;
    let mut stats = StepStats::default();
    let y = integrate::<f64, f64, &str, _, _>(
        &m,
        0.0,
        3.0,
        1.0,
        &mut h,
        &mut stats,
        |_t, y| {
            if *y > 0.0 {
                Ok(-y)
            } else {
                Err("left the domain")
            }
        },
        |_t, _y| Ok(false),
    )
    .unwrap();
    assert!((y - (-3.0f64).exp()).abs() < 1e-8, "{y}");
    assert!(stats.rejected >= 1, "{stats:?}");
    assert_eq!(stats.forced, 0);
    // An accepted point outside the domain is still an error.
    let mut h = 0.0;
    let r = integrate::<f64, f64, &str, _, _>(
        &m,
        0.0,
        1.0,
        -1.0,
        &mut h,
        &mut stats,
        |_t, y| if *y > 0.0 { Ok(-y) } else { Err("left") },
        |_t, _| Ok(false),
    );
    assert_eq!(r, Err(IntegrateError::Callback("left")));
}

proptest! {
    #[test]
    fn a_time_varying_map_moves_zeta_only_as_v_says(
        x in prop::array::uniform2(-0.3f64..0.3),
        t in 0.0f64..8.0,
    ) {
        // Funnel rho(t) = 0.6 e^{-0.3 t} + 0.4 around the unit box; plant xdot = beta_lo u with
        // alpha = 0, so with the feedforward of dx/dt|zeta the law's v is exactly zeta_dot.
        let map = FunnelMap::symmetric(1.0, 0.4, 0.3).unwrap();
        let law = Controller::new(
            identity_model(),
            map,
            PlainSurface,
            ZeroReference,
            LeakageGain::new(0.1, 1.0, 0.2).unwrap(),
            Saturation::new(0.1).unwrap(),
            ControllerParams::new().with_gamma(Matrix2::identity() * 0.7),
        )
        .unwrap();
        let x = Vector2::from(x);
        let st = law.initial_state(t, &x).unwrap();
        let ev = law.evaluate(t, &x, &st).unwrap();
        let xdot = ev.u * 0.5;
        let dt = 1e-6;
        let z0 = map.to_unconstrained(&x, t).unwrap();
        let z1 = map.to_unconstrained(&(x + xdot * dt), t + dt).unwrap();
        let zeta_dot = (z1 - z0) / dt;
        prop_assert!((zeta_dot - ev.signals.v).amax() < 1e-4 * (1.0 + ev.signals.v.amax()), "zeta_dot {} v {}", zeta_dot, ev.signals.v);
    }
}
