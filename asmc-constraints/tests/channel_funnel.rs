//! The per-channel funnel (issue 15, item 4): its map contract (inverse pair, Jacobian and
//! time derivative equal to the derivatives, monotone, origin, `J g = 2 p`), its shapes, its
//! agreement with the shared-shape `FunnelMap` in the half form, PLASMC's `G = 1/J`.

use asmc_constraints::{BarrierForm, ChannelFunnel, ConstraintMap, FunnelMap};
use asmc_core::ControlError;
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

fn shapes() -> impl Strategy<Value = (Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    let v = |lo: f64, hi: f64| (lo..hi, lo..hi, lo..hi).prop_map(|(a, b, c)| Vector3::new(a, b, c));
    (v(0.05, 3.0), v(0.05, 3.0), v(0.0, 2.0))
}

fn form() -> impl Strategy<Value = BarrierForm> {
    prop_oneof![Just(BarrierForm::Full), Just(BarrierForm::Half)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn the_map_contract_holds(
        (p0, pinf, gamma) in shapes(), form in form(),
        s in (-0.999f64..0.999, -0.999f64..0.999, -0.999f64..0.999), t in 0.0f64..10.0,
    ) {
        let f = ChannelFunnel::new(p0, pinf, gamma, form).unwrap();
        let p = f.p(t);
        let x = Vector3::new(s.0, s.1, s.2).component_mul(&p);
        let zeta = f.to_unconstrained(&x, t).unwrap();
        let back = f.to_constrained(&zeta, t);
        prop_assert!((back - x).amax() <= 1e-13 * p.amax(), "{back} vs {x}");
        // zeta = c ln((1 + S)/(1 - S)).
        let c = form.scale::<f64>();
        for k in 0..3 {
            let sk = x[k] / p[k];
            let z = c * ((1.0 + sk) / (1.0 - sk)).ln();
            prop_assert!((zeta[k] - z).abs() <= 1e-9 * z.abs().max(1.0));
        }
        // Jacobian = central difference of to_constrained; monotone; J g = 2 p.
        let jac = f.jacobian(&zeta, t);
        let g = f.uncertainty_gain(&zeta, t);
        for k in 0..3 {
            let h = 1e-6 * zeta[k].abs().max(1.0);
            let mut zp = zeta; zp[k] += h;
            let mut zm = zeta; zm[k] -= h;
            let num = (f.to_constrained(&zp, t)[k] - f.to_constrained(&zm, t)[k]) / (2.0 * h);
            prop_assert!(jac[k] > 0.0 && jac[k].is_finite());
            prop_assert!((jac[k] - num).abs() <= 1e-6 * jac[k].max(1e-3), "J {} vs {}", jac[k], num);
            prop_assert!((jac[k] * g[k] - 2.0 * p[k]).abs() <= 1e-9 * p[k]);
        }
        // Time derivative at fixed zeta = central difference in t = S p'.
        let dt = 1e-6;
        let num = (f.to_constrained(&zeta, t + dt) - f.to_constrained(&zeta, (t - dt).max(0.0))) / (t + dt - (t - dt).max(0.0));
        let td = f.time_derivative(&zeta, t);
        prop_assert!((td - num).amax() <= 1e-6 * td.amax().max(1e-3), "{td} vs {num}");
        prop_assert!((td - x.component_div(&p).component_mul(&f.p_dot(t))).amax() <= 1e-12 * td.amax().max(1.0));
        prop_assert_eq!(f.origin(t), Vector3::zeros());
        prop_assert_eq!(f.to_constrained(&Vector3::zeros(), t), Vector3::zeros());
    }

    /// `p(t) = (p0 - pinf) e^{-gamma t} + pinf` per channel, and `p_dot` is its derivative.
    #[test]
    fn each_channel_has_its_own_exponential_shape((p0, pinf, gamma) in shapes(), t in 0.0f64..10.0) {
        let f = ChannelFunnel::log_barrier(p0, pinf, gamma).unwrap();
        for k in 0..3 {
            let expect = (p0[k] - pinf[k]) * (-gamma[k] * t).exp() + pinf[k];
            prop_assert!((f.p(t)[k] - expect).abs() <= 1e-15 * expect.max(1.0));
            prop_assert_eq!(f.p(0.0)[k], p0[k]);
            let h = 1e-6;
            let num = (f.p(t + h)[k] - f.p(t)[k].min(f64::INFINITY) ) / h;
            prop_assert!((f.p_dot(t)[k] - num).abs() <= 1e-5 * (gamma[k] * (p0[k] - pinf[k]).abs()).max(1e-3));
        }
        let (lo, hi) = f.bounds(t).unwrap();
        prop_assert_eq!(hi, f.p(t));
        prop_assert_eq!(lo, -f.p(t));
    }

    /// With one shape for all channels the half form is FunnelMap::symmetric: the same
    /// transformation, inverse, Jacobian and gain, to rounding (the walls are formed as
    /// `p0 E + pinf (1 - E)` here, `(rho0 - rho_inf) E + rho_inf` there).
    #[test]
    fn the_half_form_with_one_shape_is_the_symmetric_funnel_map(
        rho0 in 0.2f64..3.0, ratio in 0.01f64..1.0, l in 0.0f64..2.0,
        s in (-0.999f64..0.999, -0.999f64..0.999), t in 0.0f64..10.0,
    ) {
        let rho_inf = rho0 * ratio;
        let a = FunnelMap::<f64, 2>::symmetric(rho0, rho_inf, l).unwrap();
        let b = ChannelFunnel::new(Vector2::repeat(rho0), Vector2::repeat(rho_inf), Vector2::repeat(l), BarrierForm::Half).unwrap();
        let x = Vector2::new(s.0, s.1) * a.rho(t);
        let za = a.to_unconstrained(&x, t).unwrap();
        let close = |u: Vector2<f64>, v: Vector2<f64>| (u - v).amax() <= 1e-12 * u.amax().max(1e-12);
        prop_assert!(close(za, b.to_unconstrained(&x, t).unwrap()));
        prop_assert!(close(a.to_constrained(&za, t), b.to_constrained(&za, t)));
        prop_assert!(close(a.jacobian(&za, t), b.jacobian(&za, t)));
        prop_assert!(close(a.uncertainty_gain(&za, t), b.uncertainty_gain(&za, t)));
        // FunnelMap forms -l (1 - rho_inf/rho) x, this map x p'/p: equal to l |x| eps.
        let (ta, tb) = (a.time_derivative(&za, t), b.time_derivative(&za, t));
        prop_assert!((ta - tb).amax() <= 1e-14 * l * x.amax() + 1e-300, "{ta} vs {tb}");
    }
}

/// PLASMC's `G = (e^zeta + 1)^2 / (2 e^zeta p)` is `1/J` of the full form.
#[test]
fn plasmc_g_is_the_inverse_jacobian_of_the_full_form() {
    let f = ChannelFunnel::log_barrier(
        Vector3::new(1.0, 0.7, 0.4),
        Vector3::new(0.1, 0.2, 0.3),
        Vector3::new(1.0, 0.3, 0.0),
    )
    .unwrap();
    for k in 0..40 {
        let t = 0.25 * k as f64;
        let zeta = Vector3::new(
            -6.0 + 0.3 * k as f64,
            0.1 * k as f64 - 2.0,
            3.0 - 0.2 * k as f64,
        );
        let p = f.p(t);
        let jac = f.jacobian(&zeta, t);
        for i in 0..3 {
            let g = (zeta[i].exp() + 1.0).powi(2) / (2.0 * zeta[i].exp() * p[i]);
            assert!(
                (g * jac[i] - 1.0).abs() < 1e-12,
                "t {t} zeta {} : G J = {}",
                zeta[i],
                g * jac[i]
            );
        }
    }
}

/// On or beyond a wall is the typed error with the wall's values; a state a few ulps inside a
/// wall round-trips.
#[test]
fn walls_are_refused_and_near_wall_states_round_trip() {
    let f = ChannelFunnel::log_barrier(
        Vector2::new(1.0, 0.5),
        Vector2::new(0.1, 0.05),
        Vector2::new(1.0, 2.0),
    )
    .unwrap();
    let t = 1.5;
    let p = f.p(t);
    for x in [
        Vector2::new(p[0], 0.0),
        Vector2::new(0.0, -p[1]),
        Vector2::new(0.0, 2.0 * p[1]),
        Vector2::new(f64::NAN, 0.0),
    ] {
        match f.to_unconstrained(&x, t) {
            Err(ControlError::OutsideConstraint {
                component,
                lower,
                upper,
                ..
            }) => {
                assert_eq!(upper, p[component]);
                assert_eq!(lower, -p[component]);
            }
            other => panic!("{x}: {other:?}"),
        }
    }
    let near = Vector2::new(
        p[0] * (1.0 - 4.0 * f64::EPSILON),
        -p[1] * (1.0 - 4.0 * f64::EPSILON),
    );
    let z = f.to_unconstrained(&near, t).unwrap();
    assert!(z[0] > 30.0 && z[1] < -30.0);
    let back = f.to_constrained(&z, t);
    assert!(
        ((back - near).component_div(&p)).amax() < 1e-15,
        "{back} vs {near}"
    );
    assert!(f.jacobian(&z, t).iter().all(|j| *j > 0.0 && j.is_finite()));
    assert!(matches!(
        f.to_unconstrained(&Vector2::zeros(), f64::NAN),
        Err(ControlError::NonFinite { .. })
    ));
}

#[test]
fn bad_shapes_are_refused_by_name() {
    let ok = Vector2::repeat(1.0);
    let name =
        |r: Result<ChannelFunnel<f64, 2>, asmc_core::ParamError>| r.unwrap_err().name().to_string();
    assert_eq!(
        name(ChannelFunnel::log_barrier(Vector2::new(1.0, -1.0), ok, ok)),
        "p0[1]"
    );
    assert_eq!(
        name(ChannelFunnel::log_barrier(
            ok,
            Vector2::new(f64::INFINITY, 1.0),
            ok
        )),
        "p_inf[0]"
    );
    assert_eq!(
        name(ChannelFunnel::log_barrier(
            ok,
            ok,
            Vector2::new(0.0, f64::NAN)
        )),
        "gamma[1]"
    );
    // A widening funnel (p0 < pinf) is a valid shape.
    let w = ChannelFunnel::log_barrier(Vector2::repeat(0.1), ok, ok).unwrap();
    assert!(w.p(10.0)[0] > w.p(0.0)[0]);
}
