//! Run settings: [`SampledConfig`], [`ContinuousConfig`], [`ControllerUpdate`] and their checks.

use super::integrate::Integrator;
use crate::error::ParamError;
use crate::real::{c, to_f64, Real};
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

/// Caps on the work of one run, checked before it starts where the count can be predicted
/// (samples or records, fixed RK4 steps, the fewest Dopri5 steps) and during it where it
/// cannot ([`Stop::WorkBudgetExhausted`](super::Stop::WorkBudgetExhausted) for the adaptive
/// method).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct WorkBudget {
    /// Integrator steps attempted (accepted and rejected), at most; default
    /// [`DEFAULT_MAX_STEPS`].
    pub max_steps: usize,
    /// Samples (sampled mode) or record instants (continuous mode), at most; default
    /// [`DEFAULT_MAX_SAMPLES`].
    pub max_samples: usize,
}

/// The default cap on integrator steps per run: `10^8`.
pub const DEFAULT_MAX_STEPS: usize = 100_000_000;
/// The default cap on samples (or record instants) per run: `10^8`.
pub const DEFAULT_MAX_SAMPLES: usize = 100_000_000;
/// The default time tolerance of event location: `1e-9` s.
pub const DEFAULT_EVENT_TOLERANCE: f64 = 1e-9;

impl Default for WorkBudget {
    fn default() -> Self {
        Self {
            max_steps: DEFAULT_MAX_STEPS,
            max_samples: DEFAULT_MAX_SAMPLES,
        }
    }
}

#[cfg(feature = "serde")]
fn default_event_tolerance<T: Real>() -> T {
    c(DEFAULT_EVENT_TOLERANCE)
}

/// Settings of a sampled run.
///
/// The fields are public; whatever they are set to is checked again before a run
/// ([`SampledSimulator::new`](super::SampledSimulator::new)), with the same errors as
/// [`new`](Self::new).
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
    /// Caps on the run's work.
    #[cfg_attr(feature = "serde", serde(default))]
    pub budget: WorkBudget,
    /// Time tolerance (s) to which a stop event inside an integrator step is located.
    #[cfg_attr(feature = "serde", serde(default = "default_event_tolerance"))]
    pub event_tolerance: T,
}

