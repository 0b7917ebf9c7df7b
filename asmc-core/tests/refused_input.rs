//! Input the library refuses with a typed error (issue 9, "Library"): steps that are not
//! finite and positive or too long for the adaptive states, states with a negative or
//! non-finite gain, an `evaluate` that would return a non-finite derivative, a NaN `alpha0`,
//! a `Gamma` whose symmetric part is indefinite, and errors that print their values short.

use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::{
    adaptive_pi_law, leakage_law, validate, AdaptivePiParams, ControlError, FeedbackController,
    FnModel, LeakageLawParams, Model, ParamError,
};
use nalgebra::{Matrix2, Vector2};

fn model() -> impl Model<f64, 2> + Copy + std::fmt::Debug {
    FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |x: &Vector2<f64>| x.norm(),
        0.5,
    )
    .unwrap()
}

fn paper_box() -> LogisticBox<f64, 2> {
    LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap()
}

fn law9(
) -> impl FeedbackController<f64, 2, State = asmc_core::ControllerState<Vector2<f64>, (), f64>> {
    leakage_law(model(), paper_box(), &LeakageLawParams::paper()).unwrap()
}

const X: Vector2<f64> = Vector2::new(0.1, -0.05);

#[test]
fn steps_that_are_not_finite_and_positive_are_refused() {
    let law = law9();
    let s = law.initial_state(0.0, &X).unwrap();
    for dt in [
        0.0,
        -0.0,
        -1.0 / 30.0,
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
    ] {
        match law.step(0.0, &X, &s, dt) {
            Err(ControlError::StepRefused { dt: got, rule, .. }) => {
                assert!(got.to_bits() == dt.to_bits() || (got.is_nan() && dt.is_nan()));
                assert_eq!(rule, "finite and > 0");
            }
            other => panic!("dt = {dt}: {other:?}"),
        }
    }
    assert!(law.step(0.0, &X, &s, 1.0 / 30.0).is_ok());
}

#[test]
fn a_step_longer_than_check_step_allows_is_refused() {
    // rho eta = 12.5: dt = 10 would turn Kbar negative in one Euler step.
    let law = law9();
    assert!(law.check_step(10.0).is_err());
    let s = law.initial_state(0.0, &X).unwrap();
    let e = law.step(0.0, &X, &s, 10.0).unwrap_err();
    assert!(
        matches!(e, ControlError::StepRefused { dt, .. } if dt == 10.0),
        "{e:?}"
    );
    assert!(e.to_string().contains("check_step"), "{e}");
}

#[test]
fn adaptive_pi_checks_its_step_and_its_state() {
    let map = asmc_constraints::FunnelMap::over_box(
        Vector2::new(-0.38, -0.47),
        Vector2::new(0.40, 0.11),
        &asmc_constraints::PerformanceFunction::adaptive_pi_paper(),
    )
    .unwrap();
    let law = adaptive_pi_law(model(), map, &AdaptivePiParams::paper()).unwrap();
    // sigma_l = 0.1: a period of 10 s or more would turn Khat negative.
    let e = law.check_step(10.0).unwrap_err();
    assert_eq!(e.name, "fs");
    assert!(law.check_step(1.0 / 30.0).is_ok());
    let mut s = law.initial_state(0.0, &X).unwrap();
    s.gain = -1.0;
    let e = law.evaluate(0.0, &X, &s).unwrap_err();
    assert!(
        matches!(e, ControlError::InadmissibleState { what: "adaptive gain Khat", value, .. } if value == -1.0),
        "{e:?}"
    );
}

#[test]
fn a_state_with_a_negative_or_non_finite_gain_is_refused() {
    let law = law9();
    let good = law.initial_state(0.0, &X).unwrap();
    assert!(law.check_state(0.0, &good).is_ok());
    let mut neg = good;
    neg.gain = -0.01;
    for e in [
        law.check_state(0.0, &neg).unwrap_err(),
        law.evaluate(0.0, &X, &neg).unwrap_err(),
        law.step(0.0, &X, &neg, 1.0 / 30.0).unwrap_err(),
    ] {
        assert!(
            matches!(e, ControlError::InadmissibleState { what: "adaptive gain Kbar", value, rule: ">= 0", .. } if value == -0.01),
            "{e:?}"
        );
    }
    for bad in [f64::NAN, f64::INFINITY] {
        let mut s = good;
        s.gain = bad;
        let e = law.evaluate(0.0, &X, &s).unwrap_err();
        assert!(
            matches!(
                e,
                ControlError::NonFinite {
                    what: "controller state",
                    ..
                }
            ),
            "{e:?}"
        );
        let mut s = good;
        s.surface[1] = bad;
        assert!(law.step(0.0, &X, &s, 1.0 / 30.0).is_err());
    }
}

