//! The control step's closed forms agree with the general computations they replace: the 2 x 2
//! regressor inverse and its square-root-free condition estimate against nalgebra's inverse and
//! `1 / (||Phi||_F ||Phi^{-1}||_F)`, with the same singularity rule; `[chi]^mu` by square roots
//! (`mu = 1/2, 3/4`) against `sig_pow`'s `powf`; the PI surface's `||Omega [chi]^mu||^2` from
//! `||Omega chi||^2` against the squared drift; the law (9) step's `u`, split into the part
//! without the gain and the robust term's, against the unsplit formula.

use asmc_core::model::invert_regressor;
use asmc_core::signals::sig_pow;
use asmc_core::{ControlError, PiSurface, SlidingSurface};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use proptest::prelude::*;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

/// Whether the closed form refuses `phi` at `rcond_min = 1e-8`.
fn refused(phi: &Matrix2<f64>) -> bool {
    match invert_regressor(0.0, phi, 1e-8) {
        Ok(_) => false,
        Err(ControlError::SingularRegressor { .. }) => true,
        Err(other) => panic!("unexpected {other:?}"),
    }
}

/// The general rule's condition estimate `1 / (||Phi||_F ||Phi^{-1}||_F)` (0 without an inverse).
fn general_rcond(phi: &Matrix2<f64>) -> f64 {
    phi.try_inverse()
        .map_or(0.0, |inv| 1.0 / (phi.norm() * inv.norm()))
}

/// Both rules decide alike, except within 1e-6 relative of the threshold: near it `det =
/// ad - bc` is a difference of terms about `1e8` times larger, so each estimate carries a
/// rounding error of about `1e-8` relative, and either side is right.
fn decided_alike(phi: &Matrix2<f64>) -> bool {
    let r = general_rcond(phi);
    rel(r, 1e-8) <= 1e-6 || refused(phi) == (r < 1e-8)
}

/// A sweep of `delta` across sixteen decades: both branches are taken, and decided alike.
#[test]
fn near_singular_sweep_takes_both_branches() {
    let (mut accepted, mut refused_count) = (0, 0);
    for k in 0..=32 {
        let delta = 10f64.powf(-(k as f64) / 2.0);
        for (u, v, e) in [
            ([1.0, 2.0], [0.5, -1.0], [0.3, -0.7, 0.9, 0.1]),
            ([-2.0, 0.1], [1.5, 2.5], [-0.2, 0.4, 0.6, -0.8]),
        ] {
            let phi = Matrix2::new(
                u[0] * v[0] + delta * e[0],
                u[0] * v[1] + delta * e[1],
                u[1] * v[0] + delta * e[2],
                u[1] * v[1] + delta * e[3],
            );
            assert!(decided_alike(&phi), "delta {delta}: {phi}");
            if refused(&phi) {
                refused_count += 1;
            } else {
                accepted += 1;
            }
        }
    }
    assert!(
        accepted >= 10 && refused_count >= 10,
        "{accepted} accepted, {refused_count} refused"
    );
}

