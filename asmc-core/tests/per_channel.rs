//! Per-channel parts (issue 15, items 2-4): the gain context the controller fills (the map's
//! Jacobian, the regressor norm), the per-channel leakage gain, the per-channel saturation,
//! and their composition with a per-channel log-barrier funnel and a known drift checked in
//! closed form against PLASMC's optic-flow law written out from its equations.

mod common;
use asmc_constraints::{ChannelFunnel, ConstraintMap, IdentityMap};
use asmc_core::{
    Controller, ControllerParams, FeedbackController, FnModel, Gain, GainContext, GainLaw,
    InputMap, InputScaling, LeakageGain, PerChannelLeakageGain, PerChannelSaturation, PiSurface,
    Saturation, Switching, WithKnownDrift,
};
use nalgebra::{Matrix3, SMatrix, Vector1, Vector3};
use proptest::prelude::*;

/// A gain law that returns what the controller put in its context, to read it back.
#[derive(Debug, Clone, Copy)]
enum Probe {
    Jacobian,
    RegressorNorm,
}

impl GainLaw<f64, 3> for Probe {
    type State = ();
    type Error = asmc_core::ControlError;
    fn initial_state(&self) {}
    fn gain(&self, ctx: &GainContext<f64, 3>, _s: &()) -> Result<Gain<f64, 3>, Self::Error> {
        Ok(match self {
            Probe::Jacobian => Gain::PerChannel(ctx.jacobian),
            Probe::RegressorNorm => Gain::Scalar(ctx.regressor_norm),
        })
    }
    fn state_derivative(&self, _ctx: &GainContext<f64, 3>, _s: &()) {}
}

fn funnel() -> ChannelFunnel<f64, 3> {
    ChannelFunnel::log_barrier(
        Vector3::new(1.0, 0.8, 0.6),
        Vector3::new(0.1, 0.2, 0.05),
        Vector3::new(0.5, 1.0, 2.0),
    )
    .unwrap()
}

fn c_dyn(x: &Vector3<f64>, t: f64) -> Vector3<f64> {
    Vector3::new(
        0.3 * x[1] + (t).sin(),
        -0.2 * x[0] * x[2],
        0.1 * (2.0 * t).cos(),
    )
}

