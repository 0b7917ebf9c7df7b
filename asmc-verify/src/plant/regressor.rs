//! The known regressor `Phi(x)` of the random plant (1), invertible with a bounded condition
//! number by construction, and its per-thread memo.

use super::sine::sin;
use crate::memo::{memoised, Key, Memo};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// The known regressor `Phi(x) = diag(scale) (I + (r/N) A(x))`, `A_ij = sin(coupling_ij x_j + phase_ij)`.
///
/// `||(r/N) A||_2 <= r < 1`, so `Phi` is invertible with condition number at most
/// [`RegressorParams::condition_bound`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RegressorParams<const N: usize> {
    /// Diagonal scale (every component `> 0`).
    pub scale: SVector<f64, N>,
    /// Coupling strength `0 <= r < 1`.
    pub r: f64,
    /// Couplings.
    pub coupling: SMatrix<f64, N, N>,
    /// Phases.
    pub phase: SMatrix<f64, N, N>,
}

impl<const N: usize> RegressorParams<N> {
    /// The identity regressor.
    pub fn identity() -> Self {
        Self {
            scale: SVector::repeat(1.0),
            r: 0.0,
            coupling: SMatrix::zeros(),
            phase: SMatrix::zeros(),
        }
    }
    /// `Phi(x)`.
    ///
    /// Memoised per thread on the exact bits of `x` and of these parameters: the plant's
    /// vector field and the controller's known model evaluate the same `Phi` at the same `x`
    /// at every integrator stage, and a hit returns exactly what
    /// [`RegressorParams::eval_uncached`] would (a model never gets a `Phi` computed from
    /// other parameters than its own).
    #[inline]
    pub fn eval(&self, x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        memoised(
            &PHI_MEMO,
            &PhiKey { p: self, x },
            N * N,
            || self.eval_uncached(x),
            |phi, out| out.copy_from_slice(phi.as_slice()),
            SMatrix::from_column_slice,
        )
    }
    /// `Phi(x)`, always computed.
    #[inline]
    pub fn eval_uncached(&self, x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let k = self.r / N as f64;
        let m = SMatrix::<f64, N, N>::from_fn(|i, j| {
            let a = sin(self.coupling[(i, j)] * x[j] + self.phase[(i, j)]);
            if i == j {
                1.0 + k * a
            } else {
                k * a
            }
        });
        SMatrix::from_diagonal(&self.scale) * m
    }
    /// An upper bound of the 2-norm condition number: `(max scale/min scale)(1 + r)/(1 - r)`.
    pub fn condition_bound(&self) -> f64 {
        self.scale.max() / self.scale.min() * (1.0 + self.r) / (1.0 - self.r)
    }
}

thread_local! {
    static PHI_MEMO: RefCell<Memo> = const { RefCell::new(Memo::EMPTY) };
}

/// The key of [`RegressorParams::eval`]: `x`, then every parameter.
struct PhiKey<'a, const N: usize> {
    p: &'a RegressorParams<N>,
    x: &'a SVector<f64, N>,
}

impl<const N: usize> Key for PhiKey<'_, N> {
    const LEN: usize = 2 * N * N + 2 * N + 1;
    #[inline(always)]
    fn lead(&self, f: &mut impl FnMut(f64)) {
        self.x.iter().for_each(|&v| f(v));
    }
    #[inline(always)]
    fn rest(&self, f: &mut impl FnMut(f64)) {
        let p = self.p;
        p.scale.iter().for_each(|&v| f(v));
        f(p.r);
        p.coupling.iter().for_each(|&v| f(v));
        p.phase.iter().for_each(|&v| f(v));
    }
}