impl<T: Real, const N: usize> SampledConfig<T, N> {
    /// `fs` Hz from `t0 = 0` to `t_end`, RK4 with 4 steps per hold, forward-Euler controller,
    /// the default [`WorkBudget`] and event tolerance.
    ///
    /// `Err` for a non-finite or non-positive `t_end` or `fs`, a sample period that cannot
    /// advance time at `t_end`, or more than [`DEFAULT_MAX_SAMPLES`] samples or
    /// [`DEFAULT_MAX_STEPS`] integrator steps.
    ///
    /// ```
    /// use asmc_core::sim::SampledConfig;
    /// let cfg = SampledConfig::<f64, 2>::new(60.0, 30.0)?;
    /// assert_eq!(cfg.fs, 30.0);
    /// let e = SampledConfig::<f64, 2>::new(1e300, 30.0).unwrap_err();
    /// assert_eq!((e.name(), e.value()), ("t_end", "1e300"));
    /// assert!(SampledConfig::<f64, 2>::new(f64::INFINITY, 30.0).is_err());
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn new(t_end: T, fs: T) -> Result<Self, ParamError> {
        positive("t_end", t_end)?;
        positive("fs", fs)?;
        let cfg = Self {
            t0: T::zero(),
            t_end,
            fs,
            integrator: Integrator::Rk4 {
                max_step: T::one() / (fs * c::<T>(4.0)),
            },
            update: ControllerUpdate::ForwardEuler,
            monitor: None,
            budget: WorkBudget::default(),
            event_tolerance: c(DEFAULT_EVENT_TOLERANCE),
        };
        cfg.check()?;
        Ok(cfg)
    }
    pub(crate) fn check(&self) -> Result<(), ParamError> {
        positive("fs", self.fs)?;
        let grid = Grid::check(self.t0, self.t_end, "fs", self.fs, T::one() / self.fs)?;
        check_monitor(&self.monitor)?;
        if self.integrator == Integrator::ExactFlow && self.update != ControllerUpdate::ForwardEuler
        {
            return Err(ParamError::new(
                "integrator",
                "ExactFlow",
                "a method that integrates the controller's states too: the exact flow moves the \
                 plant alone (ControllerUpdate::ForwardEuler only)",
            ));
        }
        grid.check_work(&self.budget, &self.integrator, self.event_tolerance)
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

/// A value printed short in an error: `1e300`, `5e-324`, `0.25`.
struct Short(f64);

impl core::fmt::Display for Short {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-4..1e6).contains(&a) {
            return write!(f, "{}", self.0);
        }
        let full = format!("{:e}", self.0);
        if full.len() <= 10 {
            return f.write_str(&full);
        }
        // At most 5 significant digits, trailing zeros dropped: 6.0000000001e10 -> 6e10.
        let rounded = format!("{:.4e}", self.0);
        let (mantissa, exp) = rounded.split_once('e').unwrap_or((&rounded, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        write!(f, "{mantissa}e{exp}")
    }
}

fn short<T: Real>(v: T) -> Short {
    Short(to_f64(v))
}

/// `v` finite and `> 0`.
fn positive<T: Real>(name: &str, v: T) -> Result<(), ParamError> {
    if crate::real::is_finite(v) && v > T::zero() {
        Ok(())
    } else {
        Err(ParamError::new(name, short(v), "finite and > 0"))
    }
}

/// `t + h > t` at the run's largest time `horizon`: a step `h` that advances time everywhere
/// in the run.
fn advances<T: Real>(name: &str, h: T, horizon: T, what: &str) -> Result<(), ParamError> {
    positive(name, h)?;
    if horizon + h > horizon {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            short(h),
            format_args!(
                "{what} that advances time at t = {} (t + {name} > t)",
                short(horizon)
            ),
        ))
    }
}

/// A run's time grid `t0 + k dt <= t_end`, checked.
struct Grid<T> {
    t0: T,
    t_end: T,
    /// The setting that gives the spacing (`fs` or `record_dt`), and its value.
    rate_name: &'static str,
    rate: T,
    /// The spacing.
    dt: T,
    /// Grid instants (samples or records), as `f64` (it may not fit a `usize`).
    instants: f64,
    /// The largest `|t|` of the run.
    horizon: T,
}

impl<T: Real> Grid<T> {
    /// Finite `t0 < t_end`; the spacing `dt` is set by `rate_name` = `rate` (checked with the
    /// work).
    fn check(t0: T, t_end: T, rate_name: &'static str, rate: T, dt: T) -> Result<Self, ParamError> {
        if !crate::real::is_finite(t0) {
            return Err(ParamError::new("t0", short(t0), "finite"));
        }
        if !(crate::real::is_finite(t_end) && t_end > t0) {
            return Err(ParamError::new(
                "t_end",
                short(t_end),
                format_args!("finite and > t0 = {}", short(t0)),
            ));
        }
        let horizon = t0.abs().max(t_end.abs());
        let instants = (to_f64(t_end) - to_f64(t0)) / to_f64(dt) + 1.0;
        Ok(Self {
            t0,
            t_end,
            rate_name,
            rate,
            dt,
            instants,
            horizon,
        })
    }

