//! States that an integrator can advance.
//!
//! Every state in asmc (a plant's, a controller's, a surface's integral, an adaptive gain) is a
//! plain value implementing [`StateSpace`]; the simulator's integrators are written once against
//! this trait, so any composition of parts can be integrated without boxing or allocation.

use crate::real::{is_finite, Real};
use nalgebra::SVector;

/// A value with a continuous part that integrators advance, and possibly a discrete part
/// (a latched command, a one-shot switch, a restart time) that they carry unchanged.
///
/// A derivative has the same type as the state: its continuous part holds rates, its discrete
/// part is ignored.
pub trait StateSpace<T: Real>: Clone + core::fmt::Debug {
    /// `self + h * d` on the continuous part; the discrete part is kept from `self`.
    fn axpy(&self, h: T, d: &Self) -> Self;

    /// `self <- self + h * d` in place: [`axpy`](StateSpace::axpy) without a new value, so a
    /// state with a large discrete part (a delay line) is not copied. The arithmetic is
    /// `axpy`'s, bit for bit. The default is `*self = self.axpy(h, d)`; a state with a large
    /// discrete part overrides it to write its continuous part only.
    #[inline]
    fn axpy_assign(&mut self, h: T, d: &Self) {
        *self = self.axpy(h, d);
    }

    /// `self <- base.axpy(h, d)` where `self` already holds `base`'s discrete part (the
    /// integrators clone one scratch state from a step's start and set every stage into it):
    /// an implementation may then write the continuous part only, as `base + h * d`, bit for
    /// bit `axpy`'s arithmetic. The default is `*self = base.axpy(h, d)`, right whatever
    /// `self` holds.
    #[inline]
    fn set_axpy(&mut self, base: &Self, h: T, d: &Self) {
        *self = base.axpy(h, d);
    }

    /// Adds, for every continuous component, `(err_i / (atol + rtol * max(|a_i|, |b_i|)))^2`
    /// to `acc.0` and one to `acc.1`: the scaled error of an embedded Runge-Kutta pair.
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize));

    /// Whether every continuous component is finite.
    fn is_finite(&self) -> bool;
}

#[inline]
fn scaled_sq<T: Real>(e: T, a: T, b: T, atol: T, rtol: T) -> T {
    let s = atol + rtol * a.abs().max(b.abs());
    let r = e / s;
    r * r
}

impl<T: Real> StateSpace<T> for T {
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        *self + h * *d
    }
    #[inline]
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        acc.0 += scaled_sq(*err, *self, *other, atol, rtol);
        acc.1 += 1;
    }
    #[inline]
    fn is_finite(&self) -> bool {
        is_finite(*self)
    }
}

impl<T: Real, const N: usize> StateSpace<T> for SVector<T, N> {
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        self + d * h
    }
    #[inline]
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        for i in 0..N {
            acc.0 += scaled_sq(err[i], self[i], other[i], atol, rtol);
        }
        acc.1 += N;
    }
    #[inline]
    fn is_finite(&self) -> bool {
        self.iter().all(|v| is_finite(*v))
    }
}

impl<T: Real> StateSpace<T> for () {
    #[inline]
    fn axpy(&self, _h: T, _d: &Self) -> Self {}
    #[inline]
    fn accumulate_error(&self, _e: &Self, _o: &Self, _a: T, _r: T, _acc: &mut (T, usize)) {}
    #[inline]
    fn is_finite(&self) -> bool {
        true
    }
}

impl<T: Real, A: StateSpace<T>, B: StateSpace<T>> StateSpace<T> for (A, B) {
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        (self.0.axpy(h, &d.0), self.1.axpy(h, &d.1))
    }
    #[inline]
    fn axpy_assign(&mut self, h: T, d: &Self) {
        self.0.axpy_assign(h, &d.0);
        self.1.axpy_assign(h, &d.1);
    }
    #[inline]
    fn set_axpy(&mut self, base: &Self, h: T, d: &Self) {
        self.0.set_axpy(&base.0, h, &d.0);
        self.1.set_axpy(&base.1, h, &d.1);
    }
    #[inline]
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        self.0.accumulate_error(&err.0, &other.0, atol, rtol, acc);
        self.1.accumulate_error(&err.1, &other.1, atol, rtol, acc);
    }
    #[inline]
    fn is_finite(&self) -> bool {
        self.0.is_finite() && self.1.is_finite()
    }
}

impl<T: Real, A: StateSpace<T>, B: StateSpace<T>, C: StateSpace<T>> StateSpace<T> for (A, B, C) {
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        (
            self.0.axpy(h, &d.0),
            self.1.axpy(h, &d.1),
            self.2.axpy(h, &d.2),
        )
    }
    #[inline]
    fn axpy_assign(&mut self, h: T, d: &Self) {
        self.0.axpy_assign(h, &d.0);
        self.1.axpy_assign(h, &d.1);
        self.2.axpy_assign(h, &d.2);
    }
    #[inline]
    fn set_axpy(&mut self, base: &Self, h: T, d: &Self) {
        self.0.set_axpy(&base.0, h, &d.0);
        self.1.set_axpy(&base.1, h, &d.1);
        self.2.set_axpy(&base.2, h, &d.2);
    }
    #[inline]
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        self.0.accumulate_error(&err.0, &other.0, atol, rtol, acc);
        self.1.accumulate_error(&err.1, &other.1, atol, rtol, acc);
        self.2.accumulate_error(&err.2, &other.2, atol, rtol, acc);
    }
    #[inline]
    fn is_finite(&self) -> bool {
        self.0.is_finite() && self.1.is_finite() && self.2.is_finite()
    }
}

impl<T: Real, const K: usize> StateSpace<T> for [T; K] {
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        core::array::from_fn(|i| self[i] + h * d[i])
    }
    #[inline]
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        for i in 0..K {
            acc.0 += scaled_sq(err[i], self[i], other[i], atol, rtol);
        }
        acc.1 += K;
    }
    #[inline]
    fn is_finite(&self) -> bool {
        self.iter().all(|v| is_finite(*v))
    }
}
