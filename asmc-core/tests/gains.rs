//! The gain laws against their closed forms, through the public [`GainLaw`] trait only: the
//! gain, the state's rate, the one-shot switch of \[12\], the barrier, the forward-Euler step
//! bound and the admissible states. Written from the mutation run of `asmc-core/src/gain/`
//! (README, Testing): each property here is one the laws' doc comments state.
use asmc_constraints::IdentityMap;
use asmc_core::gain::{AdaptivePiGain, ConstantGain, ObeidState};
use asmc_core::{
    BarrierGain, ControlError, Controller, FeedbackController, FnModel, Gain, GainContext, GainLaw,
    LeakageGain, ObeidGain, PiSurface, Saturation, StateSpace,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

type V = Vector2<f64>;

fn ctx(sigma: V, e: V, h: f64, f_norm: f64) -> GainContext<f64, 2> {
    GainContext::new(0.5, V::new(0.01, -0.02))
        .with_chi(sigma)
        .with_sigma(sigma)
        .with_e(e)
        .with_h(h)
        .with_f_norm(f_norm)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

fn vec2() -> impl Strategy<Value = V> {
    (-2.0..2.0f64, -2.0..2.0f64).prop_map(|(a, b)| V::new(a, b))
}

#[test]
fn the_context_builders_set_each_field_and_only_it() {
    let x = V::new(0.1, 0.2);
    let base = GainContext::<f64, 2>::new(0.5, x);
    let (a, b, c) = (V::new(1.0, 2.0), V::new(3.0, 4.0), V::new(5.0, 6.0));
    let full = base
        .with_dt(0.25)
        .with_chi(a)
        .with_sigma(b)
        .with_e(c)
        .with_h(7.0)
        .with_f_norm(8.0);
    assert_eq!(
        (full.t, full.dt, full.x, full.chi, full.sigma, full.e),
        (0.5, 0.25, x, a, b, c)
    );
    assert_eq!((full.h, full.f_norm), (7.0, 8.0));
    // Each builder leaves the other fields as they were.
    let only_dt = base.with_dt(0.25);
    assert_eq!(
        (only_dt.chi, only_dt.h, only_dt.f_norm),
        (V::zeros(), 1.0, 0.0)
    );
    assert_eq!(base.with_h(7.0).dt, 0.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Law (9): `K = Kbar h ||f||`, `Kbar' = eta h ||sigma|| ||f|| - rho eta Kbar`.
    #[test]
    fn leakage_gain_is_its_closed_form(
        eta in 0.001..2.0f64, rho in 0.1..600.0f64, kbar in 0.0..5.0f64,
        h in 1.0..4.0f64, f in 0.0..3.0f64, sigma in vec2(),
    ) {
        let g = LeakageGain::new(eta, rho, 0.01).unwrap();
        let c = ctx(sigma, V::zeros(), h, f);
        prop_assert_eq!(GainLaw::<f64, 2>::gain(&g, &c, &kbar).unwrap(), Gain::Scalar(kbar * h * f));
        let rate = GainLaw::<f64, 2>::state_derivative(&g, &c, &kbar);
        let expected = eta * h * sigma.norm() * f - rho * eta * kbar;
        prop_assert!(close(rate, expected), "{} vs {}", rate, expected);
        prop_assert_eq!((g.eta(), g.rho(), g.kbar0()), (eta, rho, 0.01));
        prop_assert_eq!(GainLaw::<f64, 2>::initial_state(&g), 0.01);
    }

    /// The step bound of law (9): an accepted forward-Euler step keeps `Kbar >= 0` from any
    /// `Kbar >= 0`; a step with `rho eta dt >= 1` is refused.
    #[test]
    fn an_accepted_leakage_step_keeps_kbar_non_negative(
        eta in 0.001..2.0f64, rho in 0.1..600.0f64, kbar in 0.0..5.0f64,
        fs in 1.0..2000.0f64, sigma in vec2(),
    ) {
        let g = LeakageGain::new(eta, rho, 0.01).unwrap();
        let dt = 1.0 / fs;
        let accepted = GainLaw::<f64, 2>::check_step(&g, dt).is_ok();
        prop_assert_eq!(accepted, rho * eta * dt < 1.0);
        if accepted {
            let c = ctx(sigma, V::zeros(), 1.0, 1.0);
            let next = kbar + dt * GainLaw::<f64, 2>::state_derivative(&g, &c, &kbar);
            prop_assert!(next >= -1e-12 * (1.0 + kbar), "Kbar+ = {}", next);
        }
    }

    /// [31]: `K = Kp_bar + Khat`, `Khat' = gamma ||sigma||^2 - sigma_l Khat`.
    #[test]
    fn adaptive_pi_gain_is_its_closed_form(
        kp in 0.001..1.0f64, gamma in 0.001..2.0f64, leak in 0.001..5.0f64,
        khat in 0.0..3.0f64, sigma in vec2(),
    ) {
        let g = AdaptivePiGain::new(kp, gamma, leak, 0.25).unwrap();
        let c = ctx(sigma, V::zeros(), 2.0, 3.0);
        prop_assert_eq!(GainLaw::<f64, 2>::gain(&g, &c, &khat).unwrap(), Gain::Scalar(kp + khat));
        let rate = GainLaw::<f64, 2>::state_derivative(&g, &c, &khat);
        let expected = gamma * sigma.norm_squared() - leak * khat;
        prop_assert!(close(rate, expected), "{} vs {}", rate, expected);
        prop_assert_eq!((g.kp_bar(), g.gamma(), g.leakage(), g.khat0()), (kp, gamma, leak, 0.25));
        prop_assert_eq!(GainLaw::<f64, 2>::initial_state(&g), 0.25);
        let dt = 0.5 / leak;
        prop_assert!(GainLaw::<f64, 2>::check_step(&g, dt).is_ok());
        let next = khat + dt * rate;
        prop_assert!(next >= 0.0, "Khat+ = {}", next);
    }

    /// Law (21): `K h ||f|| [e]^0 = k e`, `k = varrho h ||f|| / (eps_t - ||e||)`; [13] without
    /// `h ||f||`.
    #[test]
    fn barrier_gain_is_its_closed_form(
        varrho in 0.001..2.0f64, eps_t in 0.05..2.0f64, frac in 0.0..0.999f64,
        h in 1.0..4.0f64, f in 0.0..3.0f64, angle in 0.0..std::f64::consts::TAU,
    ) {
        let e_norm = frac * eps_t;
        let e = V::new(angle.cos(), angle.sin()) * e_norm;
        let c = ctx(V::zeros(), e, h, f);
        let with = BarrierGain::new(varrho, eps_t).unwrap();
        let without = BarrierGain::without_state_dependence(varrho, eps_t).unwrap();
        prop_assert!(with.is_state_dependent() && !without.is_state_dependent());
        prop_assert_eq!((with.varrho(), with.eps_t()), (varrho, eps_t));
        prop_assert_eq!((without.varrho(), without.eps_t()), (varrho, eps_t));
        let k = with.coefficient(0.0, e.norm(), h, f).unwrap();
        prop_assert!(close(k, varrho * h * f / (eps_t - e.norm())));
        let k0 = without.coefficient(0.0, e.norm(), h, f).unwrap();
        prop_assert!(close(k0, varrho / (eps_t - e.norm())));
        // Through the trait, on the vector e (its norm computed by the library).
        for (law, expected) in [(with, k), (without, k0)] {
            match GainLaw::<f64, 2>::gain(&law, &c, &()).unwrap() {
                Gain::NormProportional(k) => prop_assert!(close(k, expected), "{} vs {}", k, expected),
                other => panic!("not norm-proportional: {other:?}"),
            }
        }
    }

    /// [12], reaching phase: `K_a = gamma_a`, `gamma_a' = gbar |s_a|`; barrier phase:
    /// `K_a = eps_a F_a / (eps_a - |s_a|)`, `gamma_a' = 0`.
    #[test]
    fn obeid_gain_is_its_closed_form_in_each_phase(
        gbar in 0.0..20.0f64, g0 in 0.0..20.0f64, g1 in 0.0..20.0f64,
        frac in -0.999..0.999f64, s1 in -1.0..1.0f64,
    ) {
        let (eps, f) = (V::new(0.08, 0.03), V::new(17.0, 9.0));
        let g = ObeidGain::new(gbar, V::new(g0, g1), eps, f).unwrap();
        let st = ObeidState { gamma: V::new(g0, g1), switched: [true, false] };
        let s = V::new(frac * eps[0], s1);
        let c = ctx(V::zeros(), s, 1.0, 1.0);
        let k = match GainLaw::<f64, 2>::gain(&g, &c, &st).unwrap() {
            Gain::PerChannel(k) => k,
            other => panic!("not per channel: {other:?}"),
        };
        prop_assert!(close(k[0], eps[0] * f[0] / (eps[0] - s[0].abs())));
        prop_assert_eq!(k[1], g1);
        let d = GainLaw::<f64, 2>::state_derivative(&g, &c, &st);
        prop_assert_eq!(d.gamma[0], 0.0);
        prop_assert!(close(d.gamma[1], gbar * s1.abs()));
        prop_assert_eq!(d.switched, st.switched);
    }
}

#[test]
fn a_step_on_the_euler_bound_is_refused_and_names_the_rate() {
    // rho eta dt = 4 * 0.5 * 0.5 = 1 exactly: Kbar+ = 0 would leave (11)'s Kbar > 0.
    let g = LeakageGain::new(0.5, 4.0, 0.01).unwrap();
    let e = GainLaw::<f64, 2>::check_step(&g, 0.5).unwrap_err();
    assert_eq!((e.name.as_str(), e.value.as_str()), ("fs", "2"));
    assert!(GainLaw::<f64, 2>::check_step(&g, 0.499).is_ok());
    // sigma_l dt = 2 * 0.5 = 1: refused; the value is the rate 1/dt.
    let a = AdaptivePiGain::new(0.05, 0.05, 2.0, 0.0).unwrap();
    let e = GainLaw::<f64, 2>::check_step(&a, 0.5).unwrap_err();
    assert_eq!((e.name.as_str(), e.value.as_str()), ("fs", "2"));
    assert!(GainLaw::<f64, 2>::check_step(&a, 0.25).is_ok());
    assert!(GainLaw::<f64, 2>::check_step(&a, 0.499).is_ok());
}

#[test]
fn adaptive_states_are_admissible_from_zero_up() {
    let leak = LeakageGain::new(0.025, 500.0, 0.01).unwrap();
    let pi = AdaptivePiGain::new(0.05, 0.05, 0.1, 0.0).unwrap();
    for v in [0.0, 1e-300, 3.0] {
        assert!(GainLaw::<f64, 2>::check_state(&leak, 1.0, &v).is_ok());
        assert!(GainLaw::<f64, 2>::check_state(&pi, 1.0, &v).is_ok());
    }
    for v in [-1e-300, -3.0, f64::NAN] {
        let e = GainLaw::<f64, 2>::check_state(&leak, 1.0, &v).unwrap_err();
        assert!(
            matches!(
                e,
                ControlError::InadmissibleState {
                    t: 1.0,
                    what: "adaptive gain Kbar",
                    rule: ">= 0",
                    ..
                }
            ),
            "{e:?}"
        );
        let e = GainLaw::<f64, 2>::check_state(&pi, 1.0, &v).unwrap_err();
        assert!(
            matches!(
                e,
                ControlError::InadmissibleState {
                    what: "adaptive gain Khat",
                    ..
                }
            ),
            "{e:?}"
        );
    }
    let obeid = ObeidGain::new(
        12.2,
        V::new(15.0, 10.0),
        V::new(0.08, 0.03),
        V::new(17.0, 9.0),
    )
    .unwrap();
    let ok = ObeidState {
        gamma: V::new(0.0, 2.0),
        switched: [false; 2],
    };
    assert!(obeid.check_state(0.0, &ok).is_ok());
    let bad = ObeidState {
        gamma: V::new(2.0, -1.0),
        ..ok
    };
    let e = obeid.check_state(0.0, &bad).unwrap_err();
    assert!(
        matches!(e, ControlError::InadmissibleState { what: "adaptive gain gamma_a", value, .. } if value == -1.0),
        "{e:?}"
    );
}

#[test]
fn the_barrier_gain_is_refused_on_and_beyond_its_barrier() {
    let g = BarrierGain::new(0.015, 1.0).unwrap();
    for e_norm in [1.0, 1.5] {
        assert_eq!(
            g.coefficient(2.0, e_norm, 1.0, 1.0).unwrap_err(),
            ControlError::BarrierExceeded {
                t: 2.0,
                channel: 0,
                norm_e: e_norm,
                limit: 1.0
            }
        );
    }
    let below = 1.0 - f64::EPSILON;
    assert!(g.coefficient(2.0, below, 1.0, 1.0).unwrap() > 1e13);
    assert!(matches!(
        g.coefficient(2.0, f64::NAN, 1.0, 1.0),
        Err(ControlError::NonFinite {
            what: "barrier error e",
            ..
        })
    ));
    // A NaN next to a zero is seen per component (a norm built on `amax` could hide it).
    let c = ctx(V::zeros(), V::new(0.0, f64::NAN), 1.0, 1.0);
    assert!(matches!(
        GainLaw::<f64, 2>::gain(&g, &c, &()),
        Err(ControlError::NonFinite {
            what: "barrier error e",
            ..
        })
    ));
    let c = ctx(V::zeros(), V::new(0.6, 0.8), 1.0, 1.0);
    assert!(matches!(
        GainLaw::<f64, 2>::gain(&g, &c, &()),
        Err(ControlError::BarrierExceeded { .. })
    ));
}

#[test]
fn obeid_switches_once_at_half_its_barrier_and_stays_switched() {
    let eps = V::new(0.08, 0.03);
    let g = ObeidGain::new(12.2, V::new(15.0, 10.0), eps, V::new(17.0, 9.0)).unwrap();
    assert_eq!(
        (g.gbar(), g.gamma0(), g.eps(), g.f()),
        (12.2, V::new(15.0, 10.0), eps, V::new(17.0, 9.0))
    );
    let s0 = g.initial_state();
    assert_eq!(s0.gamma, V::new(15.0, 10.0));
    assert_eq!((s0.switched, s0.switched_count()), ([false, false], 0));
    // |s_0| = eps_0 / 2 exactly switches channel 0; |s_1| just above eps_1 / 2 does not.
    let at = ctx(V::zeros(), V::new(-0.04, 0.015 + 1e-12), 1.0, 1.0);
    let s1 = g.update(&at, &s0);
    assert_eq!((s1.switched, s1.switched_count()), ([true, false], 1));
    assert_eq!(s1.gamma, s0.gamma);
    // Far from the surface again: channel 0 keeps its barrier phase (one-shot).
    let far = ctx(V::zeros(), V::new(0.07, 0.5), 1.0, 1.0);
    assert_eq!(g.update(&far, &s1).switched, [true, false]);
    let both = g.update(&ctx(V::zeros(), V::new(0.5, 0.0), 1.0, 1.0), &s1);
    assert_eq!((both.switched, both.switched_count()), ([true, true], 2));
    // In its barrier phase, a channel at its barrier is refused with the channel's index.
    let e = g
        .gain(&ctx(V::zeros(), V::new(0.0, -0.03), 1.0, 1.0), &both)
        .unwrap_err();
    assert_eq!(
        e,
        ControlError::BarrierExceeded {
            t: 0.5,
            channel: 1,
            norm_e: 0.03,
            limit: 0.03
        }
    );
    assert!(matches!(
        g.gain(&ctx(V::zeros(), V::new(f64::NAN, 0.0), 1.0, 1.0), &both),
        Err(ControlError::NonFinite {
            what: "sliding variable s",
            ..
        })
    ));
    // In the reaching phase a channel has no barrier: any |s_a| gives K_a = gamma_a.
    assert_eq!(
        g.gain(&ctx(V::zeros(), V::new(5.0, 5.0), 1.0, 1.0), &s0)
            .unwrap(),
        Gain::PerChannel(V::new(15.0, 10.0))
    );
}

#[test]
fn the_obeid_state_integrates_gamma_and_carries_the_switch() {
    let a = ObeidState {
        gamma: V::new(1.0, 2.0),
        switched: [true, false],
    };
    let d = ObeidState {
        gamma: V::new(3.0, -4.0),
        switched: [false, true],
    };
    let next = a.axpy(0.5, &d);
    assert_eq!(next.gamma, V::new(2.5, 0.0));
    assert_eq!(next.switched, a.switched);
    assert!(a.is_finite());
    assert!(!ObeidState {
        gamma: V::new(1.0, f64::INFINITY),
        ..a
    }
    .is_finite());
    // The error estimate is gamma's: the switch flags carry no error.
    let (mut acc, mut acc_v) = ((0.0, 0), (0.0, 0));
    a.accumulate_error(&d, &next, 1e-6, 1e-3, &mut acc);
    a.gamma
        .accumulate_error(&d.gamma, &next.gamma, 1e-6, 1e-3, &mut acc_v);
    assert_eq!(acc, acc_v);
    assert_eq!(acc.1, 2);
}

#[test]
fn a_constant_gain_is_its_diagonal() {
    let k = V::new(0.1, 0.16);
    let g = ConstantGain::new(k).unwrap();
    assert_eq!(g.k(), k);
    let c = ctx(V::new(1.0, 1.0), V::new(1.0, 1.0), 3.0, 2.0);
    assert_eq!(
        GainLaw::<f64, 2>::gain(&g, &c, &()).unwrap(),
        Gain::PerChannel(k)
    );
}

/// A law that uses every default of [`GainLaw`] and forms a fixed gain: no transition, every
/// step and state accepted.
#[derive(Debug, Clone, Copy)]
struct Fixed(Gain<f64, 2>);

impl GainLaw<f64, 2> for Fixed {
    type State = f64;
    type Error = ControlError;
    fn initial_state(&self) -> f64 {
        -7.0
    }
    fn gain(&self, _c: &GainContext<f64, 2>, _s: &f64) -> Result<Gain<f64, 2>, ControlError> {
        Ok(self.0)
    }
    fn state_derivative(&self, _c: &GainContext<f64, 2>, _s: &f64) -> f64 {
        0.0
    }
}

#[test]
fn the_trait_defaults_take_no_transition_and_refuse_nothing() {
    let law = Fixed(Gain::Scalar(1.0));
    let c = ctx(V::new(1.0, 1.0), V::new(1.0, 1.0), 3.0, 2.0);
    assert_eq!(law.update(&c, &-7.0), -7.0);
    assert_eq!(law.update(&c, &2.5), 2.5);
    assert!(law.check_step(1e9).is_ok());
    assert!(law.check_state(0.0, &-7.0).is_ok());
}

/// The controller refuses a gain that is not finite or negative (a robust term with `K < 0`
/// pushes away from the surface), whatever law formed it, and accepts `K = 0`.
#[test]
fn the_controller_refuses_a_negative_or_non_finite_gain() {
    let model = FnModel::new(|_x: &V| Matrix2::identity(), |x: &V| x.norm(), 1.0).unwrap();
    let x = V::new(0.1, -0.05);
    let run = |k: Gain<f64, 2>| {
        let law = Controller::builder(model, IdentityMap)
            .surface(PiSurface::new(V::repeat(0.2), 1.0).unwrap())
            .gain(Fixed(k))
            .switching(Saturation::new(0.1).unwrap())
            .build()
            .unwrap();
        let s = law.initial_state(0.0, &x).unwrap();
        law.evaluate(0.0, &x, &s).map(|ev| ev.signals.gain)
    };
    for ok in [
        Gain::Scalar(0.0),
        Gain::Scalar(2.0),
        Gain::PerChannel(V::new(0.0, 1.0)),
    ] {
        assert_eq!(run(ok).unwrap(), ok);
    }
    for bad in [
        Gain::Scalar(-1.0),
        Gain::PerChannel(V::new(1.0, -1e-9)),
        Gain::NormProportional(-2.0),
    ] {
        let e = run(bad).unwrap_err();
        assert!(
            matches!(
                e,
                ControlError::InadmissibleState {
                    what: "gain K",
                    rule: ">= 0",
                    ..
                }
            ),
            "{bad:?}: {e:?}"
        );
    }
    for bad in [
        Gain::Scalar(f64::INFINITY),
        Gain::Scalar(f64::NAN),
        Gain::PerChannel(V::new(1.0, f64::INFINITY)),
    ] {
        let e = run(bad).unwrap_err();
        assert!(
            matches!(e, ControlError::NonFinite { what: "gain K", .. }),
            "{bad:?}: {e:?}"
        );
    }
}
