//! Construction-time checks shared by every crate: each returns a [`ParamError`] naming the
//! parameter, its value and the rule, and the value itself when it passes.
//!
//! Two families: [`positive`], [`non_negative`], [`negative`] check finiteness first (a NaN is
//! refused as "finite"), while [`positive_as`], [`non_negative_as`], [`negative_as`] refuse a
//! non-finite value with the same rule as an out-of-range one (the rule's text is the caller's:
//! "`< 0 (the box must contain the origin)`"). [`per_channel`] applies a scalar check to each
//! component of a vector, naming it `name[i]`.

use crate::error::ParamError;
use crate::real::{is_finite, to_f64, Real};
use nalgebra::{SMatrix, SVector};

/// `v` finite.
pub fn finite<T: Real>(name: &str, v: T) -> Result<T, ParamError> {
    if is_finite(v) {
        Ok(v)
    } else {
        Err(ParamError::new(name, to_f64(v), "finite"))
    }
}

/// `v < 0` and finite.
pub fn negative<T: Real>(name: &str, v: T) -> Result<T, ParamError> {
    finite(name, v)?;
    if v < T::zero() {
        Ok(v)
    } else {
        Err(ParamError::new(name, to_f64(v), "< 0"))
    }
}

/// `v > 0` and finite, else refused with `rule` (a non-finite value included).
pub fn positive_as<T: Real>(name: &str, v: T, rule: &str) -> Result<T, ParamError> {
    if is_finite(v) && v > T::zero() {
        Ok(v)
    } else {
        Err(ParamError::new(name, to_f64(v), rule))
    }
}

/// `v >= 0` and finite, else refused with `rule` (a non-finite value included).
pub fn non_negative_as<T: Real>(name: &str, v: T, rule: &str) -> Result<T, ParamError> {
    if is_finite(v) && v >= T::zero() {
        Ok(v)
    } else {
        Err(ParamError::new(name, to_f64(v), rule))
    }
}

/// `v < 0` and finite, else refused with `rule` (a non-finite value included).
pub fn negative_as<T: Real>(name: &str, v: T, rule: &str) -> Result<T, ParamError> {
    if is_finite(v) && v < T::zero() {
        Ok(v)
    } else {
        Err(ParamError::new(name, to_f64(v), rule))
    }
}

/// Every component of `v` by `check`, component `i` named `name[i]`; the first refusal is
/// returned.
pub fn per_channel<T: Real, const N: usize>(
    name: &str,
    v: &SVector<T, N>,
    check: impl Fn(&str, T) -> Result<T, ParamError>,
) -> Result<SVector<T, N>, ParamError> {
    for i in 0..N {
        check(&component_name(name, i), v[i])?;
    }
    Ok(*v)
}

/// The name `name[i]` of component `i` of a vector parameter, formatted without allocating
/// where there is no allocator (then cut to [`ParamError::NAME_CAPACITY`] bytes).
///
/// ```
/// assert_eq!(&*asmc_core::validate::component_name("delta1", 0), "delta1[0]");
/// ```
pub fn component_name(name: &str, i: usize) -> ComponentName {
    #[cfg(feature = "std")]
    let text = format!("{name}[{i}]");
    #[cfg(not(feature = "std"))]
    let text = crate::error::InlineText::from_display(format_args!("{name}[{i}]"));
    ComponentName(text)
}

/// A component's name built by [`component_name`]; reads as a `&str`.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentName(
    #[cfg(feature = "std")] String,
    #[cfg(not(feature = "std"))] crate::error::InlineText<{ ParamError::NAME_CAPACITY }>,
);

impl core::ops::Deref for ComponentName {
    type Target = str;
    fn deref(&self) -> &str {
        self.0.as_str()
    }
}

/// `v > 0` and finite.
pub fn positive<T: Real>(name: &str, v: T) -> Result<T, ParamError> {
    finite(name, v)?;
    if v > T::zero() {
        Ok(v)
    } else {
        Err(ParamError::new(name, to_f64(v), "> 0"))
    }
}

/// `v >= 0` and finite.
pub fn non_negative<T: Real>(name: &str, v: T) -> Result<T, ParamError> {
    finite(name, v)?;
    if v >= T::zero() {
        Ok(v)
    } else {
        Err(ParamError::new(name, to_f64(v), ">= 0"))
    }
}

/// `lo < v <= hi`.
pub fn in_half_open<T: Real>(name: &str, v: T, lo: f64, hi: f64) -> Result<T, ParamError> {
    finite(name, v)?;
    let x = to_f64(v);
    if x > lo && x <= hi {
        Ok(v)
    } else {
        Err(ParamError::new(name, x, format_args!("in ({lo}, {hi}]")))
    }
}

