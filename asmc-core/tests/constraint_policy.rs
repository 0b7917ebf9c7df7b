//! The constraint policy (issue 15, item 6): stop at the wall (the default, unchanged) or
//! clamp and continue, reported in the evaluation's signals and in the run's outcome.

mod common;
use asmc_constraints::{ChannelFunnel, ConstraintMap, IdentityMap};
use asmc_core::sim::{run_sampled, Recorder, SampledConfig, Stop};
use asmc_core::{
    leakage_law, ConstraintPolicy, ControlError, ControllerParams, FeedbackController,
    LeakageLawParams, PerfectSensor,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

fn funnel() -> ChannelFunnel<f64, 2> {
    ChannelFunnel::log_barrier(
        Vector2::new(1.0, 0.5),
        Vector2::new(0.2, 0.1),
        Vector2::new(1.0, 0.5),
    )
    .unwrap()
}

/// The structural parameters of `law9(fast_params)` with the clamp policy.
fn clamping(margin: f64) -> ControllerParams<f64, 2> {
    ControllerParams::new()
        .with_gamma(common::fast_params().gamma)
        .with_constraint_policy(ConstraintPolicy::Clamp { margin })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(common::case_count(256)))]

    /// Outside the funnel: Stop returns the map's error; Clamp evaluates at the clamped point
    /// (the same command as a measurement there), says so, and the clamped point is inside.
    #[test]
    fn clamp_evaluates_at_the_nearest_admissible_point_and_says_so(
        x0 in -3.0f64..3.0, x1 in -3.0f64..3.0, t in 0.0f64..6.0, margin in 1e-12f64..0.5,
    ) {
        let f = funnel();
        let stop = leakage_law(common::identity_model(), f, &common::fast_params()).unwrap();
        let clamp = stop.with_params(clamping(margin)).unwrap();
        let x = Vector2::new(x0, x1);
        let inside = f.contains(&x, t);
        let st = clamp.initial_state(t, &Vector2::zeros()).unwrap();
        let ev = clamp.evaluate(t, &x, &st).unwrap();
        prop_assert_eq!(ev.signals.clamped, !inside);
        match stop.evaluate(t, &x, &st) {
            Ok(ev0) => {
                prop_assert!(inside);
                prop_assert_eq!(ev0, ev);
            }
            Err(e) => {
                prop_assert!(!inside);
                let is_outside = matches!(e, ControlError::OutsideConstraint { .. });
                prop_assert!(is_outside, "{:?}", e);
                // The clamped point: each component within margin of the wall.
                let p = f.p(t);
                let xc = Vector2::from_fn(|k, _| x[k].clamp(-p[k] * (1.0 - margin), p[k] * (1.0 - margin)));
                prop_assert!(f.contains(&xc, t));
                let zc = f.to_unconstrained(&xc, t).unwrap();
                prop_assert!((ev.signals.zeta - zc).amax() <= 1e-12 * zc.amax().max(1.0));
                prop_assert!(ev.u.iter().all(|v| v.is_finite()));
            }
        }
    }
}

#[test]
fn the_policy_is_checked_and_stop_is_the_default() {
    assert!(ControllerParams::<f64, 2>::new().constraint.is_stop());
    let law = leakage_law(common::identity_model(), funnel(), &common::fast_params()).unwrap();
    for bad in [0.0, 1.0, -0.1, f64::NAN] {
        match law.with_params(clamping(bad)) {
            Err(e) => assert_eq!(e.name(), "constraint margin", "{bad}"),
            Ok(_) => panic!("margin {bad} accepted"),
        }
    }
    // Over a map without bounds nothing is refused, so nothing is clamped.
    let free = leakage_law(
        common::identity_model(),
        IdentityMap,
        &common::fast_params(),
    )
    .unwrap()
    .with_params(clamping(1e-9))
    .unwrap();
    let x = Vector2::new(50.0, -50.0);
    let st = free.initial_state(0.0, &x).unwrap();
    assert!(!free.evaluate(0.0, &x, &st).unwrap().signals.clamped);
}