fn minus_identity(_x: &Vector3<f64>) -> Matrix3<f64> {
    -Matrix3::identity()
}

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(common::case_count(256)))]

    /// The controller fills the context with the map's Jacobian at zeta and
    /// `||Theta||_F = sqrt(||a_k - partial_t x + J drift||^2 + N)`.
    #[test]
    fn the_controller_fills_the_jacobian_and_the_regressor_norm(
        s in vec3(), integral in vec3(), t in 0.0f64..5.0,
    ) {
        let f = funnel();
        let x = s.component_mul(&f.p(t)) * 0.95;
        let model = WithKnownDrift::new(
            FnModel::new(minus_identity, |_x: &Vector3<f64>| 0.0, 1.0).unwrap(), c_dyn);
        let omega = Vector3::new(0.5, 0.7, 0.9);
        let build = |probe| Controller::builder(model, f)
            .surface(PiSurface::new(omega, 1.0).unwrap())
            .gain(probe)
            .switching(Saturation::new(0.1).unwrap())
            .build()
            .unwrap();
        let jac_law = build(Probe::Jacobian);
        let mut st = jac_law.initial_state(t, &x).unwrap();
        st.surface = integral;
        let ev = jac_law.evaluate(t, &x, &st).unwrap();
        let zeta = f.to_unconstrained(&x, t).unwrap();
        let jac = f.jacobian(&zeta, t);
        prop_assert_eq!(ev.signals.gain, Gain::PerChannel(jac));
        let ev = build(Probe::RegressorNorm).evaluate(t, &x, &st).unwrap();
        let w = c_dyn(&x, t) - f.time_derivative(&zeta, t) + jac.component_mul(&omega.component_mul(&zeta));
        let expected = (w.norm_squared() + 3.0).sqrt();
        match ev.signals.gain {
            Gain::Scalar(r) => prop_assert!((r - expected).abs() <= 1e-12 * expected, "{r} vs {expected}"),
            g => prop_assert!(false, "{g:?}"),
        }
        // With the inverse input map, v enters x through 1/J: the context carries 1/J and
        // forms w with it.
        let inverse = |probe| build(probe)
            .with_params(ControllerParams::new().with_input_map(InputMap::InverseJacobian))
            .unwrap();
        let inv = jac.map(|j| 1.0 / j);
        prop_assert_eq!(inverse(Probe::Jacobian).evaluate(t, &x, &st).unwrap().signals.gain, Gain::PerChannel(inv));
        let w = c_dyn(&x, t) - f.time_derivative(&zeta, t) + inv.component_mul(&omega.component_mul(&zeta));
        let expected = (w.norm_squared() + 3.0).sqrt();
        match inverse(Probe::RegressorNorm).evaluate(t, &x, &st).unwrap().signals.gain {
            Gain::Scalar(r) => prop_assert!((r - expected).abs() <= 1e-12 * expected, "{r} vs {expected}"),
            g => prop_assert!(false, "{g:?}"),
        }
    }

    /// PLASMC's optic-flow law, written out from its equations, is the composition
    /// (log-barrier funnel, PI surface, per-channel leakage gain, per-channel saturation,
    /// known drift, Phi = -I): the command and the gain's rate agree in closed form.
    #[test]
    fn plasmc_inner_stage_is_the_composition_of_the_parts(
        s in vec3(), integral in vec3(), kappa in (0.01f64..3.0, 0.01f64..3.0, 0.01f64..3.0),
        t in 0.0f64..5.0,
    ) {
        let f = funnel();
        let e_flow = s.component_mul(&f.p(t)) * 0.97;
        let kappa = Vector3::new(kappa.0, kappa.1, kappa.2);
        let (omega, gamma) = (Vector3::new(0.5, 0.7, 0.9), Vector3::new(2.0, 1.5, 3.0));
        let (n_rate, p_leak, widths) = (Vector3::new(1.0, 2.0, 0.5), Vector3::new(0.1, 0.05, 0.2), Vector3::new(0.1, 0.2, 0.3));
        let model = WithKnownDrift::new(
            FnModel::new(minus_identity, |_x: &Vector3<f64>| 0.0, 1.0).unwrap(), c_dyn);
        let law = Controller::builder(model, f)
            .surface(PiSurface::new(omega, 1.0).unwrap())
            .gain(PerChannelLeakageGain::new(n_rate, p_leak, Vector3::repeat(0.5)).unwrap())
            .switching(PerChannelSaturation::new(widths).unwrap())
            .params(ControllerParams::new()
                .with_gamma(Matrix3::from_diagonal(&gamma))
                .with_scaling(InputScaling::Unit))
            .build()
            .unwrap();
        let mut st = law.initial_state(t, &e_flow).unwrap();
        st.surface = integral;
        st.gain = kappa;
        let ev = law.evaluate(t, &e_flow, &st).unwrap();

        // PLASMC, from its equations (the lab's visualControl_comparison.m, case 1).
        let (p, dp) = (f.p(t), f.p_dot(t));
        let sv = e_flow.component_div(&p);
        let zeta = sv.map(|v| ((1.0 + v) / (1.0 - v)).ln());
        let g = Vector3::from_fn(|k, _| (zeta[k].exp() + 1.0).powi(2) / (2.0 * zeta[k].exp() * p[k]));
        let sigma = zeta + omega.component_mul(&integral);
        let c = c_dyn(&e_flow, t);
        let col = -c + sv.component_mul(&dp) - (omega.component_mul(&zeta)).component_div(&g);
        let mut theta = SMatrix::<f64, 3, 4>::zeros();
        theta.set_column(0, &col);
        theta.fixed_view_mut::<3, 3>(0, 1).copy_from(&Matrix3::identity());
        let r = theta.norm();
        let sat = sigma.component_div(&widths).map(|v| v.clamp(-1.0, 1.0));
        let u_sw = -gamma.component_mul(&sigma) - sat.component_mul(&g).component_mul(&kappa) * r;
        let u_eq = g.component_mul(&col);
        let a_cmd = -(u_sw + u_eq).component_div(&g);
        let kappa_dot = Vector3::from_fn(|k, _| r * n_rate[k] * g[k] * sigma[k].abs() - n_rate[k] * p_leak[k] * kappa[k]);

        let scale = a_cmd.amax().max(1.0);
        prop_assert!((ev.u - a_cmd).amax() <= 1e-9 * scale, "u {} vs PLASMC {}", ev.u, a_cmd);
        let kscale = kappa_dot.amax().max(1.0);
        prop_assert!((ev.derivative.gain - kappa_dot).amax() <= 1e-9 * kscale,
            "kappa' {} vs PLASMC {}", ev.derivative.gain, kappa_dot);
    }

    /// Each channel's gain adapts on its own channel only, and the state stays positive under
    /// every Euler step that check_step allows.
    #[test]
    fn per_channel_gains_adapt_independently_and_stay_positive(
        sigma in vec3(), jac in (0.01f64..2.0, 0.01f64..2.0, 0.01f64..2.0), r in 1.8f64..50.0,
        k0 in (0.0f64..5.0, 0.0f64..5.0, 0.0f64..5.0), frac in 0.0f64..0.999,
    ) {
        let g = PerChannelLeakageGain::new(Vector3::new(1.0, 3.0, 0.5), Vector3::new(2.0, 0.5, 4.0), Vector3::repeat(0.1)).unwrap();
        let jac = Vector3::new(jac.0, jac.1, jac.2);
        let kbar = Vector3::new(k0.0, k0.1, k0.2);
        let ctx = GainContext::new(0.0, Vector3::zeros()).with_sigma(sigma).with_jacobian(jac).with_regressor_norm(r);
        let d = g.state_derivative(&ctx, &kbar);
        let mut other = sigma;
        other[1] += 0.5;
        let d2 = g.state_derivative(&ctx.with_sigma(other), &kbar);
        prop_assert_eq!(d[0], d2[0]);
        prop_assert_eq!(d[2], d2[2]);
        match g.gain(&ctx, &kbar).unwrap() {
            Gain::PerChannel(k) => for i in 0..3 {
                prop_assert!((k[i] - kbar[i] * r / jac[i]).abs() <= 1e-12 * k[i].max(1.0));
            },
            other => prop_assert!(false, "{other:?}"),
        }
        // The longest allowed step: rho eta dt < 1 for every channel.
        let dt = frac / 2.0; // max rho_k eta_k = 2
        prop_assert!(g.check_step(dt).is_ok());
        let next = kbar + d * dt;
        prop_assert!(g.check_state(0.0, &next).is_ok(), "{next}");
        prop_assert!(g.check_step(0.5).is_err());
    }

    /// The per-channel saturation is the componentwise clamp at each channel's width, for one
    /// channel it is the vector saturation, and the robust term with a per-channel gain is
    /// `K_k sat(e_k / eps_k)`.
    #[test]
    fn per_channel_saturation_is_the_componentwise_clamp(e in vec3(), w in (0.01f64..1.0, 0.01f64..1.0, 0.01f64..1.0), k in vec3()) {
        let w = Vector3::new(w.0, w.1, w.2);
        let s = PerChannelSaturation::new(w).unwrap();
        let sw = s.switch(&e);
        for i in 0..3 {
            let y = e[i] / w[i];
            prop_assert_eq!(sw[i], y.clamp(-1.0, 1.0));
        }
        let k = k.abs();
        prop_assert_eq!(s.apply(&Gain::PerChannel(k), &e), sw.component_mul(&k));
        let one = PerChannelSaturation::new(Vector1::new(w[0])).unwrap();
        let vector = Saturation::new(w[0]).unwrap();
        let e1 = Vector1::new(e[0]);
        prop_assert!((one.switch(&e1) - vector.switch(&e1)).amax() <= 1e-15);
    }
}

