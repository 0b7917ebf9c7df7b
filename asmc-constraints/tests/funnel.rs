//! Tests of the prescribed-performance funnel map (references \[1\], \[31\]).
use asmc_constraints::{ConstraintMap, FunnelMap, FunnelSpec};
use asmc_core::ControlError;
use nalgebra::{SVector, Vector2};
use proptest::prelude::*;

fn paper_box(rho0: f64, rho_inf: f64, l: f64) -> FunnelMap<f64, 2> {
    FunnelMap::from_box(
        Vector2::new(-0.38, -0.47),
        Vector2::new(0.40, 0.11),
        rho0,
        rho_inf,
        l,
    )
    .unwrap()
}

/// A funnel from random scales and shape; `x` at fraction `f` in (-1, 1) of the way to a wall.
fn point(map: &FunnelMap<f64, 2>, t: f64, f: [f64; 2]) -> Vector2<f64> {
    let lo = map.lower(t);
    let up = map.upper(t);
    Vector2::from_fn(|k, _| {
        if f[k] >= 0.0 {
            f[k] * up[k]
        } else {
            -f[k] * lo[k]
        }
    })
}

fn any_funnel() -> impl Strategy<Value = FunnelMap<f64, 2>> {
    (
        0.05f64..2.0,
        0.05f64..2.0,
        0.05f64..2.0,
        0.05f64..2.0,
        0.01f64..1.0,
        1.0f64..20.0,
        0.0f64..2.0,
    )
        .prop_map(|(a0, a1, b0, b1, rho_inf, ratio, l)| {
            FunnelMap::new(
                Vector2::new(a0, a1),
                Vector2::new(b0, b1),
                rho_inf * ratio,
                rho_inf,
                l,
            )
            .unwrap()
        })
}

#[test]
fn origin_maps_to_zero_for_all_times() {
    let f = paper_box(1.0, 0.1, 0.2);
    for &t in &[0.0, 0.5, 3.0, 10.0, 100.0] {
        assert_eq!(f.origin(t), Vector2::zeros());
        assert_eq!(
            f.to_unconstrained(&Vector2::zeros(), t).unwrap(),
            Vector2::zeros()
        );
        assert_eq!(f.to_constrained(&Vector2::zeros(), t), Vector2::zeros());
    }
}

#[test]
fn funnel_shape_and_walls() {
    let f = paper_box(1.0, 0.1, 0.2);
    assert_eq!(f.rho(0.0), 1.0);
    assert!((f.rho(5.0) - (0.9 * (-1.0f64).exp() + 0.1)).abs() < 1e-15);
    assert!((f.rho(1e4) - 0.1).abs() < 1e-15);
    assert!((f.lower(0.0) - Vector2::new(-0.38, -0.47)).amax() < 1e-15);
    assert!((f.upper(1e4) - Vector2::new(0.040, 0.011)).amax() < 1e-15);
    // rho_dot = -l (rho - rho_inf) and matches a finite difference.
    let h = 1e-6;
    let fd = (f.rho(2.0 + h) - f.rho(2.0 - h)) / (2.0 * h);
    assert!((f.rho_dot(2.0) - fd).abs() < 1e-9);
    assert!((f.rho_dot(2.0) + 0.2 * (f.rho(2.0) - 0.1)).abs() < 1e-15);
}

