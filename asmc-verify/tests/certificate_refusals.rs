//! Theorem 1's and Theorem 2's certificates refuse compositions and assumptions that break
//! what the theorems assume, naming the parameter.
use asmc_core::{Controller, InputMap, InputScaling};
use asmc_verify::case::{law21, law9, Case, CaseSpace};
use asmc_verify::plant::Assumptions;
use asmc_verify::strategy::{
    barrier_gains, cases, leakage_gains, BarrierGainSpace, LeakageGainSpace,
};
use asmc_verify::{Theorem1, Theorem2};
use nalgebra::Matrix2;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

fn one<G: std::fmt::Debug + Clone>(gains: impl Strategy<Value = G>) -> Case<2, G> {
    let mut runner = TestRunner::deterministic();
    cases::<2, _>(&CaseSpace::standard(), gains)
        .new_tree(&mut runner)
        .unwrap()
        .current()
}

/// The name of the parameter an assumption set is refused for, by both theorems.
fn wrong_assumptions(a: Assumptions) -> [(Assumptions, &'static str); 4] {
    [
        (
            Assumptions {
                beta_hi: 0.5 * a.beta_lo,
                ..a
            },
            "beta_hi",
        ),
        (
            Assumptions {
                beta_lo: 0.5 * a.beta_lo,
                ..a
            },
            "beta_lo",
        ),
        (
            Assumptions {
                alpha_bar: -1.0,
                ..a
            },
            "alpha_bar",
        ),
        (
            Assumptions {
                beta_hi: f64::NAN,
                ..a
            },
            "beta_hi",
        ),
    ]
}

#[test]
fn theorem1_refuses_what_it_does_not_assume() {
    let case = one(leakage_gains::<2>(&LeakageGainSpace::informative()));
    let law = law9(&case).unwrap();
    let a = case.plant.assumptions();
    assert!(Theorem1::new(&law, &a).is_ok());
    for (wrong, name) in wrong_assumptions(a) {
        assert_eq!(
            Theorem1::new(&law, &wrong).unwrap_err().name(),
            name,
            "{wrong:?}"
        );
    }
    for f in [0.0, 1.0, -0.5, 1.5, f64::NAN] {
        let e = Theorem1::with_omega2(&law, &a, f).unwrap_err();
        assert_eq!(e.name(), "omega2_fraction");
    }
    assert!(Theorem1::with_omega2(&law, &a, 0.25).is_ok());
    // Gamma = 0 is accepted by the controller (positive semi-definite) but omega1 = 0 then.
    let rebuilt = |p: asmc_core::ControllerParams<f64, 2>| {
        Controller::new(
            *law.model(),
            *law.map(),
            *law.surface(),
            *law.reference(),
            *law.gain(),
            *law.switching(),
            p,
        )
        .unwrap()
    };
    let zero_gamma = rebuilt(law.params().with_gamma(Matrix2::zeros()));
    assert_eq!(Theorem1::new(&zero_gamma, &a).unwrap_err().name(), "Gamma");
    let unit = rebuilt(law.params().with_scaling(InputScaling::Unit));
    assert_eq!(Theorem1::new(&unit, &a).unwrap_err().name(), "scaling");
    let mut p = *law.params();
    p.input_map = InputMap::InverseJacobian;
    assert_eq!(
        Theorem1::new(&rebuilt(p), &a).unwrap_err().name(),
        "input_map"
    );
}

#[test]
fn theorem2_refuses_what_it_does_not_assume() {
    let case = one(barrier_gains::<2>(&BarrierGainSpace::moderate()));
    let law = law21(&case).unwrap();
    let a = case.plant.assumptions();
    assert!(Theorem2::new(&law, &a).is_ok());
    for (wrong, name) in wrong_assumptions(a) {
        assert_eq!(
            Theorem2::new(&law, &wrong).unwrap_err().name(),
            name,
            "{wrong:?}"
        );
    }
    let rebuilt = |p: asmc_core::ControllerParams<f64, 2>| {
        Controller::new(
            *law.model(),
            *law.map(),
            *law.surface(),
            *law.reference(),
            *law.gain(),
            *law.switching(),
            p,
        )
        .unwrap()
    };
    let unit = rebuilt(law.params().with_scaling(InputScaling::Unit));
    assert_eq!(Theorem2::new(&unit, &a).unwrap_err().name(), "scaling");
    let mut p = *law.params();
    p.input_map = InputMap::InverseJacobian;
    assert_eq!(
        Theorem2::new(&rebuilt(p), &a).unwrap_err().name(),
        "input_map"
    );
}
