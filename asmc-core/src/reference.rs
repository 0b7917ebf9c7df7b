//! References for the sliding variable: `e = sigma - kappa`.
//!
//! Law (9) drives `sigma` itself to a bound ([`ZeroReference`]); law (21) makes `sigma` track a
//! time-base generator `kappa(t)` that reaches a prescribed fraction of `sigma(0)` at `Tc`.

use crate::real::Real;
use crate::state::StateSpace;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A reference `kappa(t)` for `sigma`, with its own state.
pub trait Reference<T: Real, const N: usize> {
    /// The reference's state.
    type State: StateSpace<T> + Copy + PartialEq;
    /// The state at time `t0` given `sigma(t0)` (law (21) sets `kappa(0) = sigma(0)`).
    fn initial_state(&self, t0: T, sigma0: &SVector<T, N>) -> Self::State;
    /// `kappa(t)`.
    fn value(&self, t: T, state: &Self::State) -> SVector<T, N>;
    /// `kappa_dot(t)`, fed forward by the law.
    fn rate(&self, t: T, state: &Self::State) -> SVector<T, N>;
    /// The state's time derivative.
    fn state_derivative(&self, t: T, state: &Self::State) -> Self::State;
    /// Restarts the reference at time `t` from `sigma` (Remark 8's time-resetting scheme).
    fn restart(&self, t: T, sigma: &SVector<T, N>) -> Self::State {
        self.initial_state(t, sigma)
    }
    /// Checks that one forward-Euler step of length `dt` keeps the state admissible. The
    /// default accepts every step.
    fn check_step(&self, dt: T) -> Result<(), crate::ParamError> {
        let _ = dt;
        Ok(())
    }
}

/// `kappa = 0`: the law drives `sigma` itself.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct ZeroReference;

impl<T: Real, const N: usize> Reference<T, N> for ZeroReference {
    type State = ();
    fn initial_state(&self, _t0: T, _s: &SVector<T, N>) {}
    #[inline]
    fn value(&self, _t: T, _s: &()) -> SVector<T, N> {
        SVector::zeros()
    }
    #[inline]
    fn rate(&self, _t: T, _s: &()) -> SVector<T, N> {
        SVector::zeros()
    }
    #[inline]
    fn state_derivative(&self, _t: T, _s: &()) {}
}