#[test]
fn symmetric_case_is_the_template_of_ref_1() {
    // eps = 0.5 ln((1 + xi)/(1 - xi)), Q = q/rho, q = 1/((1 + xi)(1 - xi)).
    let f = FunnelMap::<f64, 2>::symmetric(1.0, 0.1, 0.2).unwrap();
    for &t in &[0.0, 1.0, 7.0] {
        let rho = f.rho(t);
        for &xi in &[-0.99, -0.5, -1e-6, 0.0, 0.3, 0.9, 0.999] {
            let x = Vector2::new(xi * rho, -xi * rho);
            let eps = f.to_unconstrained(&x, t).unwrap();
            let want = 0.5 * ((1.0 + xi) / (1.0 - xi)).ln();
            assert!((eps[0] - want).abs() <= 1e-12 * (1.0 + want.abs()), "{xi}");
            assert!((eps[1] + want).abs() <= 1e-12 * (1.0 + want.abs()));
            let q = f.gradient(&x, t).unwrap();
            let want_q = 1.0 / ((1.0 + xi) * (1.0 - xi)) / rho;
            assert!((q[0] - want_q).abs() <= 1e-12 * want_q);
            // The Jacobian is the inverse of the gradient.
            let j = f.jacobian(&eps, t);
            assert!((j[0] * q[0] - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn asymmetric_small_error_uses_the_harmonic_mean_of_the_walls() {
    let f = paper_box(1.0, 0.1, 0.2);
    // eps = x/rho_h + O(x^2): at x = 1e-12 the relative second-order term is ~1e-12, so a
    // cancelling evaluation of ln(1 + x/a) (relative error ~1e-4 here) would fail.
    let x = Vector2::new(1e-12, -1e-12);
    let eps = f.to_unconstrained(&x, 0.0).unwrap();
    let rho_h = |a: f64, b: f64| 2.0 * a * b / (a + b);
    let want = Vector2::new(1e-12 / rho_h(0.38, 0.40), -1e-12 / rho_h(0.47, 0.11));
    assert!(
        ((eps - want).component_div(&want)).amax() < 1e-11,
        "{eps:?} {want:?}"
    );
    // The Jacobian at the origin is rho_h.
    let j = f.jacobian(&Vector2::zeros(), 0.0);
    assert!((j[0] - rho_h(0.38, 0.40)).abs() < 1e-15);
    assert!((j[1] - rho_h(0.47, 0.11)).abs() < 1e-15);
}

#[test]
fn near_the_walls_states_round_trip_and_stay_inside() {
    for f in [paper_box(1.0, 0.1, 0.2), paper_box(0.5, 0.25, 0.5)] {
        for &t in &[0.0, 2.0, 40.0] {
            let lo = f.lower(t);
            let up = f.upper(t);
            for k in 0..2 {
                for ulps in 1..6u32 {
                    for wall in [up[k], lo[k]] {
                        // `ulps` representable steps inward from the wall (decrementing the bits
                        // moves toward zero for either sign).
                        let v = f64::from_bits(wall.to_bits() - u64::from(ulps));
                        let mut x = Vector2::zeros();
                        x[k] = v;
                        let eps = f.to_unconstrained(&x, t).unwrap();
                        assert!(eps[k].is_finite() && eps[k].abs() > 10.0, "{eps:?}");
                        let back = f.to_constrained(&eps, t);
                        assert_eq!(back[k], v, "t {t} k {k} ulps {ulps} wall {wall}");
                        assert!(f.contains(&back, t));
                        let j = f.jacobian(&eps, t);
                        let q = f.gradient(&x, t).unwrap();
                        assert!(j[k] > 0.0 && q[k].is_finite());
                        assert!((j[k] * q[k] - 1.0).abs() < 1e-6, "{} {}", j[k], q[k]);
                        assert!(f.uncertainty_gain(&eps, t)[k].is_finite());
                    }
                }
            }
        }
    }
}

#[test]
fn near_the_walls_in_f32() {
    let f = FunnelMap::<f32, 2>::from_box(
        Vector2::new(-0.38, -0.47),
        Vector2::new(0.40, 0.11),
        1.0,
        0.1,
        0.2,
    )
    .unwrap();
    let t = 3.0f32;
    let up = f.upper(t);
    let v = f32::from_bits(up[1].to_bits() - 2);
    let x = Vector2::new(0.0f32, v);
    let eps = f.to_unconstrained(&x, t).unwrap();
    assert!(eps[1].is_finite());
    assert_eq!(f.to_constrained(&eps, t)[1], v);
    assert!(f.to_unconstrained(&Vector2::new(0.0, up[1]), t).is_err());
}

#[test]
fn on_or_outside_the_funnel_is_a_typed_error() {
    let f = paper_box(1.0, 0.1, 0.2);
    let t = 5.0;
    let up = f.upper(t);
    let lo = f.lower(t);
    for (k, v) in [(0, up[0]), (1, lo[1]), (0, 1.0), (1, -1.0), (0, f64::NAN)] {
        let mut x = Vector2::zeros();
        x[k] = v;
        match f.to_unconstrained(&x, t) {
            Err(ControlError::OutsideConstraint {
                t: te,
                component,
                lower,
                upper,
                ..
            }) => {
                assert_eq!(te, t);
                assert_eq!(component, k);
                assert_eq!(lower, lo[k]);
                assert_eq!(upper, up[k]);
            }
            other => panic!("expected OutsideConstraint, got {other:?}"),
        }
        assert!(!f.contains(&x, t));
        assert!(f.gradient(&x, t).is_err());
    }
    // A non-finite time is a typed error too.
    assert!(matches!(
        f.to_unconstrained(&Vector2::zeros(), f64::NAN),
        Err(ControlError::NonFinite { .. })
    ));
}

#[test]
fn the_funnel_shrinks_past_a_fixed_state() {
    let f = paper_box(1.0, 0.1, 0.2);
    let x = Vector2::new(0.0, 0.05);
    assert!(f.contains(&x, 0.0));
    // Upper v wall: 0.11 (0.9 e^{-0.2 t} + 0.1) = 0.05 at t = 5 ln(0.9/(0.05/0.11 - 0.1)).
    let t_cross = 5.0 * (0.9f64 / (0.05 / 0.11 - 0.1)).ln();
    assert!(f.contains(&x, t_cross - 1e-6));
    assert!(!f.contains(&x, t_cross + 1e-6));
}

#[test]
fn rejection_rules() {
    let s = Vector2::new(1.0, 1.0);
    let name = |r: Result<FunnelMap<f64, 2>, asmc_core::ParamError>| r.unwrap_err().name;
    assert_eq!(name(FunnelMap::new(s, s, 1.0, 0.0, 0.2)), "rho_inf");
    assert_eq!(name(FunnelMap::new(s, s, 1.0, -0.1, 0.2)), "rho_inf");
    assert_eq!(name(FunnelMap::new(s, s, 1.0, f64::NAN, 0.2)), "rho_inf");
    assert_eq!(name(FunnelMap::new(s, s, 1.0, 0.1, -1e-9)), "l");
    assert_eq!(name(FunnelMap::new(s, s, 1.0, 0.1, f64::INFINITY)), "l");
    assert_eq!(name(FunnelMap::new(s, s, 0.0999, 0.1, 0.2)), "rho(0)");
    assert_eq!(
        name(FunnelMap::new(s, s, f64::INFINITY, 0.1, 0.2)),
        "rho(0)"
    );
    assert_eq!(
        name(FunnelMap::new(Vector2::new(1.0, 0.0), s, 1.0, 0.1, 0.2)),
        "c_lo[1]"
    );
    assert_eq!(
        name(FunnelMap::new(s, Vector2::new(-1.0, 1.0), 1.0, 0.1, 0.2)),
        "c_up[0]"
    );
    let d1 = Vector2::new(-0.38, -0.47);
    let d2 = Vector2::new(0.40, 0.11);
    assert_eq!(
        name(FunnelMap::from_box(
            Vector2::new(-0.38, 0.0),
            d2,
            1.0,
            0.1,
            0.2
        )),
        "delta1[1]"
    );
    assert_eq!(
        name(FunnelMap::from_box(
            d1,
            Vector2::new(-0.1, 0.11),
            1.0,
            0.1,
            0.2
        )),
        "delta2[0]"
    );
    assert_eq!(name(FunnelMap::from_box(d1, d2, 0.0, 0.1, 0.2)), "rho(0)");
    assert_eq!(name(FunnelMap::from_box(d1, d2, 0.05, 0.1, 0.2)), "rho(0)");
    // A constant funnel (l = 0, rho(0) = rho_inf) is allowed.
    let c = FunnelMap::new(s, s, 0.1, 0.1, 0.0).unwrap();
    assert_eq!(c.rho(50.0), 0.1);
    assert_eq!(
        c.time_derivative(&Vector2::new(0.3, -0.2), 1.0),
        Vector2::zeros()
    );
    // Error messages carry the rule.
    let e = FunnelMap::new(s, s, 1.0, 0.1, -2.0).unwrap_err();
    assert_eq!(e.to_string(), "invalid parameter `l` = -2: must be >= 0");
}

#[test]
fn initial_state_outside_the_funnel_is_rejected() {
    let f = paper_box(1.0, 0.1, 0.2);
    assert!(f.check_initial_state(&Vector2::new(0.3, 0.1), 0.0).is_ok());
    let e = f
        .check_initial_state(&Vector2::new(0.3, 0.12), 0.0)
        .unwrap_err();
    assert_eq!(e.name, "x0[1]");
    let e = f
        .check_initial_state(&Vector2::new(-0.38, 0.0), 0.0)
        .unwrap_err();
    assert_eq!(e.name, "x0[0]");
    // Inside at t0 = 0, outside when starting later in a shrunk funnel.
    assert!(f
        .check_initial_state(&Vector2::new(0.3, 0.1), 20.0)
        .is_err());
    assert_eq!(
        f.check_initial_state(&Vector2::zeros(), f64::NAN)
            .unwrap_err()
            .name,
        "t0"
    );
}

#[test]
fn spec_conversion_validates() {
    let f = paper_box(1.0, 0.1, 0.2);
    let spec: FunnelSpec<f64, 2> = f.into();
    assert_eq!(FunnelMap::try_from(spec).unwrap(), f);
    let bad = FunnelSpec {
        rho_inf: -1.0,
        ..spec
    };
    assert_eq!(FunnelMap::try_from(bad).unwrap_err().name, "rho_inf");
}

#[test]
fn works_in_higher_dimensions() {
    let f = FunnelMap::<f64, 3>::new(
        SVector::from([0.2, 1.0, 3.0]),
        SVector::from([0.5, 0.1, 3.0]),
        2.0,
        0.5,
        1.0,
    )
    .unwrap();
    let x = SVector::from([0.1, -0.9, 5.0]);
    let eps = f.to_unconstrained(&x, 0.0).unwrap();
    assert!((f.to_constrained(&eps, 0.0) - x).amax() < 1e-14);
}

proptest! {
    #[test]
    fn round_trip_x_eps_x(f in any_funnel(), t in 0.0f64..30.0, a in -0.999f64..0.999, b in -0.999f64..0.999) {
        let x = point(&f, t, [a, b]);
        let eps = f.to_unconstrained(&x, t).unwrap();
        let back = f.to_constrained(&eps, t);
        let w = f.upper(t) - f.lower(t);
        for k in 0..2 {
            prop_assert!((back[k] - x[k]).abs() <= 4.0 * f64::EPSILON * w[k], "{} vs {}", back[k], x[k]);
        }
    }

    #[test]
    fn round_trip_eps_x_eps(f in any_funnel(), t in 0.0f64..30.0, e0 in -12.0f64..12.0, e1 in -12.0f64..12.0) {
        let eps = Vector2::new(e0, e1);
        let x = f.to_constrained(&eps, t);
        prop_assert!(f.contains(&x, t));
        let back = f.to_unconstrained(&x, t).unwrap();
        // The conditioning of eps(x) grows like e^{2|eps|}: compare with what x can resolve.
        for k in 0..2 {
            let tol = 1e-13 * (1.0 + (2.0 * eps[k].abs()).exp());
            prop_assert!((back[k] - eps[k]).abs() <= tol, "{} vs {}", back[k], eps[k]);
        }
    }

    #[test]
    fn eps_is_increasing_in_x(f in any_funnel(), t in 0.0f64..30.0, a in -0.99f64..0.99, d in 1e-6f64..0.009) {
        let x1 = point(&f, t, [a, a]);
        let x2 = point(&f, t, [a + d, a + d]);
        let e1 = f.to_unconstrained(&x1, t).unwrap();
        let e2 = f.to_unconstrained(&x2, t).unwrap();
        prop_assert!(e2[0] > e1[0] && e2[1] > e1[1]);
    }

    #[test]
    fn jacobian_matches_finite_differences(f in any_funnel(), t in 0.0f64..30.0, e0 in -6.0f64..6.0, e1 in -6.0f64..6.0) {
        let eps = Vector2::new(e0, e1);
        let j = f.jacobian(&eps, t);
        let h = 1e-5;
        for k in 0..2 {
            let mut p = eps;
            let mut m = eps;
            p[k] += h;
            m[k] -= h;
            let fd = (f.to_constrained(&p, t)[k] - f.to_constrained(&m, t)[k]) / (2.0 * h);
            prop_assert!((j[k] - fd).abs() <= 1e-6 * j[k] + 1e-12, "{} vs {}", j[k], fd);
            // and the other component does not move (componentwise map)
            let o = 1 - k;
            prop_assert_eq!(f.to_constrained(&p, t)[o], f.to_constrained(&eps, t)[o]);
        }
        // g = (a + b)/J
        let g = f.uncertainty_gain(&eps, t);
        let w = f.upper(t) - f.lower(t);
        for k in 0..2 {
            prop_assert!((g[k] * j[k] / w[k] - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn gradient_is_the_inverse_jacobian(f in any_funnel(), t in 0.0f64..30.0, a in -0.999f64..0.999, b in -0.999f64..0.999) {
        let x = point(&f, t, [a, b]);
        let eps = f.to_unconstrained(&x, t).unwrap();
        let q = f.gradient(&x, t).unwrap();
        let j = f.jacobian(&eps, t);
        for k in 0..2 {
            prop_assert!((q[k] * j[k] - 1.0).abs() < 1e-9, "{} {}", q[k], j[k]);
        }
    }

    #[test]
    fn time_derivative_matches_finite_differences(f in any_funnel(), t in 0.0f64..30.0, e0 in -6.0f64..6.0, e1 in -6.0f64..6.0) {
        let eps = Vector2::new(e0, e1);
        let d = f.time_derivative(&eps, t);
        let h = 1e-5;
        let tm = (t - h).max(0.0);
        let fd = (f.to_constrained(&eps, t + h) - f.to_constrained(&eps, tm)) / (t + h - tm);
        let scale = (f.upper(t) - f.lower(t)).amax() * f.l().max(1e-3);
        for k in 0..2 {
            prop_assert!((d[k] - fd[k]).abs() <= 1e-6 * scale, "{} vs {}", d[k], fd[k]);
        }
    }
}

proptest! {
    /// `from_box` is the box at `t = 0` whatever `rho(0)`, and shrinks to `rho_inf / rho(0)` of
    /// it (the scales are the box's walls divided by `rho(0)`).
    #[test]
    fn from_box_is_the_box_at_t0_for_any_rho0(
        d1 in -2.0..-0.01f64, d2 in 0.01..2.0f64, rho0 in 0.2..5.0f64, frac in 0.01..0.99f64,
        l in 0.05..2.0f64,
    ) {
        let (lo, up) = (Vector2::new(d1, -0.47), Vector2::new(0.40, d2));
        let f = FunnelMap::from_box(lo, up, rho0, frac * rho0, l).unwrap();
        let close = |a: Vector2<f64>, b: Vector2<f64>| (a - b).amax() <= 1e-12 * (1.0 + b.amax());
        prop_assert!(close(f.lower(0.0), lo), "{:?} vs {:?}", f.lower(0.0), lo);
        prop_assert!(close(f.upper(0.0), up), "{:?} vs {:?}", f.upper(0.0), up);
        prop_assert!(close(f.lower(1e3), lo * frac) && close(f.upper(1e3), up * frac));
    }
}
