//! Part-swapping on the composed controller: `Controller::with_*` replaces one part of a law
//! and keeps every check, so a user changing one part of law (9) does not copy its body.
use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::{
    leakage_law, ControllerParams, FeedbackController, FnModel, LeakageGain, LeakageLawParams,
    Model, Saturation, UnitVector,
};
use nalgebra::{Matrix2, Vector2};

fn model() -> impl Model<f64, 2> + Copy + std::fmt::Debug {
    FnModel::new(
        |x: &Vector2<f64>| Matrix2::new(1.0, 0.3 + 0.5 * x[0], -0.2, 0.8),
        |x: &Vector2<f64>| x.norm(),
        0.5,
    )
    .unwrap()
}

fn boxed() -> LogisticBox<f64, 2> {
    LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap()
}

/// A model whose `beta_lo` is not positive, which `FnModel` cannot express.
#[derive(Debug, Clone, Copy)]
struct NoInputBound;

impl Model<f64, 2> for NoInputBound {
    fn regressor(&self, _x: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::identity()
    }
    fn alpha0(&self, _x: &Vector2<f64>) -> f64 {
        0.0
    }
    fn beta_lo(&self) -> f64 {
        0.0
    }
}

#[test]
fn law9_with_an_equal_gain_evaluates_bit_identically() {
    let p = LeakageLawParams::<f64, 2>::paper().with_mu(0.75);
    let law9 = leakage_law(model(), boxed(), &p).unwrap();
    let gain = LeakageGain::new(p.eta, p.rho, p.kbar0).unwrap();
    assert_eq!(*law9.gain(), gain);
    let swapped = law9.with_gain(gain);
    let xs = [
        Vector2::new(0.1, -0.05),
        Vector2::new(-0.37, 0.109),
        Vector2::new(0.399, -0.469),
        Vector2::new(0.0, 0.0),
    ];
    for (i, x) in xs.iter().enumerate() {
        let t = 0.25 * i as f64;
        let mut a = law9.initial_state(t, x).unwrap();
        let mut b = swapped.initial_state(t, x).unwrap();
        for k in 0..5 {
            let (ea, na) = law9.step(t + k as f64 / 30.0, x, &a, 1.0 / 30.0).unwrap();
            let (eb, nb) = swapped
                .step(t + k as f64 / 30.0, x, &b, 1.0 / 30.0)
                .unwrap();
            let bits = |v: &Vector2<f64>| v.map(f64::to_bits);
            assert_eq!(bits(&ea.u), bits(&eb.u));
            assert_eq!(bits(&ea.derivative.surface), bits(&eb.derivative.surface));
            assert_eq!(ea.derivative.gain.to_bits(), eb.derivative.gain.to_bits());
            assert_eq!(ea.signals, eb.signals);
            (a, b) = (na, nb);
        }
    }
}

#[test]
fn swapping_one_part_keeps_the_others() {
    let p = LeakageLawParams::<f64, 2>::paper();
    let law9 = leakage_law(model(), boxed(), &p).unwrap();
    // Law (19) is law (9) over the identity map.
    let law19 = law9.with_map(IdentityMap);
    let direct = leakage_law(model(), IdentityMap, &p).unwrap();
    let x = Vector2::new(0.1, -0.05);
    let s = law19.initial_state(0.0, &x).unwrap();
    assert_eq!(
        law19.evaluate(0.0, &x, &s).unwrap(),
        direct.evaluate(0.0, &x, &s).unwrap()
    );
    assert_eq!(law19.surface(), law9.surface());
    assert_eq!(law19.params(), law9.params());
    // Another switching changes the type and nothing else.
    let unit = law9.with_switching(UnitVector);
    assert_eq!(unit.gain(), law9.gain());
    assert_eq!(
        *law9
            .with_switching(Saturation::new(0.2).unwrap())
            .switching(),
        Saturation::new(0.2).unwrap()
    );
}

#[test]
fn swapping_the_model_or_the_params_is_checked_again() {
    let law9 = leakage_law(model(), boxed(), &LeakageLawParams::paper()).unwrap();
    let bad_gamma = ControllerParams::new().with_gamma(Matrix2::new(1.0, 0.0, 0.0, -1.0));
    assert_eq!(law9.with_params(bad_gamma).unwrap_err().name, "Gamma");
    let mut bad_rcond = *law9.params();
    bad_rcond.rcond_min = 1.0;
    assert_eq!(law9.with_params(bad_rcond).unwrap_err().name, "rcond_min");
    assert_eq!(law9.with_model(NoInputBound).unwrap_err().name, "beta_lo");
    let same = law9.with_params(*law9.params()).unwrap();
    assert_eq!(same.params(), law9.params());
    assert_eq!(same.gain(), law9.gain());
}
