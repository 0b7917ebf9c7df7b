//! Why and how a run ended: [`Stop`] and [`Outcome`].

use super::integrate::{IntegrationLimit, StepStats};
use crate::error::ControlError;
#[cfg(feature = "serde")]
use serde::Serialize;

/// Why a run ended.
///
/// # When a stop is reported
///
/// Events that happen inside an integrator step (the monitored box left, the output lost, the
/// plant state non-finite, a controller error at an accepted point of a continuous run) are
/// located inside that step, to the config's `event_tolerance` (default `1e-9` s): `t` is the
/// first probed time at which the event has happened, at most `event_tolerance` after the last
/// probed time at which it had not (`t_exact <= t <= t_exact + event_tolerance`, plus the
/// integrator's own error in the crossing time, which is that of one step of the method). The
/// values a stop carries (`value` of [`ConstraintViolated`](Stop::ConstraintViolated)) are
/// those at `t`, and the simulator's state is the one at `t`. Where the step to `t` itself
/// could not be made (a stage outside the controller's domain), the state is the last good
/// one, at most `event_tolerance` earlier, and the controller's error carries the stage's time.
///
/// Events at grid instants are not located, they happen there: a controller error at a sample
/// (sampled mode, where the controller is evaluated only at samples: a barrier crossing
/// there), an [`Observer`](Stop::Observer) stop. A step that leaves and re-enters the box
/// within itself is not seen.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize))]
#[non_exhaustive]
pub enum Stop {
    /// The run reached its end time.
    Completed,
    /// The monitored constraint was violated.
    ConstraintViolated {
        /// Located time of the exit.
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
    /// A step could not advance time (`t + h == t` in floating point, or `h` not positive):
    /// the run stops instead of never ending.
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// The step that could not advance it.
        h: f64,
    },
    /// The work budget ([`WorkBudget::max_steps`](super::WorkBudget::max_steps) integrator
    /// steps, accepted and rejected) was used up before the end: only the adaptive method's
    /// work cannot be predicted before a run.
    WorkBudgetExhausted {
        /// Time reached.
        t: f64,
        /// Steps attempted.
        steps: usize,
    },
    /// The method is [`Integrator::ExactFlow`](super::Integrator::ExactFlow) and the plant
    /// refused a segment's closed-form flow after accepting the run (a plant whose
    /// [`Plant::exact_flow`](crate::Plant::exact_flow) answers differently from one state to
    /// another; a plant without one is refused before the run).
    NoExactFlow {
        /// Time reached.
        t: f64,
        /// Why, in words.
        reason: &'static str,
    },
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
            | Stop::StepSizeTooSmall { t, .. }
            | Stop::WorkBudgetExhausted { t, .. }
            | Stop::NoExactFlow { t, .. }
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
            Stop::StepSizeTooSmall { .. } => "step_size_too_small",
            Stop::WorkBudgetExhausted { .. } => "work_budget_exhausted",
            Stop::NoExactFlow { .. } => "no_exact_flow",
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
            Stop::StepSizeTooSmall { t, h } => {
                write!(f, "t = {t:.3}: the step h = {h:e} cannot advance time")
            }
            Stop::WorkBudgetExhausted { t, steps } => {
                write!(
                    f,
                    "t = {t:.3}: work budget exhausted after {steps} integrator steps"
                )
            }
            Stop::NoExactFlow { t, reason } => write!(f, "t = {t:.3}: no exact flow ({reason})"),
            Stop::Observer { t } => write!(f, "t = {t:.3}: stopped by an observer"),
        }
    }
}

impl From<IntegrationLimit> for Stop {
    fn from(l: IntegrationLimit) -> Self {
        match l {
            IntegrationLimit::StepSizeTooSmall { t, h } => Stop::StepSizeTooSmall { t, h },
            IntegrationLimit::WorkBudgetExhausted { t, steps } => {
                Stop::WorkBudgetExhausted { t, steps }
            }
            IntegrationLimit::NoExactFlow { t, reason } => Stop::NoExactFlow { t, reason },
        }
    }
}

/// How a run ended, with counters.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize))]
pub struct Outcome {
    /// Why it ended.
    pub stop: Stop,
    /// The last time reached: the stop's time (the located one for an event inside a step).
    pub t_end: f64,
    /// Controller evaluations observed (samples in sampled mode, records in continuous mode).
    pub samples: usize,
    /// Integrator counters (`steps.forced > 0`: a step somewhere missed its tolerance). The
    /// probes of event location are not counted.
    pub steps: StepStats,
    /// The observed evaluations whose measurement the controller clamped into its constraint
    /// set ([`ConstraintPolicy::Clamp`](crate::ConstraintPolicy::Clamp)); none under the
    /// default policy. Not serialised when there were none.
    #[cfg_attr(
        feature = "serde",
        serde(skip_serializing_if = "ClampReport::is_empty")
    )]
    pub clamps: ClampReport,
}

/// How often a run clamped its measurement at the constraint (the
/// [`ConstraintPolicy::Clamp`](crate::ConstraintPolicy::Clamp) of the controller), counted at
/// the evaluations the simulator observes (every sample of a sampled run, every record of a
/// continuous one; an integrator stage between records is not counted), from each
/// evaluation's [`Signals::clamped`](crate::Signals::clamped).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize))]
pub struct ClampReport {
    /// Observed evaluations that clamped.
    pub count: usize,
    /// The time of the first one.
    pub first_t: Option<f64>,
}

impl ClampReport {
    /// No clamp.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
    /// Counts one observed evaluation at `t` (a clamp if `clamped`).
    pub fn note(&mut self, t: f64, clamped: bool) {
        if clamped {
            self.count += 1;
            self.first_t.get_or_insert(t);
        }
    }
}
