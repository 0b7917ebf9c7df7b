//! The constraint box `delta1 < x < delta2` (`delta1 < 0 < delta2`) of the paper's
//! constrained problem: its scaling `Lambda`, points given as signed fractions, strict
//! containment and the relative distance to a wall that the checker's `invariance` claim uses.

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// The constraint box `delta1 < x < delta2` with `delta1 < 0 < delta2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxParams<const N: usize> {
    /// Lower corner (every component `< 0`).
    pub delta1: SVector<f64, N>,
    /// Upper corner (every component `> 0`).
    pub delta2: SVector<f64, N>,
}

impl<const N: usize> BoxParams<N> {
    /// `Lambda = diag(delta2 - delta1)` as a vector.
    pub fn lambda(&self) -> SVector<f64, N> {
        self.delta2 - self.delta1
    }
    /// The logistic box's [`PerturbationScale`](crate::certificate::PerturbationScale)
    /// `||Lambda^{-1}|| = 1 / min_k (delta2_k - delta1_k)` (induced 2-norm of a diagonal), the
    /// same value `LogisticBox::perturbation_scale` gives.
    pub fn perturbation_scale(&self) -> f64 {
        1.0 / self.lambda().min()
    }
    /// The state with "signed fractions" `s_k in (-1, 1)`: `s_k |delta1_k|` for `s_k < 0`,
    /// `s_k delta2_k` otherwise. `s = 0` is the origin; `|s_k| < 1` is strictly inside.
    pub fn point(&self, s: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|k, _| {
            if s[k] < 0.0 {
                -s[k] * self.delta1[k]
            } else {
                s[k] * self.delta2[k]
            }
        })
    }
    /// Whether `x` is strictly inside (the open box `delta1 < x < delta2`, exact comparisons;
    /// `false` for NaN).
    pub fn contains_strictly(&self, x: &SVector<f64, N>) -> bool {
        (0..N).all(|k| x[k] > self.delta1[k] && x[k] < self.delta2[k])
    }
    /// The smallest distance to a wall, relative to the box's width, per component: `> 0`
    /// exactly when `x` is strictly inside ([`BoxParams::contains_strictly`]; a point inside
    /// whose relative distance rounds to zero gets the smallest positive float), `<= 0` on a
    /// wall or outside, NaN for a NaN component.
    pub fn margin(&self, x: &SVector<f64, N>) -> f64 {
        let m = (0..N)
            .map(|k| (x[k] - self.delta1[k]).min(self.delta2[k] - x[k]) / self.lambda()[k])
            .fold(f64::INFINITY, f64::min);
        if x.iter().any(|v| v.is_nan()) {
            f64::NAN
        } else if self.contains_strictly(x) {
            m.max(f64::from_bits(1))
        } else {
            m.min(0.0)
        }
    }
}
