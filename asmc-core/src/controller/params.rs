//! Structural parameters of the composition: input scaling, input map, barrier policy,
//! `Gamma` and the regressor's conditioning bound.

use crate::real::Real;
use nalgebra::SMatrix;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// How the virtual input is scaled into the command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum InputScaling {
    /// `u = beta_lo^{-1} Phi^{-1} J v` (laws (9), (19), (21)).
    #[default]
    InverseBetaLo,
    /// `u = Phi^{-1} J v` (designs that do not normalise by `beta_lo`, such as \[12\]).
    Unit,
}

/// How the virtual input `v`, defined in `zeta` coordinates, is mapped to `x` coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum InputMap {
    /// `J v` with `J = dx/dzeta`: then `zeta_dot = (beta/beta_lo) v + ...`, the exact inversion of
    /// the map used by laws (9) and (21) (`Lambda Psi_zeta v`).
    #[default]
    Jacobian,
    /// `J^{-1} v`: the gradient form of prescribed-performance designs (`Q eps` in \[1\]), which
    /// pushes harder near the walls.
    InverseJacobian,
}

/// What the controller does when the gain law reports its barrier exceeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum BarrierPolicy {
    /// Return [`ControlError::BarrierExceeded`](crate::ControlError::BarrierExceeded): the run stops there, visibly.
    #[default]
    Reject,
    /// Restart the reference from the current `sigma` (Remark 8), which resets `e` to zero,
    /// and report `restarted = true` in the signals.
    RestartReference,
}

/// Structural parameters of the composition.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct ControllerParams<T: Real, const N: usize> {
    /// Linear feedback `Gamma` on `e` (symmetric positive semi-definite; zero for none).
    pub gamma: SMatrix<T, N, N>,
    /// Whether the command is normalised by `beta_lo`.
    pub scaling: InputScaling,
    /// Policy at a barrier.
    pub barrier: BarrierPolicy,
    /// How `v` is mapped to `x` coordinates.
    pub input_map: InputMap,
    /// Smallest accepted reciprocal condition number of `Phi`.
    pub rcond_min: T,
}

impl<T: Real, const N: usize> ControllerParams<T, N> {
    /// No linear feedback, `beta_lo` normalisation, reject at a barrier, `rcond_min = sqrt(eps)`.
    pub fn new() -> Self {
        Self {
            gamma: SMatrix::zeros(),
            scaling: InputScaling::InverseBetaLo,
            barrier: BarrierPolicy::Reject,
            input_map: InputMap::Jacobian,
            rcond_min: T::default_epsilon().sqrt(),
        }
    }
    /// Sets `Gamma` (checked at [`Controller::new`](crate::Controller::new)).
    pub fn with_gamma(mut self, gamma: SMatrix<T, N, N>) -> Self {
        self.gamma = gamma;
        self
    }
    /// Sets the input scaling.
    pub fn with_scaling(mut self, scaling: InputScaling) -> Self {
        self.scaling = scaling;
        self
    }
    /// Sets the input map.
    pub fn with_input_map(mut self, input_map: InputMap) -> Self {
        self.input_map = input_map;
        self
    }
    /// Sets the barrier policy.
    pub fn with_barrier(mut self, barrier: BarrierPolicy) -> Self {
        self.barrier = barrier;
        self
    }
}

impl<T: Real, const N: usize> Default for ControllerParams<T, N> {
    fn default() -> Self {
        Self::new()
    }
}
