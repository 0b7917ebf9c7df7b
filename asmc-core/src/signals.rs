//! The signal functions of the paper's notation, each written once.
//!
//! `[y]^0 = y/||y||`, `[y]^r = ||y||^r [y]^0` (Sec. I, Notation) and the saturation (10).
//! All are taken as `0` at `y = 0`, where the paper leaves them undefined; each is written so
//! that no value is ever divided by a norm that underflowed.

use crate::real::{c, Real};
use nalgebra::SVector;

/// The squared norm `y^T y` when it can stand for the norm: no square overflowed (the sum is
/// finite; NaN fails the test too) and the sum is at least `MIN_POSITIVE / EPSILON`, so squares
/// that underflowed change it by less than an ulp. `None` otherwise (then scale first).
#[inline(always)]
fn plain_norm_squared<T: Real, const N: usize>(y: &SVector<T, N>) -> Option<T> {
    let sq = y.norm_squared();
    plain_sum_of_squares(sq).then_some(sq)
}

/// Whether a sum of squares `sq` is exact to rounding: finite (no square overflowed; NaN fails
/// too) and at least `MIN_POSITIVE / EPSILON`, so squares that underflowed change it by less
/// than an ulp.
#[inline(always)]
pub(crate) fn plain_sum_of_squares<T: Real>(sq: T) -> bool {
    // IEEE: MAX * MIN_POSITIVE = 4 (to an ulp), so MIN_POSITIVE / EPSILON = 4 / (MAX EPSILON).
    let max = T::max_value().unwrap_or(T::zero());
    let floor = c::<T>(4.0) / (max * T::default_epsilon());
    sq >= floor && sq <= max
}

/// Euclidean norm computed without overflow or underflow of the squares.
///
/// nalgebra's `norm()` squares the components, which underflows to `0` for `||y|| < 1e-19` in
/// `f32`; the scaled form keeps `y / ||y||` finite for every non-zero `y`. Where the squares
/// neither overflow nor underflow (almost always) the plain `sqrt(y^T y)` is that norm, and it
/// is used: the scaled form costs a division. Always inlined: a call of its own costs more
/// than the square root.
#[inline(always)]
pub fn norm<T: Real, const N: usize>(y: &SVector<T, N>) -> T {
    if let Some(sq) = plain_norm_squared(y) {
        return sq.sqrt();
    }
    scaled_norm(y)
}

/// [`norm`] by scaling with the largest component first.
#[inline(never)]
fn scaled_norm<T: Real, const N: usize>(y: &SVector<T, N>) -> T {
    let m = y.amax();
    // `amax` skips NaN components (comparisons with NaN are false): defer to the plain norm,
    // which propagates NaN and infinity, whenever a component is not finite.
    if !y.iter().all(|v| crate::real::is_finite(*v)) {
        return y.norm();
    }
    if m == T::zero() {
        return m;
    }
    m * (y / m).norm()
}

/// The multivariable sign `[y]^0 = y/||y||`, with `[0]^0 = 0`.
#[inline]
pub fn unit<T: Real, const N: usize>(y: &SVector<T, N>) -> SVector<T, N> {
    if let Some(sq) = plain_norm_squared(y) {
        return y / sq.sqrt();
    }
    scaled_unit(y)
}

/// [`unit`] by scaling with the largest component first.
#[inline(never)]
fn scaled_unit<T: Real, const N: usize>(y: &SVector<T, N>) -> SVector<T, N> {
    let m = y.amax();
    if !y.iter().all(|v| crate::real::is_finite(*v)) {
        // NaN in, NaN out: never a silent zero.
        return y / y.norm();
    }
    if m == T::zero() {
        return SVector::zeros();
    }
    // Scale first so that the norm of the scaled vector is in [1, sqrt(N)].
    let s = y / m;
    let n = s.norm();
    s / n
}

/// The signed power `[y]^r = ||y||^r [y]^0` (notation of Sec. I), with `[0]^r = 0`.
///
/// For `r = 1` this is `y` itself, returned exactly.
#[inline]
pub fn sig_pow<T: Real, const N: usize>(y: &SVector<T, N>, r: T) -> SVector<T, N> {
    if r == T::one() {
        return *y;
    }
    let n = norm(y);
    if n == T::zero() {
        return SVector::zeros();
    }
    unit(y) * n.powf(r)
}

/// The saturation (10): `sat(y/eps) = y/eps` if `||y|| < eps`, else `[y]^0`.
///
/// Continuous across `||y|| = eps`, where both branches equal `y/eps`. `eps > 0` is the
/// caller's invariant (checked when a law is constructed).
#[inline(always)]
pub fn sat<T: Real, const N: usize>(y: &SVector<T, N>, eps: T) -> SVector<T, N> {
    let n = norm(y);
    if n < eps {
        y / eps
    } else {
        // [y]^0 from the norm at hand (n >= eps > 0, or NaN, which propagates as in `unit`).
        y / n
    }
}

/// Componentwise sign with `sign(0) = 0`.
#[inline]
pub fn sign<T: Real, const N: usize>(y: &SVector<T, N>) -> SVector<T, N> {
    y.map(|v| {
        if v > T::zero() {
            T::one()
        } else if v < T::zero() {
            -T::one()
        } else {
            T::zero()
        }
    })
}

/// `max(a, 1)`: the `h = max(alpha0, 1)` of Sec. III.A.
#[inline]
pub fn max_one<T: Real>(a: T) -> T {
    if a > T::one() {
        a
    } else {
        T::one()
    }
}

/// `0.5 * y^T y`.
#[inline]
pub fn half_sq<T: Real, const N: usize>(y: &SVector<T, N>) -> T {
    c::<T>(0.5) * y.norm_squared()
}