/// A run that hits the funnel: under Stop it ends there (today's behaviour); under Clamp it
/// completes and its outcome counts the clamps and keeps the first instant, which is the
/// instant the Stop run ended.
#[test]
fn a_clamped_run_reports_its_clamps_and_a_stopped_run_stops() {
    // A strong perturbation and a weak law: the funnel (shrinking fast) is hit.
    let plant = common::TestPlant {
        amp: 3.0,
        beta_min: 0.5,
    };
    let mut p = LeakageLawParams::paper();
    p.gamma = Matrix2::identity() * 0.01;
    let f = ChannelFunnel::log_barrier(
        Vector2::repeat(1.0),
        Vector2::repeat(0.05),
        Vector2::repeat(2.0),
    )
    .unwrap();
    let stop = leakage_law(common::identity_model(), f, &p).unwrap();
    let clamp = stop
        .with_params(
            stop.params()
                .with_constraint_policy(ConstraintPolicy::Clamp { margin: 1e-6 }),
        )
        .unwrap();
    let cfg = SampledConfig::new(5.0, 100.0).unwrap();
    let x0 = (Vector2::new(0.1, -0.1), Vector2::zeros());
    let mut rec = Recorder::default();
    let o_stop = run_sampled(&plant, &stop, &mut PerfectSensor, &mut rec, x0, &cfg).unwrap();
    let t_stop = match o_stop.stop {
        Stop::Controller(ControlError::OutsideConstraint { t, .. }) => t,
        other => panic!("expected the funnel to stop the run: {other:?}"),
    };
    assert!(o_stop.clamps.is_empty());
    let mut rec = Recorder::default();
    let o_clamp = run_sampled(&plant, &clamp, &mut PerfectSensor, &mut rec, x0, &cfg).unwrap();
    assert_eq!(o_clamp.stop, Stop::Completed);
    assert!(o_clamp.clamps.count > 0);
    assert_eq!(o_clamp.clamps.first_t, Some(t_stop));
    // The outcome serialises its clamps; an outcome without clamps does not mention them.
    let json = serde_json::to_string(&o_clamp).unwrap();
    assert!(json.contains("\"clamps\":{\"count\":"), "{json}");
    assert!(!serde_json::to_string(&o_stop).unwrap().contains("clamps"));
}

/// A margin below the walls' float spacing (here `f64::MIN_POSITIVE` and the guide's
/// `f64::EPSILON`) would round the clamped point onto the wall, which the map refuses: the
/// clamp widens it until the map takes the point, so the run continues, clamped, with a finite
/// command, instead of stopping under a clamp policy. The widened point is the nearest one the
/// map accepts on the doubling grid: inside, and within a few float spacings of the wall.
#[test]
fn a_margin_below_the_float_spacing_still_clamps() {
    let f = funnel();
    let law = leakage_law(common::identity_model(), f, &common::fast_params()).unwrap();
    for margin in [f64::MIN_POSITIVE, 1e-300, f64::EPSILON / 4.0, f64::EPSILON] {
        let clamp = law.with_params(clamping(margin)).unwrap();
        let st = clamp.initial_state(0.0, &Vector2::zeros()).unwrap();
        for t in [0.0, 0.7, 3.0, 30.0] {
            for x in [
                Vector2::new(5.0, -5.0),
                Vector2::new(-2.0, 0.0),
                Vector2::new(0.0, 9.0),
            ] {
                let ev = clamp
                    .evaluate(t, &x, &st)
                    .unwrap_or_else(|e| panic!("margin {margin}, t {t}, x {x}: {e}"));
                assert!(ev.signals.clamped);
                assert!(ev.u.iter().all(|v| v.is_finite()), "{:?}", ev.u);
                // The point evaluated: back through the map, strictly inside, near the wall.
                let xc = f.to_constrained(&ev.signals.zeta, t);
                assert!(f.contains(&xc, t), "{xc}");
                let p = f.p(t);
                for k in 0..2 {
                    if x[k].abs() > p[k] {
                        assert!(
                            p[k] - xc[k].abs() <= 1e-14 * p[k],
                            "k {k}: {} vs {}",
                            xc[k],
                            p[k]
                        );
                    } else {
                        // A channel inside stays where it was (up to the map's round trip).
                        assert!(
                            (xc[k] - x[k]).abs() <= 1e-12 * p[k],
                            "k {k}: {} vs {}",
                            xc[k],
                            x[k]
                        );
                    }
                }
            }
        }
    }
}
