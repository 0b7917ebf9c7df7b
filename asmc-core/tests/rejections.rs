//! Every construction rule of law (9)/(19) rejects bad input with the parameter's name, value
//! and allowed range; runtime conditions are typed errors, never panics or NaN.

mod common;
use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::{
    leakage_law, ControlError, FeedbackController, FnModel, LeakageLawParams, ParamError,
};
use nalgebra::{Matrix2, Vector2};

fn model() -> impl asmc_core::Model<f64, 2> {
    FnModel::new(
        |x: &Vector2<f64>| Matrix2::new(1.0, 0.0, 0.0, 1.0 + x[0]),
        |_x: &Vector2<f64>| 0.0,
        0.5,
    )
    .unwrap()
}

fn paper_box() -> LogisticBox<f64, 2> {
    LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap()
}

fn reject(edit: impl Fn(&mut LeakageLawParams<f64, 2>)) -> ParamError {
    let mut p = LeakageLawParams::paper();
    edit(&mut p);
    leakage_law(model(), paper_box(), &p)
        .err()
        .expect("must be rejected")
}

#[test]
fn paper_gains_are_accepted() {
    assert!(leakage_law(model(), paper_box(), &LeakageLawParams::paper()).is_ok());
    assert!(leakage_law(
        model(),
        paper_box(),
        &LeakageLawParams::paper().with_mu(0.75)
    )
    .is_ok());
}

#[test]
fn each_gain_rule_names_parameter_value_and_range() {
    let cases: Vec<(ParamError, &str, &str)> = vec![
        (reject(|p| p.mu = 0.0), "mu", "(0, 1]"),
        (reject(|p| p.mu = 1.2), "mu", "(0, 1]"),
        (reject(|p| p.mu = f64::NAN), "mu", "finite"),
        (reject(|p| p.eps = 0.0), "eps", "> 0"),
        (reject(|p| p.eps = -0.1), "eps", "> 0"),
        (reject(|p| p.rho = 0.0), "rho", "> 0"),
        (reject(|p| p.eta = -1.0), "eta", "> 0"),
        (reject(|p| p.kbar0 = 0.0), "Kbar(0)", "> 0"),
        (
            reject(|p| p.omega = Vector2::new(0.2, 0.0)),
            "Omega[1]",
            "> 0",
        ),
        (
            reject(|p| p.gamma = Matrix2::new(1.0, 0.0, 0.0, -1.0)),
            "Gamma",
            "positive definite",
        ),
        (
            reject(|p| p.gamma = Matrix2::new(1.0, 2.0, 0.0, 1.0)),
            "Gamma",
            "symmetric",
        ),
        (
            reject(|p| p.gamma = Matrix2::zeros()),
            "Gamma",
            "positive definite",
        ),
    ];
    for (e, name, allowed) in cases {
        assert_eq!(e.name, name, "{e}");
        assert!(e.allowed.contains(allowed), "{e}: expected '{allowed}'");
        assert!(!e.value.is_empty());
        assert!(e.to_string().contains(name));
    }
    let e = reject(|p| p.mu = 1.2);
    assert_eq!(e.value, "1.2");
}

#[test]
fn beta_lo_must_be_positive() {
    let e = FnModel::new(
        |_x: &Vector2<f64>| Matrix2::<f64>::identity(),
        |_x: &Vector2<f64>| 0.0,
        0.0,
    )
    .unwrap_err();
    assert_eq!(e.name, "beta_lo");
    assert!(e.allowed.contains("> 0"));
}

#[test]
fn state_outside_the_box_is_a_typed_error() {
    let law = leakage_law(model(), paper_box(), &LeakageLawParams::paper()).unwrap();
    let st = law.initial_state(0.0, &Vector2::new(0.1, 0.0)).unwrap();
    match law.evaluate(2.0, &Vector2::new(0.1, 0.11), &st) {
        Err(ControlError::OutsideConstraint {
            t,
            component,
            value,
            lower,
            upper,
        }) => {
            assert_eq!(
                (t, component, value, lower, upper),
                (2.0, 1, 0.11, -0.47, 0.11)
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        law.initial_state(0.0, &Vector2::new(-0.5, 0.0)),
        Err(ControlError::OutsideConstraint { component: 0, .. })
    ));
}

#[test]
fn singular_regressor_is_a_typed_error() {
    // Phi = diag(1, 1 + x0) is singular at x0 = -1 (identity map, so the state is admissible).
    let law = leakage_law(model(), IdentityMap, &LeakageLawParams::paper()).unwrap();
    let st = law.initial_state(0.0, &Vector2::new(0.0, 0.0)).unwrap();
    match law.evaluate(1.0, &Vector2::new(-1.0, 0.1), &st) {
        Err(ControlError::SingularRegressor { t, det, .. }) => {
            assert_eq!(t, 1.0);
            assert_eq!(det, 0.0);
        }
        other => panic!("{other:?}"),
    }
    // Nearly singular: rcond ~ 1e-12 < sqrt(eps) ~ 1.5e-8.
    match law.evaluate(1.0, &Vector2::new(-1.0 + 1e-12, 0.1), &st) {
        Err(ControlError::SingularRegressor {
            rcond, rcond_min, ..
        }) => assert!(rcond < rcond_min),
        other => panic!("{other:?}"),
    }
}

#[test]
fn non_finite_measurement_is_a_typed_error() {
    let law = leakage_law(model(), paper_box(), &LeakageLawParams::paper()).unwrap();
    let st = law.initial_state(0.0, &Vector2::new(0.1, 0.0)).unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        match law.evaluate(0.5, &Vector2::new(bad, 0.0), &st) {
            Err(ControlError::NonFinite { t, what }) => {
                assert_eq!(t, 0.5);
                assert!(what.contains("measurement"));
            }
            other => panic!("{other:?}"),
        }
    }
    assert!(matches!(
        law.initial_state(0.0, &Vector2::new(0.0, f64::NAN)),
        Err(ControlError::NonFinite { .. })
    ));
}
