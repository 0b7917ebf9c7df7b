//! Run settings: [`SampledConfig`], [`ContinuousConfig`], [`ControllerUpdate`] and their checks.

use super::integrate::Integrator;
use crate::error::ParamError;
use crate::real::{c, to_f64, Real};
use crate::validate;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use super::monitor::BoxMonitor;

/// How a sampled controller's states advance between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum ControllerUpdate {
    /// One forward-Euler step per sample from the sampled measurement (deployed behaviour).
    #[default]
    ForwardEuler,
    /// Integrated with the plant over each hold from the true, noise-free state.
    IntegratedOverHold,
}

/// Settings of a sampled run.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct SampledConfig<T: Real, const N: usize> {
    /// Start time.
    pub t0: T,
    /// End time.
    pub t_end: T,
    /// Sampling rate `fs` (Hz).
    pub fs: T,
    /// Integrator for each hold interval.
    pub integrator: Integrator<T>,
    /// How the controller's states advance.
    pub update: ControllerUpdate,
    /// A constraint checked after every integrator step.
    pub monitor: Option<BoxMonitor<T, N>>,
}

impl<T: Real, const N: usize> SampledConfig<T, N> {
    /// `fs` Hz from `t0 = 0` to `t_end`, RK4 with 4 steps per hold, forward-Euler controller.
    pub fn new(t_end: T, fs: T) -> Self {
        Self {
            t0: T::zero(),
            t_end,
            fs,
            integrator: Integrator::Rk4 {
                max_step: T::one() / (fs * c::<T>(4.0)),
            },
            update: ControllerUpdate::ForwardEuler,
            monitor: None,
        }
    }
    pub(crate) fn check(&self) -> Result<(), ParamError> {
        validate::positive("fs", self.fs)?;
        check_monitor(&self.monitor)?;
        check_run(self.t0, self.t_end, &self.integrator)
    }
}

/// The monitor's public fields can be set around [`BoxMonitor::new`]: its rule
/// (`lower < upper`, no NaN) is checked again before a run, so that an inverted box is a
/// parameter error rather than an instant constraint violation.
fn check_monitor<T: Real, const N: usize>(m: &Option<BoxMonitor<T, N>>) -> Result<(), ParamError> {
    match m {
        Some(b) => BoxMonitor::new(b.lower, b.upper).map(|_| ()),
        None => Ok(()),
    }
}

/// `t_end > t0` and a valid integrator: what every run needs.
fn check_run<T: Real>(t0: T, t_end: T, m: &Integrator<T>) -> Result<(), ParamError> {
    if !(t_end > t0) {
        return Err(ParamError::new(
            "t_end",
            to_f64(t_end),
            format!("> t0 = {}", to_f64(t0)),
        ));
    }
    check_integrator(m)
}

fn check_integrator<T: Real>(m: &Integrator<T>) -> Result<(), ParamError> {
    match *m {
        Integrator::Rk4 { max_step } => validate::positive("max_step", max_step).map(|_| ()),
        Integrator::Dopri5 {
            rtol,
            atol,
            max_step,
        } => {
            validate::positive("rtol", rtol)?;
            validate::positive("atol", atol)?;
            validate::positive("max_step", max_step).map(|_| ())
        }
    }
}

/// Settings of a continuous-time run.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct ContinuousConfig<T: Real, const N: usize> {
    /// Start time.
    pub t0: T,
    /// End time.
    pub t_end: T,
    /// Observation period (the integrator also stops at these instants).
    pub record_dt: T,
    /// Integrator.
    pub integrator: Integrator<T>,
    /// A constraint checked after every integrator step.
    pub monitor: Option<BoxMonitor<T, N>>,
}

impl<T: Real, const N: usize> ContinuousConfig<T, N> {
    /// From 0 to `t_end`, recording every `record_dt`, Dopri5 with `rtol = 1e-8`, `atol = 1e-10`.
    pub fn new(t_end: T, record_dt: T) -> Self {
        Self {
            t0: T::zero(),
            t_end,
            record_dt,
            integrator: Integrator::Dopri5 {
                rtol: c(1e-8),
                atol: c(1e-10),
                max_step: record_dt,
            },
            monitor: None,
        }
    }
    pub(crate) fn check(&self) -> Result<(), ParamError> {
        validate::positive("record_dt", self.record_dt)?;
        check_monitor(&self.monitor)?;
        check_run(self.t0, self.t_end, &self.integrator)
    }
}

/// The index of the last sample `t0 + k dt <= t_end`, computed in `f64` with a relative
/// tolerance so that `f32` round-off in `k dt` does not drop the final sample.
pub(crate) fn last_index<T: Real>(t0: T, t_end: T, dt: T) -> usize {
    let n = (to_f64(t_end) - to_f64(t0)) / to_f64(dt);
    (n + 1e-6 * n.max(1.0)).floor() as usize
}