/// Over one channel, with `J = 1` and `r = h ||f||`, the per-channel gain is law (9)'s leakage
/// gain.
#[test]
fn one_channel_of_the_per_channel_gain_is_the_leakage_gain() {
    let scalar = LeakageGain::<f64>::new(0.025, 500.0, 0.01).unwrap();
    let per =
        PerChannelLeakageGain::new(Vector1::new(0.025), Vector1::new(500.0), Vector1::new(0.01))
            .unwrap();
    for (sig, h, fnorm, kb) in [
        (0.3f64, 1.0f64, 2.0f64, 0.01f64),
        (-0.7, 2.5, 0.4, 0.2),
        (0.0, 1.0, 1.0, 1.0),
    ] {
        let ctx = GainContext::new(0.0, Vector1::zeros())
            .with_sigma(Vector1::new(sig))
            .with_h(h)
            .with_f_norm(fnorm)
            .with_regressor_norm(h * fnorm);
        let Gain::Scalar(k) = GainLaw::<f64, 1>::gain(&scalar, &ctx, &kb).unwrap() else {
            panic!()
        };
        let Gain::PerChannel(kv) = per.gain(&ctx, &Vector1::new(kb)).unwrap() else {
            panic!()
        };
        assert!((k - kv[0]).abs() <= 1e-15 * k.max(1.0));
        let d: f64 = GainLaw::<f64, 1>::state_derivative(&scalar, &ctx, &kb);
        let dv = per.state_derivative(&ctx, &Vector1::new(kb));
        assert!((d - dv[0]).abs() <= 1e-12 * d.abs().max(1.0), "{d} vs {dv}");
    }
}

