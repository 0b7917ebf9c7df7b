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

/// What the controller does with a measurement its constraint map refuses (on or beyond a
/// wall of the box or funnel, [`ControlError::OutsideConstraint`](crate::ControlError::OutsideConstraint)).
/// Never silent: a clamped evaluation says so in [`Signals::clamped`](crate::Signals::clamped),
/// and the simulators (`sim`, with the `std` feature) count the clamps and keep the first
/// instant (`sim::Outcome::clamps`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum ConstraintPolicy<T> {
    /// Return the map's error: the run stops there, visibly (the paper's and asmc's default).
    #[default]
    Stop,
    /// Clamp the measurement componentwise into the map's [`bounds`](crate::ConstraintMap::bounds)
    /// shrunk by `margin` of each half-width,
    /// `x_k <- min(max(x_k, lo_k + margin w_k), hi_k - margin w_k)`, `w_k = (hi_k - lo_k)/2`,
    /// and continue (PLASMC clamps `S = e/p` to `+-(1 - eps)`, that is `margin = eps`). The
    /// model (`Phi`, `alpha0`, the known drift) still sees the measured `x`; only the map's
    /// inverse sees the clamped one; an initial state outside is clamped too (the first
    /// evaluation at `t0` reports it). `margin` in `(0, 1)`, checked by
    /// [`Controller::new`](crate::Controller::new); on a channel where the margin is so small
    /// that the clamped value would round onto a wall (below the walls' float spacing), that
    /// channel's margin is doubled until both ends are strictly inside, so a clamp never stops
    /// the run for rounding. A map without bounds (the identity) refuses
    /// no state, and a refused state of a map without bounds is returned as the error.
    Clamp {
        /// The clamp's distance from each wall, as a fraction of the half-width, in `(0, 1)`.
        margin: T,
    },
}

impl<T> ConstraintPolicy<T> {
    /// Whether this is [`ConstraintPolicy::Stop`].
    pub fn is_stop(&self) -> bool {
        matches!(self, ConstraintPolicy::Stop)
    }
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
    /// What to do with a measurement the map refuses (default [`ConstraintPolicy::Stop`]; not
    /// serialised when it is the default, so stored parameters read and write as before).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "ConstraintPolicy::is_stop")
    )]
    pub constraint: ConstraintPolicy<T>,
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
            constraint: ConstraintPolicy::Stop,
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
    /// Sets the constraint policy (checked at [`Controller::new`](crate::Controller::new)).
    ///
    /// ```
    /// use asmc_core::{ConstraintPolicy, ControllerParams};
    /// let p = ControllerParams::<f64, 2>::new().with_constraint_policy(ConstraintPolicy::Clamp { margin: 1e-9 });
    /// assert!(!p.constraint.is_stop());
    /// assert!(ControllerParams::<f64, 2>::new().constraint.is_stop());
    /// ```
    pub fn with_constraint_policy(mut self, constraint: ConstraintPolicy<T>) -> Self {
        self.constraint = constraint;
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