#[test]
fn evaluate_checks_what_step_checks() {
    // Law (19) far out with a huge surface integral and a tiny gain: u and K are finite, the
    // adaptation rate Kbar' = eta h ||sigma|| ||f|| (about 1e498) is not.
    let law = leakage_law(model(), IdentityMap, &LeakageLawParams::paper()).unwrap();
    let x = Vector2::new(1e100, -1e100);
    let mut s = law.initial_state(0.0, &x).unwrap();
    s.surface = Vector2::new(1e300, -1e300);
    s.gain = 1e-300;
    match law.evaluate(0.0, &x, &s) {
        Ok(ev) => panic!("Ok with derivative {:?} and u {:?}", ev.derivative, ev.u),
        Err(e) => assert_eq!(
            e,
            ControlError::NonFinite {
                t: 0.0,
                what: "controller state derivative"
            }
        ),
    }
    assert!(law.step(0.0, &x, &s, 1.0 / 30.0).is_err());
}

#[test]
fn a_nan_alpha0_is_not_read_as_h_1() {
    let m = FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |_x: &Vector2<f64>| f64::NAN,
        0.5,
    )
    .unwrap();
    let law = leakage_law(m, paper_box(), &LeakageLawParams::paper()).unwrap();
    let s = law.initial_state(0.0, &X).unwrap();
    let e = law.evaluate(0.0, &X, &s).unwrap_err();
    assert_eq!(
        e,
        ControlError::NonFinite {
            t: 0.0,
            what: "model alpha0(x)"
        }
    );
}

#[test]
fn gamma_is_checked_on_its_symmetric_part() {
    // Near-symmetric only against its largest entry; the symmetric part
    // [[1, 1e-8], [1e-8, 1e-20]] has determinant 1e-20 - 1e-16 < 0.
    let g = Matrix2::new(1.0, 2e-8, 0.0, 1e-20);
    let e = validate::spd("Gamma", &g).unwrap_err();
    assert_eq!(e.name, "Gamma");
    assert!(e.allowed.contains("symmetric"), "{e}");
    assert!(validate::spsd("Gamma", &g).is_err());
    let mut p = LeakageLawParams::paper();
    p.gamma = g;
    assert_eq!(
        leakage_law(model(), paper_box(), &p).unwrap_err().name,
        "Gamma"
    );
    // Symmetric and positive definite, with entries of very different sizes: accepted.
    let ok = Matrix2::new(1e6, 1e-3, 1e-3, 1e-6);
    assert!(validate::spd("Gamma", &ok).is_ok());
    // Exactly symmetric but indefinite: refused by the factorisation of both triangles.
    let e = validate::spd("Gamma", &Matrix2::new(1.0, 2.0, 2.0, 1.0)).unwrap_err();
    assert_eq!(e.allowed, "positive definite");
    // Entries near the largest finite value do not overflow into an accepted infinity.
    let big = Matrix2::new(f64::MAX, f64::MAX, f64::MAX, f64::MAX);
    assert!(validate::spd("Gamma", &big).is_err());
}

#[test]
fn errors_print_values_short() {
    let p = LeakageLawParams::paper().with_mu(1e308);
    let e: ParamError = leakage_law(model(), paper_box(), &p).unwrap_err();
    assert_eq!(e.name, "mu");
    assert_eq!(e.value, "1e308");
    let text = e.to_string();
    assert!(text.len() < 80, "{text}");
    let e = ParamError::new("dt", 5e-324, format_args!("< {}", 1e-300));
    assert_eq!(
        e.to_string(),
        "invalid parameter `dt` = 5e-324: must be < 1e-300"
    );
    // Long only by its digits: kept as it is.
    let e = ParamError::new("beta.mean - |beta.amplitude|", -0.050000000000000044, "> 0");
    assert_eq!(e.value, "-0.050000000000000044");
    // Short numbers and words are kept as they are.
    let e = ParamError::new("delta1[0]", -0.38, "< 0 (the box must contain the origin)");
    assert_eq!(e.value, "-0.38");
    assert_eq!(e.allowed, "< 0 (the box must contain the origin)");
}
