//! Why and how a run ended: [`Stop`] and [`Outcome`].

use super::integrate::StepStats;
use crate::error::ControlError;
#[cfg(feature = "serde")]
use serde::Serialize;

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize))]
#[non_exhaustive]
pub enum Stop {
    /// The run reached its end time.
    Completed,
    /// The monitored constraint was violated.
    ConstraintViolated {
        /// Time of the step at which it was seen.
        t: f64,
        /// Component.
        component: usize,
        /// Value.
        value: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// The plant could not produce its output (the feature was lost).
    OutputLost {
        /// Time.
        t: f64,
        /// Why.
        reason: &'static str,
    },
    /// The plant's state became non-finite.
    NonFinite {
        /// Time.
        t: f64,
        /// What.
        what: &'static str,
    },
    /// The controller returned an error.
    Controller(ControlError),
    /// An observer asked to stop ([`Observer::observe`](super::Observer::observe) returned
    /// `Break`).
    Observer {
        /// Time of the observation after which the run stopped.
        t: f64,
    },
}

impl Stop {
    /// The time of the stop, `None` for a completed run.
    pub fn time(&self) -> Option<f64> {
        match *self {
            Stop::Completed => None,
            Stop::ConstraintViolated { t, .. }
            | Stop::OutputLost { t, .. }
            | Stop::NonFinite { t, .. }
            | Stop::Observer { t } => Some(t),
            Stop::Controller(e) => Some(e.time()),
        }
    }
    /// A short machine-readable name.
    pub fn name(&self) -> &'static str {
        match self {
            Stop::Completed => "completed",
            Stop::ConstraintViolated { .. } => "constraint_violated",
            Stop::OutputLost { .. } => "output_lost",
            Stop::NonFinite { .. } => "non_finite",
            Stop::Controller(ControlError::BarrierExceeded { .. }) => "barrier_exceeded",
            Stop::Controller(ControlError::OutsideConstraint { .. }) => "outside_constraint",
            Stop::Controller(ControlError::SingularRegressor { .. }) => "singular_regressor",
            Stop::Controller(_) => "controller_error",
            Stop::Observer { .. } => "observer",
        }
    }
}

impl core::fmt::Display for Stop {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Stop::Completed => write!(f, "completed"),
            Stop::ConstraintViolated {
                t,
                component,
                value,
                lower,
                upper,
            } => {
                write!(f, "t = {t:.3}: constraint violated, x[{component}] = {value:.4} outside ({lower}, {upper})")
            }
            Stop::OutputLost { t, reason } => write!(f, "t = {t:.3}: output lost ({reason})"),
            Stop::NonFinite { t, what } => write!(f, "t = {t:.3}: {what} not finite"),
            Stop::Controller(e) => write!(f, "{e}"),
            Stop::Observer { t } => write!(f, "t = {t:.3}: stopped by an observer"),
        }
    }
}

/// How a run ended, with counters.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize))]
pub struct Outcome {
    /// Why it ended.
    pub stop: Stop,
    /// The last time reached.
    pub t_end: f64,
    /// Controller evaluations observed (samples in sampled mode, records in continuous mode).
    pub samples: usize,
    /// Integrator counters.
    pub steps: StepStats,
}
