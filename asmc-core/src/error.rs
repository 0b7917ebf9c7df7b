//! Typed errors: invalid parameters at construction, and runtime conditions in the control step.

use serde::{Deserialize, Serialize};

/// A parameter rejected at construction: its name, its value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[error("invalid parameter `{name}` = {value}: must be {allowed}")]
pub struct ParamError {
    /// The parameter's name as the paper writes it (`mu`, `eps`, `delta1[0]`, ...).
    pub name: String,
    /// The rejected value, formatted.
    pub value: String,
    /// The admissible range or rule, in words.
    pub allowed: String,
}

impl ParamError {
    /// Builds an error for parameter `name` with value `value` and rule `allowed`.
    ///
    /// ```
    /// let e = asmc_core::ParamError::new("mu", 1.5, "in (0, 1]");
    /// assert_eq!(e.to_string(), "invalid parameter `mu` = 1.5: must be in (0, 1]");
    /// ```
    pub fn new(
        name: impl Into<String>,
        value: impl core::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// A condition met while computing a control action. Carries the time and, where it applies,
/// the offending component and value. Allocation-free, so it can be returned from the control
/// step of a real-time loop.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[non_exhaustive]
pub enum ControlError {
    /// The state is on or outside the constraint set: the map (5) is undefined there.
    #[error("t = {t}: state component {component} = {value} is outside the constraint ({lower}, {upper})")]
    OutsideConstraint {
        /// Time of the evaluation.
        t: f64,
        /// Index of the offending component.
        component: usize,
        /// Its value.
        value: f64,
        /// Lower bound of the open interval.
        lower: f64,
        /// Upper bound of the open interval.
        upper: f64,
    },
    /// The regressor `Phi(x)` is singular or too ill-conditioned to invert.
    #[error("t = {t}: regressor Phi is singular (det = {det}, reciprocal condition {rcond} < {rcond_min})")]
    SingularRegressor {
        /// Time of the evaluation.
        t: f64,
        /// `det Phi`.
        det: f64,
        /// Estimated reciprocal condition number `1/(||Phi||_F ||Phi^-1||_F)` (0 if not invertible).
        rcond: f64,
        /// The smallest accepted reciprocal condition number.
        rcond_min: f64,
    },
    /// A measurement or an internal signal is NaN or infinite.
    #[error("t = {t}: {what} is not finite")]
    NonFinite {
        /// Time of the evaluation.
        t: f64,
        /// Which signal.
        what: &'static str,
    },
    /// A barrier gain was evaluated at or beyond its barrier (`||e|| >= eps_t` in (21), or
    /// `|s_a| >= eps_a` in \[12\]), where the printed gain changes sign.
    #[error("t = {t}: barrier exceeded on channel {channel}: |e| = {norm_e} >= {limit}")]
    BarrierExceeded {
        /// Time of the evaluation.
        t: f64,
        /// The channel (`0` for a norm barrier).
        channel: usize,
        /// The norm (or the channel's absolute value) that reached the barrier.
        norm_e: f64,
        /// The barrier's width.
        limit: f64,
    },
}

impl ControlError {
    /// The time at which the condition was met.
    pub fn time(&self) -> f64 {
        match *self {
            ControlError::OutsideConstraint { t, .. }
            | ControlError::SingularRegressor { t, .. }
            | ControlError::NonFinite { t, .. }
            | ControlError::BarrierExceeded { t, .. } => t,
        }
    }
}