    /// The budget, the event tolerance, the grid's spacing and the integrator, and the work that
    /// can be predicted against the budget: the grid's instants, RK4's fixed steps and Dopri5's
    /// fewest steps.
    fn check_work(
        &self,
        budget: &WorkBudget,
        m: &Integrator<T>,
        event_tolerance: T,
    ) -> Result<(), ParamError> {
        if budget.max_steps == 0 {
            return Err(ParamError::new("budget.max_steps", 0, ">= 1"));
        }
        if budget.max_samples == 0 {
            return Err(ParamError::new("budget.max_samples", 0, ">= 1"));
        }
        positive("event_tolerance", event_tolerance)?;
        if !(self.instants <= budget.max_samples as f64) {
            return Err(ParamError::new(
                "t_end",
                short(self.t_end),
                format_args!(
                    "at most budget.max_samples = {} grid instants (here (t_end - t0) {} + 1 = {})",
                    Short(budget.max_samples as f64),
                    if self.rate_name == "fs" {
                        "* fs"
                    } else {
                        "/ record_dt"
                    },
                    Short(self.instants.floor())
                ),
            ));
        }
        if !(crate::real::is_finite(self.dt) && self.horizon + self.dt > self.horizon) {
            return Err(ParamError::new(
                self.rate_name,
                short(self.rate),
                format_args!("a period that advances time at t = {}", short(self.horizon)),
            ));
        }
        let (max_step, name) = match *m {
            Integrator::ExactFlow => return self.check_flows(budget),
            Integrator::Rk4 { max_step } => (max_step, "max_step"),
            Integrator::Dopri5 {
                rtol,
                atol,
                max_step,
            } => {
                let floor = T::default_epsilon() * c::<T>(100.0);
                if !(crate::real::is_finite(rtol) && rtol >= floor) {
                    return Err(ParamError::new(
                        "rtol",
                        short(rtol),
                        format_args!("finite and >= {} (100 machine epsilons)", short(floor)),
                    ));
                }
                positive("atol", atol)?;
                (max_step, "max_step")
            }
        };
        advances(name, max_step, self.horizon, "a step")?;
        // RK4 splits every interval into ceil(dt / max_step) steps; Dopri5 takes at least
        // (t_end - t0) / max_step.
        let per_interval = match m {
            Integrator::Rk4 { .. } => (to_f64(self.dt) / to_f64(max_step)).ceil().max(1.0),
            Integrator::Dopri5 { .. } => to_f64(self.dt) / to_f64(max_step),
            Integrator::ExactFlow => 1.0,
        };
        let steps = per_interval * (self.instants - 1.0).max(1.0);
        if !(steps <= budget.max_steps as f64) {
            return Err(ParamError::new(
                name,
                short(max_step),
                format_args!(
                    "at most budget.max_steps = {} integrator steps from t0 = {} to t_end = {} (this needs {})",
                    Short(budget.max_steps as f64),
                    short(self.t0),
                    short(self.t_end),
                    Short(steps.ceil())
                ),
            ));
        }
        Ok(())
    }
}

impl<T: Real> Grid<T> {
    /// [`Integrator::ExactFlow`]'s work: one flow (counted as a step) per interval, plus one per
    /// plant event, which cannot be predicted; the interval count is checked against the budget.
    fn check_flows(&self, budget: &WorkBudget) -> Result<(), ParamError> {
        let flows = (self.instants - 1.0).max(1.0);
        if !(flows <= budget.max_steps as f64) {
            return Err(ParamError::new(
                "integrator",
                "ExactFlow",
                format_args!(
                    "at most budget.max_steps = {} flows from t0 = {} to t_end = {} (this needs {})",
                    Short(budget.max_steps as f64),
                    short(self.t0),
                    short(self.t_end),
                    Short(flows.ceil())
                ),
            ));
        }
        Ok(())
    }
}

