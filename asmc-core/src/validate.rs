//! Construction-time checks shared by every part: each returns a [`ParamError`] naming the
//! parameter, its value and the rule.

use crate::error::ParamError;
use crate::real::{to_f64, Real};
use nalgebra::{SMatrix, SVector};

fn finite<T: Real>(name: &str, v: T) -> Result<(), ParamError> {
    if crate::real::is_finite(v) {
        Ok(())
    } else {
        Err(ParamError::new(name, to_f64(v), "finite"))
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
        Err(ParamError::new(name, x, format!("in ({lo}, {hi}]")))
    }
}

/// Every component `> 0` (a diagonal positive-definite matrix given by its diagonal).
pub fn positive_diag<T: Real, const N: usize>(
    name: &str,
    v: &SVector<T, N>,
) -> Result<SVector<T, N>, ParamError> {
    for i in 0..N {
        if !(crate::real::is_finite(v[i]) && v[i] > T::zero()) {
            return Err(ParamError::new(
                format!("{name}[{i}]"),
                to_f64(v[i]),
                "> 0 (diagonal positive definite)",
            ));
        }
    }
    Ok(*v)
}

/// Symmetric positive definite (checked by a Cholesky factorisation).
pub fn spd<T: Real, const N: usize>(
    name: &str,
    m: &SMatrix<T, N, N>,
) -> Result<SMatrix<T, N, N>, ParamError> {
    let tol = T::default_epsilon().sqrt() * (T::one() + m.amax());
    if !m.iter().all(|v| crate::real::is_finite(*v)) {
        return Err(ParamError::new(name, "a non-finite entry", "finite"));
    }
    if (m - m.transpose()).amax() > tol {
        return Err(ParamError::new(name, format!("{m:?}"), "symmetric"));
    }
    match m.cholesky() {
        Some(_) => Ok(*m),
        None => Err(ParamError::new(
            name,
            format!("{m:?} (Cholesky factorisation fails)"),
            "positive definite",
        )),
    }
}

/// Symmetric positive semi-definite (zero allowed: no linear feedback).
pub fn spsd<T: Real, const N: usize>(
    name: &str,
    m: &SMatrix<T, N, N>,
) -> Result<SMatrix<T, N, N>, ParamError> {
    if m.iter().all(|v| *v == T::zero()) {
        return Ok(*m);
    }
    if !m.iter().all(|v| crate::real::is_finite(*v)) {
        return Err(ParamError::new(name, "a non-finite entry", "finite"));
    }
    let tol = T::default_epsilon().sqrt() * (T::one() + m.amax());
    if (m - m.transpose()).amax() > tol {
        return Err(ParamError::new(name, format!("{m:?}"), "symmetric"));
    }
    // Semi-definite iff m + tol I admits a Cholesky factorisation for every tol > 0.
    let shifted = m + SMatrix::<T, N, N>::identity() * tol;
    if shifted.cholesky().is_none() {
        return Err(ParamError::new(
            name,
            format!("{m:?}"),
            "positive semi-definite",
        ));
    }
    Ok(*m)
}
