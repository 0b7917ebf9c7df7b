//! Where a run is: the clock, the grid of sample (or record) instants and the counters that
//! both simulators keep between calls to `advance_to`, and [`Status`].

use super::config::last_index;
use super::integrate::StepStats;
use super::stop::{ClampReport, Outcome, Stop};
use crate::error::ParamError;
use crate::real::{c, to_f64, Real};

/// What [`advance_to`](super::SampledSimulator::advance_to) reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Status {
    /// The target was reached (to the last grid instant at or before it); the run goes on.
    Reached,
    /// The run has ended: completed, or stopped early by a stop event.
    Ended(Outcome),
}

/// The hybrid loop's clock and counters.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Progress<T: Real> {
    /// First grid instant.
    pub t0: T,
    /// End of the run.
    pub t_end: T,
    /// Grid spacing: the sample period or the record period.
    pub dt: T,
    /// Index of the last grid instant `t0 + k dt <= t_end`.
    pub last: usize,
    /// Index of the next grid instant to process (its sample or record is pending).
    pub k: usize,
    /// The current time: the grid instant `k`.
    pub t: T,
    /// Observations made.
    pub samples: usize,
    /// Clamps seen in the observations.
    pub clamps: ClampReport,
    /// Integrator counters.
    pub stats: StepStats,
    /// The adaptive integrator's step-size memory, carried from one segment to the next.
    pub h: T,
    /// Set once the run has ended.
    pub outcome: Option<Outcome>,
}

impl<T: Real> Progress<T> {
    /// At `t0`, nothing done yet, on the grid `t0 + k dt <= t_end`.
    pub fn new(t0: T, t_end: T, dt: T) -> Self {
        Self {
            t0,
            t_end,
            dt,
            last: last_index(t0, t_end, dt),
            k: 0,
            t: t0,
            samples: 0,
            clamps: ClampReport::default(),
            stats: StepStats::default(),
            h: T::zero(),
            outcome: None,
        }
    }

    /// The grid instant `t0 + k dt`.
    pub fn grid_time(&self, k: usize) -> T {
        self.t0 + self.dt * c::<T>(k as f64)
    }

    /// The grid index up to which `advance_to(target)` runs, and whether it runs to the end
    /// (taking the last sample). Rejects a NaN target and one before the current time.
    pub fn target(&self, target: T) -> Result<(usize, bool), ParamError> {
        let (k, to_end) = if target >= self.t_end {
            (self.last, true)
        } else if target >= self.t0 {
            (last_index(self.t0, target, self.dt).min(self.last), false)
        } else {
            (0, false)
        };
        if !(target >= self.t0) || k < self.k {
            return Err(ParamError::new(
                "t",
                to_f64(target),
                format!(">= the current time {}", to_f64(self.t)),
            ));
        }
        Ok((k, to_end))
    }

    /// Ends the run with `stop` seen at `t` and returns the outcome (the caller tells its
    /// observer).
    pub fn end(&mut self, stop: Stop, t: T) -> Outcome {
        let outcome = Outcome {
            t_end: stop.time().unwrap_or(to_f64(t)),
            stop,
            samples: self.samples,
            steps: self.stats,
            clamps: self.clamps,
        };
        self.outcome = Some(outcome);
        outcome
    }

    /// The status now: ended with its outcome, or not.
    pub fn status(&self) -> Status {
        self.outcome.map_or(Status::Reached, Status::Ended)
    }
}

/// The part of a simulator that differs between the modes: one grid instant (its sample and
/// hold, or its record and integration) and how the run ends. [`advance_to`] and [`finish`]
/// drive either simulator through it.
pub(crate) trait GridLoop<T: Real> {
    /// The clock and counters.
    fn progress(&self) -> &Progress<T>;
    /// Processes the pending grid instant and integrates to the next; `Err((stop, t))` when
    /// the run ends here, `None` when there is no controller state (the start failed, which
    /// ended the run).
    fn instant(&mut self) -> Option<Result<(), (Stop, T)>>;
    /// Ends the run with `stop` seen at `t`, telling the observer.
    fn end(&mut self, stop: Stop, t: T) -> Outcome;
}

/// Processes the pending grid instant ([`GridLoop::instant`]) and, when the run stops there,
/// ends it ([`GridLoop::end`], out of line: a run ends once, and the instants' loop stays
/// small); nothing once the run has ended.
#[inline]
fn advance_one<T: Real, L: GridLoop<T>>(l: &mut L) {
    if l.progress().outcome.is_none() {
        if let Some(Err((stop, t))) = l.instant() {
            end_at(l, stop, t);
        }
    }
}

/// [`GridLoop::end`], cold.
#[cold]
#[inline(never)]
fn end_at<T: Real, L: GridLoop<T>>(l: &mut L, stop: Stop, t: T) {
    l.end(stop, t);
}

/// Advances to the last grid instant at or before `t` (to the end if `t >= t_end`), stopping
/// early at a stop event.
pub(crate) fn advance_to<T: Real, L: GridLoop<T>>(l: &mut L, t: T) -> Result<Status, ParamError> {
    let (k_target, to_end) = l.progress().target(t)?;
    while l.progress().outcome.is_none() && (l.progress().k < k_target || to_end) {
        advance_one(l);
    }
    Ok(l.progress().status())
}

/// Runs to the end and returns the outcome.
pub(crate) fn finish<T: Real, L: GridLoop<T>>(l: &mut L) -> Outcome {
    loop {
        if let Some(outcome) = &l.progress().outcome {
            return *outcome;
        }
        advance_one(l);
    }
}