/// Bad parameters are refused by name and component.
#[test]
fn per_channel_parameters_are_checked() {
    let ok = Vector3::repeat(1.0);
    let e = PerChannelLeakageGain::new(ok, Vector3::new(1.0, 1.0, f64::NAN), ok).unwrap_err();
    assert_eq!(e.name(), "rho[2]");
    let e = PerChannelLeakageGain::new(ok, ok, Vector3::new(0.0, 1.0, 1.0)).unwrap_err();
    assert_eq!(e.name(), "Kbar(0)[0]");
    assert_eq!(
        PerChannelSaturation::new(Vector3::new(1.0, 0.0, 1.0))
            .unwrap_err()
            .name(),
        "eps[1]"
    );
    // A per-channel gain over the identity map: J = 1, r = sqrt(||drift||^2 + N).
    let model = FnModel::new(
        |_x: &Vector3<f64>| Matrix3::identity(),
        |_x: &Vector3<f64>| 0.0,
        1.0,
    )
    .unwrap();
    let law = Controller::builder(model, IdentityMap)
        .surface(PiSurface::new(Vector3::repeat(0.2), 1.0).unwrap())
        .gain(PerChannelLeakageGain::new(ok, ok, ok).unwrap())
        .switching(PerChannelSaturation::new(ok).unwrap())
        .build()
        .unwrap();
    let x = Vector3::new(0.1, 0.2, -0.3);
    let st = law.initial_state(0.0, &x).unwrap();
    let ev = law.evaluate(0.0, &x, &st).unwrap();
    let r = ((x * 0.2).norm_squared() + 3.0).sqrt();
    assert_eq!(ev.signals.gain, Gain::PerChannel(Vector3::repeat(r)));
}

/// A gain that declares it does not read the regressor norm (as the library's gains other
/// than the per-channel leakage gain do) and returns it as its gain.
#[derive(Debug, Clone, Copy)]
struct BlindProbe;

impl GainLaw<f64, 3> for BlindProbe {
    const USES_REGRESSOR_NORM: bool = false;
    type State = ();
    type Error = asmc_core::ControlError;
    fn initial_state(&self) {}
    fn gain(&self, ctx: &GainContext<f64, 3>, _s: &()) -> Result<Gain<f64, 3>, Self::Error> {
        Ok(Gain::Scalar(ctx.regressor_norm))
    }
    fn state_derivative(&self, _ctx: &GainContext<f64, 3>, _s: &()) {}
}

/// The controller forms the regressor norm only for a gain that reads it: the per-channel
/// leakage gain declares it does (and the default is to form it), the gains that ignore it
/// do not, and a gain that declares it does not sees NaN there (refused as a gain).
#[test]
fn the_regressor_norm_is_formed_only_for_a_gain_that_reads_it() {
    const {
        assert!(<PerChannelLeakageGain<f64, 3> as GainLaw<f64, 3>>::USES_REGRESSOR_NORM);
        assert!(<Probe as GainLaw<f64, 3>>::USES_REGRESSOR_NORM);
        assert!(!<LeakageGain<f64> as GainLaw<f64, 3>>::USES_REGRESSOR_NORM);
    }
    let law = Controller::builder(
        FnModel::new(minus_identity, |_x: &Vector3<f64>| 0.0, 1.0).unwrap(),
        IdentityMap,
    )
    .surface(PiSurface::new(Vector3::new(0.5, 0.7, 0.9), 1.0).unwrap())
    .gain(BlindProbe)
    .switching(Saturation::new(0.1).unwrap())
    .build()
    .unwrap();
    let x = Vector3::new(0.1, -0.2, 0.3);
    let st = law.initial_state(0.0, &x).unwrap();
    let err = law.evaluate(0.0, &x, &st).unwrap_err();
    assert!(
        matches!(
            err,
            asmc_core::ControlError::NonFinite { what: "gain K", .. }
        ),
        "{err:?}"
    );
}
