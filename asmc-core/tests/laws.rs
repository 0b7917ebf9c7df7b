//! The composed laws against their doc comments' formulas, from the public API only: the
//! funnel PI of \[1\] and \[31\] (`u = -Phi^{-1} (G (K eps) + K_I int eps)`, `G = Q` or `I`),
//! the gains of Sec. V.C each `paper()` records, and \[13\]'s robust gain `Theta alpha`.
//! Written from the mutation run of `asmc-core/src/laws/` (README, Testing).
use asmc_constraints::LogisticBox;
use asmc_core::laws::{adaptive_pi_law, ppc_law, AdaptivePiParams, PpcParams, ProportionalForm};
use asmc_core::{
    leakage_law, ptpb_law, BarrierLawParams, ConstraintMap, FeedbackController, FnModel,
    LeakageLawParams, Model, ObeidParams, PtpbParams,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

type V = Vector2<f64>;

fn phi() -> Matrix2<f64> {
    Matrix2::new(2.0, 0.3, -0.1, 1.5)
}

fn model() -> impl Model<f64, 2> + Copy + std::fmt::Debug {
    FnModel::new(|_x: &V| phi(), |x: &V| 3.0 * x.norm(), 0.5).unwrap()
}

fn boxed() -> LogisticBox<f64, 2> {
    LogisticBox::new(V::new(-0.38, -0.47), V::new(0.40, 0.11)).unwrap()
}

fn close(a: &V, b: &V) -> bool {
    (a - b).amax() <= 1e-12 * (1.0 + a.amax().max(b.amax()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// PPC [1] (gradient form, `K = K1`, `K_I = K2`) and the adaptive PI [31] (plain form,
    /// `K = Kp_bar + Khat`, `K_I = beta`) evaluated at a point of the box with an integral
    /// state `I`: `u`, `v`, the rates of `I` and `Khat`, as documented.
    #[test]
    fn the_funnel_pi_laws_are_their_formulas(
        fx in 0.02..0.98f64, fy in 0.02..0.98f64, i0 in -3.0..3.0f64, i1 in -3.0..3.0f64,
        khat in 0.0..2.0f64, t in 0.0..5.0f64,
    ) {
        let map = boxed();
        let x = V::new(-0.38 + fx * 0.78, -0.47 + fy * 0.58);
        let integral = V::new(i0, i1);
        let zeta = map.to_unconstrained(&x, t).unwrap();
        let chi = zeta - map.origin(t);
        let q = map.jacobian(&zeta, t).map(|j| 1.0 / j);
        let phi_inv = phi().try_inverse().unwrap();

        let pp = PpcParams::<f64, 2>::paper();
        let ppc = ppc_law(model(), map, &pp).unwrap();
        prop_assert_eq!((ppc.ki(), ppc.form()), (pp.k2, ProportionalForm::Gradient));
        let mut s = ppc.initial_state(t, &x).unwrap();
        s.surface = integral;
        let ev = ppc.evaluate(t, &x, &s).unwrap();
        let v = -(q.component_mul(&pp.k1.component_mul(&chi)) + pp.k2.component_mul(&integral));
        prop_assert!(close(&ev.signals.v, &v), "v {:?} vs {:?}", ev.signals.v, v);
        prop_assert!(close(&ev.u, &(phi_inv * v)), "u {:?} vs {:?}", ev.u, phi_inv * v);
        prop_assert_eq!(ev.derivative.surface, chi);
        prop_assert_eq!((ev.signals.zeta, ev.signals.chi), (zeta, chi));

        let ap = AdaptivePiParams::<f64>::paper();
        let api = adaptive_pi_law(model(), map, &ap).unwrap();
        prop_assert_eq!((api.ki(), api.form()), (V::repeat(ap.beta), ProportionalForm::Plain));
        let mut s = api.initial_state(t, &x).unwrap();
        s.surface = integral;
        s.gain = khat;
        let ev = api.evaluate(t, &x, &s).unwrap();
        let v = -((ap.kp_bar + khat) * chi + ap.beta * integral);
        prop_assert!(close(&ev.signals.v, &v), "v {:?} vs {:?}", ev.signals.v, v);
        prop_assert!(close(&ev.u, &(phi_inv * v)));
        prop_assert_eq!(ev.derivative.surface, chi);
        let rate = ap.gamma * chi.norm_squared() - ap.sigma * khat;
        prop_assert!((ev.derivative.gain - rate).abs() <= 1e-12 * (1.0 + rate.abs()));
        // The same step sampled at dt advances by dt times those rates.
        let (_, next) = api.step(t, &x, &s, 0.01).unwrap();
        prop_assert!(close(&next.surface, &(integral + chi * 0.01)));
    }
}

#[test]
fn a_funnel_pi_law_reports_its_funnel_and_refuses_a_non_finite_state() {
    let map = boxed();
    let ppc = ppc_law(model(), map, &PpcParams::paper()).unwrap();
    assert_eq!(ppc.constraint(1.0), map.bounds(1.0));
    assert!(ppc.constraint(1.0).is_some());
    let x = V::new(0.1, -0.05);
    let mut s = ppc.initial_state(0.0, &x).unwrap();
    assert!(ppc.check_state(0.0, &s).is_ok());
    s.surface[1] = f64::NAN;
    assert!(ppc.check_state(0.0, &s).is_err());
    assert!(ppc.evaluate(0.0, &x, &s).is_err());
    // Outside the funnel the law is undefined: the initial state is refused.
    assert!(ppc.initial_state(0.0, &V::new(0.5, 0.0)).is_err());
}

/// The gains each `paper()` records are Sec. V.C's.
#[test]
fn the_paper_gain_sets_are_section_v_c() {
    let l9 = LeakageLawParams::<f64, 2>::paper();
    assert_eq!(l9.gamma, Matrix2::identity() * 0.0005);
    assert_eq!((l9.omega, l9.mu), (V::repeat(0.2), 1.0));
    assert_eq!(
        (l9.eta, l9.rho, l9.eps, l9.kbar0),
        (0.025, 500.0, 0.1, 0.01)
    );
    assert_eq!(l9.with_mu(0.75).mu, 0.75);
    let l21 = BarrierLawParams::<f64, 2>::paper();
    assert_eq!((l21.omega, l21.iota, l21.tc), (V::repeat(0.1), 0.1, 10.0));
    assert_eq!((l21.eps_t, l21.varrho, l21.mu), (1.0, 0.015, 1.0));
    assert_eq!(l21.with_mu(0.75).with_mu(0.5).mu, 0.5);
    let ob = ObeidParams::<f64, 2>::paper();
    assert_eq!(
        (ob.gbar, ob.gamma0, ob.f),
        (12.2, V::new(15.0, 10.0), V::new(17.0, 9.0))
    );
    assert_eq!(ob.eps, V::new(0.08, 0.03));
    let pt = PtpbParams::<f64>::paper();
    assert_eq!(
        (pt.tc, pt.eps, pt.alpha, pt.iota, pt.theta),
        (1.0, 0.18, 0.06, 0.1, 1.0)
    );
    let pp = PpcParams::<f64, 2>::paper();
    assert_eq!((pp.k1, pp.k2), (V::new(0.1, 0.16), V::new(0.0025, 0.001)));
    let ap = AdaptivePiParams::<f64>::paper();
    assert_eq!(
        (ap.kp_bar, ap.beta, ap.iota, ap.sigma, ap.gamma, ap.khat0),
        (0.05, 0.1, 0.5, 0.1, 0.05, 0.0)
    );
}

/// \[13\]: `K = Theta alpha ||e|| / (eps - ||e||)`, without `h ||f||`.
#[test]
fn ptpb_robust_gain_is_theta_alpha() {
    let mut p = PtpbParams::<f64>::paper();
    p.theta = 2.5;
    let law = ptpb_law(model(), asmc_constraints::IdentityMap, &p).unwrap();
    assert_eq!(law.gain().varrho(), 2.5 * 0.06);
    assert_eq!(law.gain().eps_t(), 0.18);
    assert!(!law.gain().is_state_dependent());
    // And law (9) over any map keeps its gains: Gamma reaches the controller.
    let l9 = leakage_law(model(), boxed(), &LeakageLawParams::paper()).unwrap();
    assert_eq!(l9.params().gamma, Matrix2::identity() * 0.0005);
}
