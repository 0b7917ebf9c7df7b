//! The stop reasons and the box monitor against their definitions: the open box refuses its
//! own walls and NaN and names the first violated component; every [`Stop`] reports its time,
//! its name (the JSON `stop` field) and a message that starts with that time. Written from the mutation
//! run of `asmc-core/src/sim/{monitor,stop}.rs` (README, Testing).
use asmc_core::sim::{BoxMonitor, IntegrationLimit, Stop};
use asmc_core::ControlError;
use nalgebra::Vector2;
use proptest::prelude::*;

type V = Vector2<f64>;

fn unit_box() -> BoxMonitor<f64, 2> {
    BoxMonitor::new(V::new(-1.0, -0.5), V::new(1.0, 2.0)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// `violation` is `None` exactly on the open box, and otherwise names the first component
    /// outside it with its value and bounds.
    #[test]
    fn the_monitor_is_the_open_box(x0 in -1.5..1.5f64, x1 in -1.0..2.5f64, t in 0.0..10.0f64) {
        let m = unit_box();
        let inside = |v: f64, lo: f64, hi: f64| lo < v && v < hi;
        let first = [inside(x0, -1.0, 1.0), inside(x1, -0.5, 2.0)].iter().position(|ok| !ok);
        let x = V::new(x0, x1);
        match (first, m.violation(t, &x)) {
            (None, None) => {}
            (Some(i), Some(Stop::ConstraintViolated { t: ts, component, value, lower, upper })) => {
                prop_assert_eq!((ts, component, value), (t, i, x[i]));
                prop_assert_eq!((lower, upper), (m.lower[i], m.upper[i]));
            }
            (want, got) => prop_assert!(false, "x = {:?}: expected component {:?}, got {:?}", x, want, got),
        }
    }
}

#[test]
fn the_walls_and_nan_are_outside_the_box() {
    let m = unit_box();
    let component = |x: V| match m.violation(0.0, &x) {
        Some(Stop::ConstraintViolated { component, .. }) => Some(component),
        None => None,
        Some(other) => panic!("{other:?}"),
    };
    assert_eq!(component(V::new(-1.0, 0.0)), Some(0));
    assert_eq!(component(V::new(1.0, 0.0)), Some(0));
    assert_eq!(component(V::new(0.0, -0.5)), Some(1));
    assert_eq!(component(V::new(0.0, 2.0)), Some(1));
    assert_eq!(component(V::new(f64::NAN, 0.0)), Some(0));
    assert_eq!(component(V::new(0.0, f64::NAN)), Some(1));
    // Both outside: the first is named.
    assert_eq!(component(V::new(5.0, 5.0)), Some(0));
    let inside = |v: f64| f64::from_bits(v.to_bits() - 1);
    assert_eq!(component(V::new(inside(1.0), inside(2.0))), None);
    assert_eq!(component(V::new(-inside(1.0), -inside(0.5))), None);
}

/// Every stop with its time, its name and a message that starts with its time.
fn every_stop() -> Vec<(Stop, Option<f64>, &'static str)> {
    let ctl = |e: ControlError| Stop::Controller(e);
    vec![
        (Stop::Completed, None, "completed"),
        (
            Stop::ConstraintViolated {
                t: 1.5,
                component: 1,
                value: 0.2,
                lower: -0.1,
                upper: 0.11,
            },
            Some(1.5),
            "constraint_violated",
        ),
        (
            Stop::OutputLost {
                t: 2.5,
                reason: "r",
            },
            Some(2.5),
            "output_lost",
        ),
        (
            Stop::NonFinite {
                t: 3.5,
                what: "plant state",
            },
            Some(3.5),
            "non_finite",
        ),
        (
            ctl(ControlError::BarrierExceeded {
                t: 4.5,
                channel: 0,
                norm_e: 1.0,
                limit: 1.0,
            }),
            Some(4.5),
            "barrier_exceeded",
        ),
        (
            ctl(ControlError::OutsideConstraint {
                t: 5.5,
                component: 0,
                value: 1.0,
                lower: -1.0,
                upper: 1.0,
            }),
            Some(5.5),
            "outside_constraint",
        ),
        (
            ctl(ControlError::SingularRegressor {
                t: 6.5,
                det: 0.0,
                rcond: 0.0,
                rcond_min: 1e-8,
            }),
            Some(6.5),
            "singular_regressor",
        ),
        (
            ctl(ControlError::NonFinite { t: 7.5, what: "u" }),
            Some(7.5),
            "controller_error",
        ),
        (
            Stop::StepSizeTooSmall { t: 8.5, h: 1e-300 },
            Some(8.5),
            "step_size_too_small",
        ),
        (
            Stop::WorkBudgetExhausted { t: 9.5, steps: 10 },
            Some(9.5),
            "work_budget_exhausted",
        ),
        (Stop::Observer { t: 10.5 }, Some(10.5), "observer"),
    ]
}

#[test]
fn every_stop_reports_its_time_and_its_name() {
    let stops = every_stop();
    for (stop, t, name) in &stops {
        assert_eq!(stop.time(), *t, "{stop:?}");
        assert_eq!(stop.name(), *name, "{stop:?}");
        let text = stop.to_string();
        match (stop, t) {
            // A controller's stop is its error's message.
            (Stop::Controller(e), _) => assert_eq!(text, e.to_string()),
            (_, Some(t)) => assert!(text.starts_with(&format!("t = {t:.3}: ")), "{text}"),
            (_, None) => assert_eq!(text, "completed"),
        }
    }
    // The names are distinct: the JSON `stop` field tells every reason apart.
    let mut names: Vec<_> = stops.iter().map(|(s, _, _)| s.name()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), stops.len());
}

#[test]
fn an_integration_limit_becomes_the_same_stop() {
    assert_eq!(
        Stop::from(IntegrationLimit::StepSizeTooSmall { t: 1.0, h: 2.0 }),
        Stop::StepSizeTooSmall { t: 1.0, h: 2.0 }
    );
    assert_eq!(
        Stop::from(IntegrationLimit::WorkBudgetExhausted { t: 3.0, steps: 4 }),
        Stop::WorkBudgetExhausted { t: 3.0, steps: 4 }
    );
}
