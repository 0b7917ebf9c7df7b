//! The notation's signal functions: `[y]^mu`, `[y]^0`, `sat` (10), at 0 and across boundaries.

use asmc_core::signals::{half_sq, max_one, norm, sat, sig_pow, sign, unit};
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

#[test]
fn all_vanish_at_zero() {
    let z = Vector3::<f64>::zeros();
    assert_eq!(unit(&z), z);
    assert_eq!(sig_pow(&z, 0.75), z);
    assert_eq!(sig_pow(&z, 1.0), z);
    assert_eq!(sat(&z, 0.1), z);
    assert_eq!(sign(&z), z);
}

#[test]
fn tiny_vectors_do_not_underflow_in_f32() {
    // ||y||^2 underflows to 0 in f32 here; the scaled forms must stay exact unit vectors.
    let y = Vector2::<f32>::new(3e-30, -4e-30);
    let u = unit(&y);
    assert!((u - Vector2::new(0.6, -0.8)).norm() < 1e-6, "{u}");
    assert!((norm(&y) - 5e-30).abs() < 1e-35);
    let s = sig_pow(&y, 0.5);
    assert!(s.iter().all(|v| v.is_finite()));
    assert!((s.norm() - (5e-30f32).sqrt()).abs() < 1e-20);
}

#[test]
fn non_finite_components_propagate() {
    for bad in [f64::NAN, f64::INFINITY] {
        let y = Vector2::new(bad, 0.0);
        assert!(!norm(&y).is_finite(), "norm of {y} must not be finite");
        assert!(unit(&y).iter().any(|v| !v.is_finite()));
        assert!(sat(&y, 0.1).iter().any(|v| !v.is_finite()));
    }
    let y = Vector2::new(f64::NAN, 0.0);
    assert!(sig_pow(&y, 0.5).iter().any(|v| v.is_nan()));
}

proptest! {
    #[test]
    fn signed_power_has_norm_power_and_direction(y in prop::array::uniform3(-1e3f64..1e3), r in 0.05f64..1.0) {
        let y = Vector3::from(y);
        prop_assume!(y.norm() > 1e-12);
        let p = sig_pow(&y, r);
        prop_assert!((p.norm() - y.norm().powf(r)).abs() <= 1e-9 * (1.0 + y.norm().powf(r)));
        prop_assert!((unit(&p) - unit(&y)).norm() < 1e-12);
    }

    #[test]
    fn signed_power_one_is_identity(y in prop::array::uniform3(-1e3f64..1e3)) {
        let y = Vector3::from(y);
        prop_assert_eq!(sig_pow(&y, 1.0), y);
    }

    #[test]
    fn sat_is_linear_inside_unit_outside_and_bounded(y in prop::array::uniform2(-2f64..2.0), eps in 0.01f64..1.0) {
        let y = Vector2::from(y);
        let s = sat(&y, eps);
        prop_assert!(s.norm() <= 1.0 + 1e-12);
        if y.norm() < eps {
            prop_assert!((s - y / eps).norm() < 1e-12);
        } else if y.norm() > 0.0 {
            prop_assert!((s.norm() - 1.0).abs() < 1e-12);
            prop_assert!((s - unit(&y)).norm() < 1e-12);
        }
    }

    #[test]
    fn sat_is_continuous_across_the_layer(dir in prop::array::uniform2(-1f64..1.0), eps in 0.01f64..1.0) {
        let d = Vector2::from(dir);
        prop_assume!(d.norm() > 1e-3);
        let d = d / d.norm();
        let inside = sat(&(d * eps * (1.0 - 1e-9)), eps);
        let outside = sat(&(d * eps * (1.0 + 1e-9)), eps);
        prop_assert!((inside - outside).norm() < 1e-8);
    }
}

