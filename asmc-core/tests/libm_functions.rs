//! The float functions of the no_std build (`libm`) against std's, over the ranges the control
//! step and the constraint maps use them: `sqrt` (norms), `powf` (`[y]^mu`, `0 < mu <= 1`),
//! `ln`, `ln_1p`, `exp`, `exp_m1` (the logistic map (5), its inverse and Jacobian, the funnels).
//! Near the walls the map evaluates `ln` of a distance down to ~1e-7 and `exp` of up to ~40.
//!
//! Without std, nalgebra's `RealField` methods call exactly these libm functions; this test
//! runs in the std build and compares them directly (the end-to-end comparison of the f32 step
//! is `nostd-check/tests/agreement.rs`). Bound: 1 unit in the last place; `sqrt` exact.

/// Distance in units in the last place between two finite `f32` of the same sign.
fn ulps32(a: f32, b: f32) -> u32 {
    assert!(a.is_finite() && b.is_finite(), "{a} {b}");
    (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs() as u32 * u32::from(a != b)
}

fn ulps64(a: f64, b: f64) -> u64 {
    assert!(a.is_finite() && b.is_finite(), "{a} {b}");
    (a.to_bits() as i128 - b.to_bits() as i128).unsigned_abs() as u64 * u64::from(a != b)
}

/// `n` points from `lo` to `hi`, log-spaced when both are positive, else evenly.
fn grid(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |i| {
        let s = i as f64 / n as f64;
        if lo > 0.0 {
            lo * (hi / lo).powf(s)
        } else {
            lo + (hi - lo) * s
        }
    })
}

const N: usize = 20_000;

fn worst32(f: impl Fn(f32) -> (f32, f32), lo: f64, hi: f64) -> u32 {
    grid(lo, hi, N)
        .map(|x| {
            let (a, b) = f(x as f32);
            ulps32(a, b)
        })
        .max()
        .unwrap()
}

fn worst64(f: impl Fn(f64) -> (f64, f64), lo: f64, hi: f64) -> u64 {
    grid(lo, hi, N)
        .map(|x| {
            let (a, b) = f(x);
            ulps64(a, b)
        })
        .max()
        .unwrap()
}

#[test]
fn libm_f32_functions_agree_with_std() {
    assert_eq!(worst32(|x| (libm::sqrtf(x), x.sqrt()), 1e-12, 1e6), 0);
    assert!(worst32(|x| (libm::logf(x), x.ln()), 1e-7, 1e3) <= 1);
    assert!(worst32(|x| (libm::log1pf(x), x.ln_1p()), -0.999, 10.0) <= 1);
    assert!(worst32(|x| (libm::expf(x), x.exp()), -40.0, 40.0) <= 1);
    assert!(worst32(|x| (libm::expm1f(x), x.exp_m1()), -20.0, 20.0) <= 1);
    for mu in [0.5f32, 0.75, 0.9] {
        assert!(worst32(|x| (libm::powf(x, mu), x.powf(mu)), 1e-6, 10.0) <= 1);
    }
}

#[test]
fn libm_f64_functions_agree_with_std() {
    assert_eq!(worst64(|x| (libm::sqrt(x), x.sqrt()), 1e-12, 1e6), 0);
    assert!(worst64(|x| (libm::log(x), x.ln()), 1e-7, 1e3) <= 1);
    assert!(worst64(|x| (libm::log1p(x), x.ln_1p()), -0.999, 10.0) <= 1);
    assert!(worst64(|x| (libm::exp(x), x.exp()), -40.0, 40.0) <= 1);
    assert!(worst64(|x| (libm::expm1(x), x.exp_m1()), -20.0, 20.0) <= 1);
    for mu in [0.5f64, 0.75, 0.9] {
        assert!(worst64(|x| (libm::pow(x, mu), x.powf(mu)), 1e-6, 10.0) <= 1);
    }
}