proptest! {
    #[test]
    fn inverse_2x2_matches_the_general_inverse(m in prop::array::uniform4(-10f64..10.0)) {
        let phi = Matrix2::new(m[0], m[1], m[2], m[3]);
        let general = phi.try_inverse();
        let rcond_general = general.map(|inv| 1.0 / (phi.norm() * inv.norm()));
        match (invert_regressor(0.0, &phi, 1e-8), rcond_general) {
            (Ok(inv), Some(r)) => {
                prop_assert!(r >= 1e-8);
                let g = general.unwrap();
                let scale = g.amax();
                for k in 0..4 {
                    prop_assert!((inv[k] - g[k]).abs() <= 1e-12 * scale, "{} vs {}", inv, g);
                }
            }
            (Err(ControlError::SingularRegressor { rcond, .. }), r) => {
                // Refused: so is it by the general rule, up to rounding at the threshold.
                let r = r.unwrap_or(0.0);
                prop_assert!(r < 1e-8 * (1.0 + 1e-12), "refused with rcond {} (general {})", rcond, r);
                prop_assert!(rcond == 0.0 || rel(rcond, r) <= 1e-12, "rcond {} vs {}", rcond, r);
            }
            (other, r) => prop_assert!(false, "{:?} with general rcond {:?}", other, r),
        }
    }

    /// Near-singular regressors (rank one plus `delta E`, `delta` log-uniform over 1e-16..1), where
    /// the condition estimate straddles the threshold: the closed form decides as the general
    /// rule decides, up to rounding at the threshold.
    #[test]
    fn near_singular_2x2_is_decided_as_the_general_rule_decides(
        u in prop::array::uniform2(-3f64..3.0),
        v in prop::array::uniform2(-3f64..3.0),
        e in prop::array::uniform4(-1f64..1.0),
        log_delta in -16f64..0.0,
    ) {
        let delta = 10f64.powf(log_delta);
        let phi = Matrix2::new(
            u[0] * v[0] + delta * e[0],
            u[0] * v[1] + delta * e[1],
            u[1] * v[0] + delta * e[2],
            u[1] * v[1] + delta * e[3],
        );
        prop_assert!(decided_alike(&phi), "{} (general rcond {})", phi, general_rcond(&phi));
    }

    #[test]
    fn sqrt_powers_match_powf(c in prop::array::uniform2(-5f64..5.0), scale in -12i32..3) {
        let chi = Vector2::from(c) * 10f64.powi(scale);
        for mu in [0.5, 0.75] {
            let s = PiSurface::new(Vector2::new(0.2, 0.3), mu).unwrap();
            let (drift, rate) = s.drift_and_rate(&chi, &Vector2::zeros());
            let p = sig_pow(&chi, mu);
            for k in 0..2 {
                prop_assert!((rate[k] - p[k]).abs() <= 4.0 * f64::EPSILON * p.amax(), "mu {}: {} vs {}", mu, rate, p);
            }
            prop_assert_eq!(drift, s.omega().component_mul(&rate));
            prop_assert_eq!(s.state_derivative(&chi, &Vector2::zeros()), rate);
        }
    }
}

proptest! {
    /// `drift_rate_and_norm_squared` returns `drift_and_rate`'s drift and rate bit for bit, and
    /// a squared norm within a few ulps of the squared drift, over sixty decades of `chi` either
    /// side of 1 (where `||Omega chi||^2` over- or underflows, the drift is squared instead) and
    /// `Omega` over eight decades.
    #[test]
    fn drift_norm_squared_matches_the_squared_drift(
        c in prop::array::uniform3(-5f64..5.0),
        scale in -200i32..200,
        w in prop::array::uniform3(-4f64..4.0),
    ) {
        let chi = Vector3::from(c) * 10f64.powi(scale);
        let omega = Vector3::from(w).map(|e| 10f64.powf(e));
        for mu in [0.5, 0.75, 1.0, 0.6] {
            let s = PiSurface::new(omega, mu).unwrap();
            let (drift, rate) = s.drift_and_rate(&chi, &Vector3::zeros());
            let (d, r, sq) = s.drift_rate_and_norm_squared(&chi, &Vector3::zeros());
            prop_assert_eq!(d, drift);
            prop_assert_eq!(r, rate);
            let plain = drift.norm_squared();
            if mu == 1.0 || mu == 0.6 {
                prop_assert_eq!(sq, plain);
            } else if plain.is_finite() && plain >= f64::MIN_POSITIVE / f64::EPSILON {
                prop_assert!(rel(sq, plain) <= 8.0 * f64::EPSILON, "mu {}: {} vs {}", mu, sq, plain);
            } else {
                // The squared drift itself over- or underflows: so does the norm, alike.
                prop_assert!(sq == plain || rel(sq, plain) <= 8.0 * f64::EPSILON, "mu {}: {} vs {}", mu, sq, plain);
            }
        }
    }
}

/// At `chi = 0` the drift's squared norm is `0`; a non-finite `chi` gives a non-finite one.
#[test]
fn drift_norm_squared_is_zero_at_zero_and_keeps_non_finite_values_visible() {
    for mu in [0.5, 0.75] {
        let s = PiSurface::new(Vector3::new(0.2, 0.3, 0.4), mu).unwrap();
        let (_, _, sq) = s.drift_rate_and_norm_squared(&Vector3::zeros(), &Vector3::zeros());
        assert_eq!(sq, 0.0);
        for bad in [f64::NAN, f64::INFINITY] {
            let chi = Vector3::new(bad, 0.0, 1.0);
            let (_, _, sq) = s.drift_rate_and_norm_squared(&chi, &Vector3::zeros());
            assert!(!sq.is_finite(), "mu {mu}, {bad}: {sq}");
        }
    }
}