/// The componentwise sign keeps each component's sign and maps 0 to 0 (killed mutants of
/// `cargo mutants` on signals.rs: `>`/`<` swapped, the `-` of `-1` deleted).
#[test]
fn sign_is_componentwise() {
    assert_eq!(
        sign(&Vector3::new(2.5, -3.0, 0.0)),
        Vector3::new(1.0, -1.0, 0.0)
    );
    assert_eq!(
        sign(&Vector2::new(-1e-300, 1e-300)),
        Vector2::new(-1.0, 1.0)
    );
}

/// An infinite component makes the unit vector undefined: the non-finite path divides by the
/// (infinite) norm, so finite components become 0 and the infinite one NaN, never an infinite
/// "unit" vector (a killed mutant: `/` replaced by `*`).
#[test]
fn unit_of_an_infinite_vector_is_not_infinite() {
    let u = unit(&Vector2::new(f64::INFINITY, 1.0));
    assert!(u[0].is_nan(), "{u}");
    assert_eq!(u[1], 0.0, "{u}");
}

/// `h = max(alpha0, 1)`: above 1 the argument, at or below 1 one (a killed mutant: `>`
/// replaced by `==`).
#[test]
fn max_one_is_the_larger_of_a_and_one() {
    assert_eq!(max_one(2.5), 2.5);
    assert_eq!(max_one(1.0), 1.0);
    assert_eq!(max_one(0.3), 1.0);
    assert_eq!(max_one(-4.0), 1.0);
}

/// `half_sq(y) = y^T y / 2` (killed mutants: `*` replaced by `+` or `/`).
#[test]
fn half_sq_is_half_the_squared_norm() {
    assert_eq!(half_sq(&Vector2::new(3.0, 4.0)), 12.5);
    assert_eq!(half_sq(&Vector3::new(0.0, 0.0, 0.0)), 0.0);
}

/// Components `m 10^e` with `e` anywhere in the type's range (subnormal to near overflow).
fn wide_f64() -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3((-1.0f64..1.0, -320.0f64..308.0))
        .prop_map(|a| Vector3::from(a.map(|(m, e)| m * 10f64.powf(e))))
}

proptest! {
    #[test]
    fn norm_and_unit_are_accurate_over_the_whole_f64_range(y in wide_f64()) {
        // The plain sqrt(y^T y) where the squares neither overflow nor underflow, the scaled
        // form elsewhere: both within a few ulps of the scaled reference.
        let m = y.amax();
        prop_assume!(m > 0.0);
        let reference = m * (y / m).norm();
        let n = norm(&y);
        prop_assert!((n - reference).abs() <= 2.0 * f64::EPSILON * reference, "{} vs {}", n, reference);
        let u = unit(&y);
        let u_ref = (y / m) / (y / m).norm();
        prop_assert!((u - u_ref).amax() <= 2.0 * f64::EPSILON, "{} vs {}", u, u_ref);
        prop_assert!((u.norm() - 1.0).abs() <= 4.0 * f64::EPSILON);
    }

    #[test]
    fn norm_and_unit_are_accurate_over_the_whole_f32_range(y in prop::array::uniform3((-1.0f64..1.0, -46.0f64..38.0))) {
        // In f32 against the f64 norm of the same components (exact to f32 precision).
        let y32 = Vector3::from(y.map(|(m, e)| (m * 10f64.powf(e)) as f32));
        let y64 = y32.map(f64::from);
        prop_assume!(y64.amax() > 0.0);
        let reference = y64.norm();
        let n = f64::from(norm(&y32));
        let eps = f64::from(f32::EPSILON);
        // Where the norm is itself subnormal in f32, its precision is absolute: the nearest f32
        // can be 1e-46 from an exact 1.305e-43 (a draw of `PROPTEST_CASES=20000`), 1.4e-4
        // relative. So: 2 eps relative, plus one subnormal step (`f32::from_bits(1)`).
        let step = f64::from(f32::from_bits(1));
        prop_assert!(
            (n - reference).abs() <= 2.0 * eps * reference + step,
            "{} vs {}", n, reference
        );
        let u = unit(&y32).map(f64::from);
        prop_assert!((u - y64 / reference).amax() <= 2.0 * eps, "{} vs {}", u, y64 / reference);
    }
}