/// `lo < v < hi` (NaN fails the comparison, so it is refused with the same rule).
pub fn in_open<T: Real>(name: &str, v: T, lo: f64, hi: f64) -> Result<T, ParamError> {
    let x = to_f64(v);
    if x > lo && x < hi {
        Ok(v)
    } else {
        Err(ParamError::new(name, x, format_args!("in ({lo}, {hi})")))
    }
}

/// Every component `> 0` (a diagonal positive-definite matrix given by its diagonal).
pub fn positive_diag<T: Real, const N: usize>(
    name: &str,
    v: &SVector<T, N>,
) -> Result<SVector<T, N>, ParamError> {
    per_channel(name, v, |n, x| {
        positive_as(n, x, "> 0 (diagonal positive definite)")
    })
}

/// The symmetric part `(m + m^T)/2` of a finite, symmetric `m`. Symmetric means, for every
/// pair `i != j`, `|m_ij - m_ji| <= sqrt(eps) sqrt(|m_ii| |m_jj|)`: a tolerance relative to the
/// scale of the two channels the entry couples, so a large entry elsewhere in `m` cannot hide
/// an asymmetry that decides definiteness (`[[1, 2e-8], [0, 1e-20]]` is not symmetric).
fn symmetric_part<T: Real, const N: usize>(
    name: &str,
    m: &SMatrix<T, N, N>,
) -> Result<SMatrix<T, N, N>, ParamError> {
    if !m.iter().all(|v| is_finite(*v)) {
        return Err(ParamError::new(name, "a non-finite entry", "finite"));
    }
    let tol = T::default_epsilon().sqrt();
    for i in 0..N {
        for j in (i + 1)..N {
            let (a, b) = (m[(i, j)], m[(j, i)]);
            let scale = m[(i, i)].abs().sqrt() * m[(j, j)].abs().sqrt();
            if (a - b).abs() > tol * scale {
                return Err(ParamError::new(
                    name,
                    format_args!(
                        "{m:?} (entries ({i}, {j}) = {:e} and ({j}, {i}) = {:e})",
                        to_f64(a),
                        to_f64(b)
                    ),
                    "symmetric (|m_ij - m_ji| <= sqrt(eps) sqrt(|m_ii m_jj|))",
                ));
            }
        }
    }
    let half = crate::real::c::<T>(0.5);
    // Halved before the sum, so that entries near the largest finite value do not overflow.
    Ok(m * half + m.transpose() * half)
}

/// Symmetric positive definite: symmetric within a tolerance relative to the channels' scales
/// (see the rule in the error), and a Cholesky factorisation of the symmetric part (both
/// triangles, not one) succeeds.
///
/// ```
/// use nalgebra::Matrix2;
/// assert!(asmc_core::validate::spd("Gamma", &Matrix2::new(2.0, 0.5, 0.5, 1.0)).is_ok());
/// // Near-symmetric only against the largest entry; its symmetric part is indefinite.
/// let e = asmc_core::validate::spd("Gamma", &Matrix2::new(1.0, 2e-8, 0.0, 1e-20)).unwrap_err();
/// assert_eq!(e.name, "Gamma");
/// ```
pub fn spd<T: Real, const N: usize>(
    name: &str,
    m: &SMatrix<T, N, N>,
) -> Result<SMatrix<T, N, N>, ParamError> {
    let sym = symmetric_part(name, m)?;
    match sym.cholesky() {
        Some(_) => Ok(*m),
        None => Err(ParamError::new(
            name,
            format_args!("{m:?} (Cholesky factorisation fails)"),
            "positive definite",
        )),
    }
}

/// Symmetric positive semi-definite (zero allowed: no linear feedback); symmetric as
/// [`spd`] requires.
pub fn spsd<T: Real, const N: usize>(
    name: &str,
    m: &SMatrix<T, N, N>,
) -> Result<SMatrix<T, N, N>, ParamError> {
    if m.iter().all(|v| *v == T::zero()) {
        return Ok(*m);
    }
    let sym = symmetric_part(name, m)?;
    let tol = T::default_epsilon().sqrt() * (T::one() + sym.amax());
    // Semi-definite iff m + tol I admits a Cholesky factorisation for every tol > 0.
    let shifted = sym + SMatrix::<T, N, N>::identity() * tol;
    if shifted.cholesky().is_none() {
        return Err(ParamError::new(
            name,
            format_args!("{m:?}"),
            "positive semi-definite",
        ));
    }
    Ok(*m)
}