/// Settings of a continuous-time run.
///
/// The fields are public; whatever they are set to is checked again before a run
/// ([`ContinuousSimulator::new`](super::ContinuousSimulator::new)), with the same errors as
/// [`new`](Self::new).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct ContinuousConfig<T: Real, const N: usize> {
    /// Start time.
    pub t0: T,
    /// End time.
    pub t_end: T,
    /// Observation period (the integrator also ends a step at these instants, unless it
    /// interpolates them: [`dense_output`](Self::dense_output)).
    pub record_dt: T,
    /// Integrator.
    pub integrator: Integrator<T>,
    /// A constraint checked after every integrator step.
    pub monitor: Option<BoxMonitor<T, N>>,
    /// Caps on the run's work.
    #[cfg_attr(feature = "serde", serde(default))]
    pub budget: WorkBudget,
    /// Time tolerance (s) to which a stop event inside an integrator step is located.
    #[cfg_attr(feature = "serde", serde(default = "default_event_tolerance"))]
    pub event_tolerance: T,
    /// Dopri5 with dense output: its steps are not ended at the record instants, which are
    /// interpolated inside the steps by the pair's continuous extension (the 4th-order
    /// interpolant of Hairer, Norsett and Wanner); events are located as without it. Taken
    /// only with [`Integrator::Dopri5`] and a controller without discrete transitions
    /// ([`FeedbackController::has_discrete_transitions`](crate::FeedbackController::has_discrete_transitions));
    /// otherwise the steps end at the record instants (the same run to the tolerance, not an
    /// error: it is a choice of where steps end). A record instant whose interpolated state
    /// the evaluation refuses is reached by ending steps there. `false` when absent from a
    /// file, so that a configuration stored before it existed runs as it ran; `true` from
    /// [`new`](Self::new).
    #[cfg_attr(feature = "serde", serde(default))]
    pub dense_output: bool,
}

impl<T: Real, const N: usize> ContinuousConfig<T, N> {
    /// From 0 to `t_end`, recording every `record_dt`, Dopri5 with `rtol = 1e-8` (in `f32`,
    /// `100 f32::EPSILON`, the smallest allowed), `atol = 1e-10` and `max_step = record_dt`,
    /// with dense output ([`dense_output`](Self::dense_output)), the default [`WorkBudget`] and
    /// event tolerance.
    ///
    /// `Err` for a non-finite or non-positive `t_end` or `record_dt`, a `record_dt` that cannot
    /// advance time at `t_end`, or more than [`DEFAULT_MAX_SAMPLES`] record instants.
    ///
    /// ```
    /// use asmc_core::sim::ContinuousConfig;
    /// let cfg = ContinuousConfig::<f64, 2>::new(20.0, 0.1)?;
    /// assert_eq!(cfg.record_dt, 0.1);
    /// let e = ContinuousConfig::<f64, 2>::new(20.0, f64::NAN).unwrap_err();
    /// assert_eq!(e.name(), "record_dt");
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn new(t_end: T, record_dt: T) -> Result<Self, ParamError> {
        positive("t_end", t_end)?;
        positive("record_dt", record_dt)?;
        let cfg = Self {
            t0: T::zero(),
            t_end,
            record_dt,
            integrator: Integrator::Dopri5 {
                // In f32, 1e-8 cannot be met: the floor of 100 machine epsilons instead.
                rtol: c::<T>(1e-8).max(T::default_epsilon() * c::<T>(100.0)),
                atol: c(1e-10),
                max_step: record_dt,
            },
            monitor: None,
            budget: WorkBudget::default(),
            event_tolerance: c(DEFAULT_EVENT_TOLERANCE),
            dense_output: true,
        };
        cfg.check()?;
        Ok(cfg)
    }
    pub(crate) fn check(&self) -> Result<(), ParamError> {
        positive("record_dt", self.record_dt)?;
        let grid = Grid::check(
            self.t0,
            self.t_end,
            "record_dt",
            self.record_dt,
            self.record_dt,
        )?;
        check_monitor(&self.monitor)?;
        if self.integrator == Integrator::ExactFlow {
            return Err(ParamError::new(
                "integrator",
                "ExactFlow",
                "a numerical method (Rk4 or Dopri5): a continuous-time run integrates the \
                 controller's states, which have no closed-form flow",
            ));
        }
        grid.check_work(&self.budget, &self.integrator, self.event_tolerance)
    }
}

/// The index of the last sample `t0 + k dt <= t_end`, computed in `f64` with a relative
/// tolerance so that `f32` round-off in `k dt` does not drop the final sample.
pub(crate) fn last_index<T: Real>(t0: T, t_end: T, dt: T) -> usize {
    let n = (to_f64(t_end) - to_f64(t0)) / to_f64(dt);
    (n + 1e-6 * n.max(1.0)).floor() as usize
}