#[test]
fn singular_2x2_is_refused_with_rcond_zero_and_the_determinant() {
    let phi = Matrix2::new(1.0, 2.0, 2.0, 4.0);
    match invert_regressor(3.0, &phi, 1e-8) {
        Err(ControlError::SingularRegressor {
            t,
            det,
            rcond,
            rcond_min,
        }) => {
            assert_eq!((t, det, rcond, rcond_min), (3.0, 0.0, 0.0, 1e-8));
        }
        other => panic!("{other:?}"),
    }
    // Ill-conditioned, not singular: refused with its condition estimate.
    let phi = Matrix2::new(1.0, 1.0, 1.0, 1.0 + 1e-10);
    match invert_regressor(0.0, &phi, 1e-8) {
        Err(ControlError::SingularRegressor { rcond, .. }) => {
            assert!(rcond > 0.0 && rcond < 1e-8, "{rcond}");
        }
        other => panic!("{other:?}"),
    }
    // NaN entries: refused, never a NaN inverse.
    assert!(invert_regressor(0.0, &Matrix2::new(f64::NAN, 0.0, 0.0, 1.0), 1e-8).is_err());
    // Other sizes keep the general inverse.
    let inv = invert_regressor(0.0, &(Matrix3::identity() * 2.0), 1e-8).unwrap();
    assert_eq!(inv, Matrix3::identity() * 0.5);
}

#[test]
fn sqrt_powers_are_zero_at_zero_and_keep_non_finite_values_visible() {
    for mu in [0.5, 0.75] {
        let s = PiSurface::new(Vector3::new(0.2, 0.2, 0.2), mu).unwrap();
        assert_eq!(s.drift(&Vector3::zeros()), Vector3::zeros());
        let nan = s.state_derivative(&Vector3::new(f64::NAN, 0.0, 1.0), &Vector3::zeros());
        assert!(nan.iter().any(|v| v.is_nan()));
        let inf = s.state_derivative(&Vector3::new(f64::INFINITY, 0.0, 1.0), &Vector3::zeros());
        assert!(inf.iter().any(|v| !v.is_finite()));
    }
}

/// The law (9) step's `u`, formed as `u_rest - k b` (the controller splits off the robust
/// term so that the gain waits for nothing but a product), against the unsplit formula
/// `u = beta_lo^{-1} Phi^{-1} (J v)` from the step's own `v`, and that `v` against
/// `-Gamma e - K sat(e/eps) - Omega [chi]^mu` from the library's `sat` and drift. Bound, per
/// component: `16 eps` of the terms' magnitude `beta_lo^{-1} |Phi^{-1}| |J| (|Gamma e| +
/// |K sat| + |drift|)` (each side rounds about five times per term: the difference is a few
/// ulps of the largest term, however the terms cancel); `v` within `4 eps` of its terms.
mod affine_split {
    use asmc_constraints::LogisticBox;
    use asmc_core::model::invert_regressor;
    use asmc_core::signals::sat;
    use asmc_core::switching::Gain;
    use asmc_core::{
        leakage_law, ConstraintMap, FeedbackController, FnModel, LeakageLawParams, PiSurface,
        SlidingSurface,
    };
    use nalgebra::{Matrix2, Vector2};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn step_u_matches_the_unsplit_formula(
            lo in prop::array::uniform2(-2f64..-0.05),
            hi in prop::array::uniform2(0.05f64..2.0),
            at in prop::array::uniform2(0.001f64..0.999),
            m in prop::array::uniform4(-3f64..3.0),
            integral in prop::array::uniform2(-3f64..3.0),
            kbar in 0.0f64..50.0,
            alpha in 0.0f64..20.0,
            beta_lo in 0.05f64..5.0,
            eps in prop::sample::select(vec![1e-3, 0.1, 1.0, 10.0]),
            mu in prop::sample::select(vec![1.0, 0.75, 0.5, 0.6]),
        ) {
            let phi = Matrix2::new(m[0] + 4.0, m[1], m[2], m[3] - 4.0);
            let model = FnModel::new(move |_x: &Vector2<f64>| phi, move |_x: &Vector2<f64>| alpha, beta_lo).unwrap();
            let (lo, hi) = (Vector2::from(lo), Vector2::from(hi));
            let bx = LogisticBox::new(lo, hi).unwrap();
            let x = Vector2::new(lo[0] + at[0] * (hi[0] - lo[0]), lo[1] + at[1] * (hi[1] - lo[1]));
            let mut p = LeakageLawParams::paper().with_mu(mu);
            p.eps = eps;
            p.gamma = Matrix2::new(0.7, 0.2, 0.2, 0.3);
            let law = leakage_law(model, bx, &p).unwrap();
            let mut st = law.initial_state(0.0, &x).unwrap();
            st.surface = Vector2::from(integral);
            st.gain = kbar;
            let ev = law.evaluate(0.0, &x, &st).unwrap();
            let s = ev.signals;
            let Gain::Scalar(k) = s.gain else { panic!("a scalar gain") };
            // v from its terms.
            let drift = PiSurface::new(p.omega, mu).unwrap().drift(&s.chi);
            let linear = -(p.gamma * s.e);
            let robust = sat(&s.e, eps) * k;
            let v_plain = linear - robust - drift;
            let terms = linear.abs() + robust.abs() + drift.abs();
            for i in 0..2 {
                prop_assert!((s.v[i] - v_plain[i]).abs() <= 4.0 * f64::EPSILON * terms[i],
                    "v[{}]: {} vs {}", i, s.v[i], v_plain[i]);
            }
            // u from v, unsplit.
            let (_, jac, _) = bx.to_unconstrained_with_jacobian_and_gain(&x, 0.0).unwrap();
            let inv = invert_regressor(0.0, &phi, 1e-8).unwrap();
            let u_plain = inv * jac.component_mul(&s.v) / beta_lo;
            let size = inv.abs() * jac.abs().component_mul(&terms) / beta_lo;
            for i in 0..2 {
                prop_assert!((ev.u[i] - u_plain[i]).abs() <= 16.0 * f64::EPSILON * size[i],
                    "u[{}]: {} vs {} (terms {})", i, ev.u[i], u_plain[i], size[i]);
            }
        }
    }

    /// The split keeps `K sat(e/eps)` as a product of the gain with the bounded `sat(e/eps)`:
    /// with `eps = 1e-300` and an error below it, `K / eps` overflows (a split through
    /// `K * (1 / max(||e||, eps))` made `u` infinite and NaN there, and the step refused it),
    /// while `K sat(e/eps)` and `u` are finite.
    #[test]
    fn a_tiny_eps_below_the_error_keeps_u_finite() {
        let phi = Matrix2::new(4.0, 0.5, -0.3, -4.0);
        let model =
            FnModel::new(move |_x: &Vector2<f64>| phi, |_x: &Vector2<f64>| 0.0, 1.0).unwrap();
        let bx = LogisticBox::new(Vector2::new(-1.0, -1.0), Vector2::new(1.0, 1.0)).unwrap();
        let mut p = LeakageLawParams::paper();
        p.eps = 1e-300;
        let gain = 1e10;
        let law = leakage_law(model, bx, &p).unwrap();
        // At x = 0, chi = 0; the error e = chi + Omega * integral is the integral's, below eps.
        let x = Vector2::zeros();
        let mut st = law.initial_state(0.0, &x).unwrap();
        st.surface = Vector2::new(1e-301 / p.omega[0], 0.0);
        st.gain = gain;
        let ev = law.evaluate(0.0, &x, &st).expect("a finite step");
        let s = ev.signals;
        assert!(s.e.norm() < p.eps && s.e[0] != 0.0, "e = {:?}", s.e);
        assert!(gain / p.eps == f64::INFINITY, "K / eps overflows");
        let robust = sat(&s.e, p.eps) * gain;
        assert!(robust.iter().all(|r| r.is_finite()) && robust[0] != 0.0);
        assert!(ev.u.iter().all(|u| u.is_finite()), "u = {:?}", ev.u);
    }
}
