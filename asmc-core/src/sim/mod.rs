//! Hybrid simulation: a sampled controller with zero-order hold over a continuous plant, and a
//! continuous-time mode in which the controller's states are integrated with the plant.
//!
//! Sampled mode, per sample `k` at `t_k = t0 + k/fs`: the plant's output is measured (through a
//! [`Sensor`]), the controller is evaluated, the command is latched into the plant, and the hold
//! interval `[t_k, t_k+1]` is integrated on its own (split at plant events), so no integrator
//! stage ever sees the next command. The controller's states advance by one forward-Euler step
//! per sample ([`ControllerUpdate::ForwardEuler`], what a deployed discrete controller does) or,
//! as an explicit alternative, are integrated with the plant over the hold with the true state
//! ([`ControllerUpdate::IntegratedOverHold`], an analogue integrator behind a sampled command).

mod integrate;

pub use integrate::{integrate, Integrator, StepStats};

use crate::controller::{Evaluation, FeedbackController};
use crate::error::{ControlError, ParamError};
use crate::plant::{Plant, Sensor};
use crate::real::{c, to_f64, Real};
use crate::state::StateSpace;
use crate::validate;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// How a sampled controller's states advance between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum ControllerUpdate {
    /// One forward-Euler step per sample from the sampled measurement (deployed behaviour).
    #[default]
    ForwardEuler,
    /// Integrated with the plant over each hold from the true, noise-free state.
    IntegratedOverHold,
}

/// An open box `lower < x < upper` checked after every integrator step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxMonitor<T: Real, const N: usize> {
    /// Lower bounds.
    pub lower: SVector<T, N>,
    /// Upper bounds.
    pub upper: SVector<T, N>,
}

impl<T: Real, const N: usize> BoxMonitor<T, N> {
    /// A monitor for the open box `(lower, upper)`; requires `lower < upper` componentwise.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// let m = asmc_core::sim::BoxMonitor::new(Vector2::new(-1.0, -1.0), Vector2::new(1.0, 2.0)).unwrap();
    /// assert!(m.violation(0.0, &Vector2::new(0.0, 0.0)).is_none());
    /// assert!(m.violation(0.0, &Vector2::new(0.0, 2.0)).is_some());
    /// ```
    pub fn new(lower: SVector<T, N>, upper: SVector<T, N>) -> Result<Self, ParamError> {
        for i in 0..N {
            if !(lower[i] < upper[i]) {
                return Err(ParamError::new(
                    format!("upper[{i}]"),
                    to_f64(upper[i]),
                    format!("> lower[{i}] = {}", to_f64(lower[i])),
                ));
            }
        }
        Ok(Self { lower, upper })
    }
    /// The first violated component, as a stop reason.
    pub fn violation(&self, t: T, x: &SVector<T, N>) -> Option<Stop> {
        (0..N)
            .find(|&i| !(x[i] > self.lower[i] && x[i] < self.upper[i]))
            .map(|i| Stop::ConstraintViolated {
                t: to_f64(t),
                component: i,
                value: to_f64(x[i]),
                lower: to_f64(self.lower[i]),
                upper: to_f64(self.upper[i]),
            })
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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
}

impl Stop {
    /// The time of the stop, `None` for a completed run.
    pub fn time(&self) -> Option<f64> {
        match *self {
            Stop::Completed => None,
            Stop::ConstraintViolated { t, .. }
            | Stop::OutputLost { t, .. }
            | Stop::NonFinite { t, .. } => Some(t),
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
        }
    }
}

/// How a run ended, with counters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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

/// One observation.
#[derive(Debug)]
pub struct Sample<'a, T: Real, const N: usize, PS, CS> {
    /// Time.
    pub t: T,
    /// The plant's full state.
    pub plant: &'a PS,
    /// The true controlled state.
    pub x: SVector<T, N>,
    /// What the controller measured.
    pub measured: SVector<T, N>,
    /// The controller's evaluation (command, signals, state).
    pub eval: &'a Evaluation<T, N, CS>,
}

/// Receives every observation of a run.
pub trait Observer<T: Real, const N: usize, PS, CS> {
    /// Called at every sample (sampled mode) or record time (continuous mode).
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>);
}

impl<T: Real, const N: usize, PS, CS> Observer<T, N, PS, CS> for () {
    fn observe(&mut self, _s: &Sample<'_, T, N, PS, CS>) {}
}

impl<T: Real, const N: usize, PS, CS, F: FnMut(&Sample<'_, T, N, PS, CS>)> Observer<T, N, PS, CS>
    for F
{
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>) {
        self(s)
    }
}

/// One recorded row: time, `x`, `zeta`, `sigma`, the gain's magnitude and `u`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Record<T: Real, const N: usize> {
    /// Time.
    pub t: T,
    /// True `x`.
    pub x: SVector<T, N>,
    /// Measured `x`.
    pub measured: SVector<T, N>,
    /// `zeta`.
    pub zeta: SVector<T, N>,
    /// `sigma`.
    pub sigma: SVector<T, N>,
    /// `e = sigma - kappa`.
    pub e: SVector<T, N>,
    /// Gain magnitude.
    pub gain: T,
    /// Command.
    pub u: SVector<T, N>,
}

/// An observer that keeps every [`Record`].
#[derive(Debug, Clone, Default)]
pub struct Recorder<T: Real, const N: usize> {
    /// The rows, in time order.
    pub rows: Vec<Record<T, N>>,
}

impl<T: Real, const N: usize, PS, CS> Observer<T, N, PS, CS> for Recorder<T, N> {
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>) {
        let g = &s.eval.signals;
        self.rows.push(Record {
            t: s.t,
            x: s.x,
            measured: s.measured,
            zeta: g.zeta,
            sigma: g.sigma,
            e: g.e,
            gain: g.gain.magnitude(&g.e),
            u: s.eval.u,
        });
    }
}

/// Settings of a sampled run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    fn check(&self) -> Result<(), ParamError> {
        validate::positive("fs", self.fs)?;
        check_run(self.t0, self.t_end, &self.integrator)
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    fn check(&self) -> Result<(), ParamError> {
        validate::positive("record_dt", self.record_dt)?;
        check_run(self.t0, self.t_end, &self.integrator)
    }
}

/// The index of the last sample `t0 + k dt <= t_end`, computed in `f64` with a relative
/// tolerance so that `f32` round-off in `k dt` does not drop the final sample.
fn last_index<T: Real>(t0: T, t_end: T, dt: T) -> usize {
    let n = (to_f64(t_end) - to_f64(t0)) / to_f64(dt);
    (n + 1e-6 * n.max(1.0)).floor() as usize
}

fn output_checked<T: Real, const N: usize, P: Plant<T, N>>(
    plant: &P,
    monitor: &Option<BoxMonitor<T, N>>,
    t: T,
    ps: &P::State,
) -> Result<SVector<T, N>, Stop> {
    if !ps.is_finite() {
        return Err(Stop::NonFinite {
            t: to_f64(t),
            what: "plant state",
        });
    }
    let x = plant.output(t, ps).map_err(|e| Stop::OutputLost {
        t: to_f64(t),
        reason: e.reason,
    })?;
    if let Some(m) = monitor {
        if let Some(stop) = m.violation(t, &x) {
            return Err(stop);
        }
    }
    Ok(x)
}

/// Integrates a plant-side segment `[ta, tb]`, splitting at plant events.
#[allow(clippy::too_many_arguments)]
fn integrate_with_events<T, const N: usize, P, S, F, A>(
    plant: &P,
    method: &Integrator<T>,
    ta: T,
    tb: T,
    y: S,
    plant_of: fn(&S) -> &P::State,
    plant_of_mut: fn(&mut S) -> &mut P::State,
    h: &mut T,
    stats: &mut StepStats,
    mut f: F,
    mut after: A,
) -> Result<S, Stop>
where
    T: Real,
    P: Plant<T, N>,
    S: StateSpace<T>,
    F: FnMut(T, &S) -> Result<S, Stop>,
    A: FnMut(T, &mut S) -> Result<bool, Stop>,
{
    let mut t = ta;
    let mut y = y;
    loop {
        let next = plant
            .next_event(t, plant_of(&y))
            .filter(|&te| te > t && te < tb);
        let seg_end = next.unwrap_or(tb);
        y = integrate(method, t, seg_end, y, h, stats, &mut f, &mut after)?;
        t = seg_end;
        match next {
            Some(te) => {
                let ps = plant.on_event(te, plant_of(&y));
                *plant_of_mut(&mut y) = ps;
            }
            None => return Ok(y),
        }
    }
}

/// Runs a sampled (ZOH) controller over a continuous plant from plant state `x0`.
///
/// Returns `Err` only for invalid settings; how the run ended (completed, constraint violated,
/// output lost, controller error) is the [`Outcome`]'s `stop`.
pub fn run_sampled<T, const N: usize, P, C, Se, O>(
    plant: &P,
    ctrl: &C,
    sensor: &mut Se,
    observer: &mut O,
    x0: P::State,
    cfg: &SampledConfig<T, N>,
) -> Result<Outcome, ParamError>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    Se: Sensor<T, N>,
    O: Observer<T, N, P::State, C::State>,
{
    cfg.check()?;
    plant.check_sampling(cfg.fs)?;
    let period = T::one() / cfg.fs;
    if cfg.update == ControllerUpdate::ForwardEuler {
        ctrl.check_step(period)?;
    }
    let mut stats = StepStats::default();
    let mut h = T::zero();
    let mut samples = 0usize;
    let mut ps = x0;
    let mut t = cfg.t0;
    let finish = |stop: Stop, t: T, samples: usize, stats: StepStats| Outcome {
        t_end: stop.time().unwrap_or(to_f64(t)),
        stop,
        samples,
        steps: stats,
    };

    let x = match output_checked(plant, &cfg.monitor, t, &ps) {
        Ok(x) => x,
        Err(s) => return Ok(finish(s, t, 0, stats)),
    };
    let xm = sensor.measure(t, &x);
    let mut cs = match ctrl.initial_state(t, &xm) {
        Ok(s) => s,
        Err(e) => return Ok(finish(Stop::Controller(e), t, 0, stats)),
    };
    let last = last_index(cfg.t0, cfg.t_end, period);
    let mut k: usize = 0;
    let mut xm = Some(xm);
    loop {
        t = cfg.t0 + period * c::<T>(k as f64);
        let x = match output_checked(plant, &cfg.monitor, t, &ps) {
            Ok(x) => x,
            Err(s) => return Ok(finish(s, t, samples, stats)),
        };
        let meas = xm.take().unwrap_or_else(|| sensor.measure(t, &x));
        let res = match cfg.update {
            ControllerUpdate::ForwardEuler => ctrl.step(t, &meas, &cs, period),
            ControllerUpdate::IntegratedOverHold => {
                ctrl.evaluate(t, &meas, &cs).map(|ev| (ev, ev.state))
            }
        };
        let (ev, next_cs) = match res {
            Ok(r) => r,
            Err(e) => return Ok(finish(Stop::Controller(e), t, samples, stats)),
        };
        observer.observe(&Sample {
            t,
            plant: &ps,
            x,
            measured: meas,
            eval: &ev,
        });
        samples += 1;
        if k == last {
            return Ok(finish(Stop::Completed, t, samples, stats));
        }
        let t_next = cfg.t0 + period * c::<T>((k + 1) as f64);
        ps = plant.apply_command(t, &ps, &ev.u);
        let monitor = &cfg.monitor;
        match cfg.update {
            ControllerUpdate::ForwardEuler => {
                let r = integrate_with_events(
                    plant,
                    &cfg.integrator,
                    t,
                    t_next,
                    ps,
                    |s| s,
                    |s| s,
                    &mut h,
                    &mut stats,
                    |tt, s| Ok(plant.derivative(tt, s)),
                    |tt, s: &mut P::State| output_checked(plant, monitor, tt, s).map(|_| false),
                );
                match r {
                    Ok(p) => ps = p,
                    Err(s) => return Ok(finish(s, t_next, samples, stats)),
                }
                cs = next_cs;
            }
            ControllerUpdate::IntegratedOverHold => {
                let r = integrate_with_events(
                    plant,
                    &cfg.integrator,
                    t,
                    t_next,
                    (ps, next_cs),
                    |s| &s.0,
                    |s| &mut s.0,
                    &mut h,
                    &mut stats,
                    |tt, s: &(P::State, C::State)| {
                        let x = output_checked(plant, monitor, tt, &s.0)?;
                        let ev = ctrl
                            .evaluate_stage(tt, &x, &s.1)
                            .map_err(Stop::Controller)?;
                        Ok((plant.derivative(tt, &s.0), ev.derivative))
                    },
                    |tt, s: &mut (P::State, C::State)| {
                        output_checked(plant, monitor, tt, &s.0).map(|_| false)
                    },
                );
                match r {
                    Ok((p, cstate)) => {
                        ps = p;
                        cs = cstate;
                    }
                    Err(s) => return Ok(finish(s, t_next, samples, stats)),
                }
            }
        }
        k += 1;
    }
}

/// Runs a continuous-time closed loop: the controller is evaluated at every integrator stage
/// ([`FeedbackController::evaluate_stage`]) and its states are integrated with the plant.
/// Discrete transitions of the controller (phase switches) are taken after every accepted step.
/// A trial stage outside the controller's domain (a box wall, a barrier) makes Dopri5 reject and
/// shorten the step; reaching it at an accepted point stops the run. A barrier is therefore a
/// stop in this mode whatever the policy: in continuous time the theory says it is never
/// reached, and restarting (Remark 8) is a remedy for sampled loops. Observations at
/// `t0 + k record_dt`.
///
/// Requires a plant with a memoryless input ([`Plant::memoryless_input`]).
pub fn run_continuous<T, const N: usize, P, C, O>(
    plant: &P,
    ctrl: &C,
    observer: &mut O,
    x0: P::State,
    cfg: &ContinuousConfig<T, N>,
) -> Result<Outcome, ParamError>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    O: Observer<T, N, P::State, C::State>,
{
    cfg.check()?;
    if !plant.memoryless_input() {
        return Err(ParamError::new(
            "plant",
            "a plant with input memory (delay)",
            "a memoryless input for continuous-time control",
        ));
    }
    let mut stats = StepStats::default();
    let mut h = T::zero();
    let mut samples = 0usize;
    let finish = |stop: Stop, t: T, samples: usize, stats: StepStats| Outcome {
        t_end: stop.time().unwrap_or(to_f64(t)),
        stop,
        samples,
        steps: stats,
    };
    let monitor = &cfg.monitor;
    let mut t = cfg.t0;
    let x = match output_checked(plant, monitor, t, &x0) {
        Ok(x) => x,
        Err(s) => return Ok(finish(s, t, 0, stats)),
    };
    let cs = match ctrl.initial_state(t, &x) {
        Ok(s) => s,
        Err(e) => return Ok(finish(Stop::Controller(e), t, 0, stats)),
    };
    let mut y = (x0, cs);
    let last = last_index(cfg.t0, cfg.t_end, cfg.record_dt);
    let mut k = 0usize;
    // Evaluate the controller at (t, y): the true output and the evaluation.
    type Eval<T, const N: usize, S> = (SVector<T, N>, Evaluation<T, N, S>);
    let eval_at = |tt: T, s: &(P::State, C::State)| -> Result<Eval<T, N, C::State>, Stop> {
        let x = output_checked(plant, monitor, tt, &s.0)?;
        let ev = ctrl.evaluate(tt, &x, &s.1).map_err(Stop::Controller)?;
        Ok((x, ev))
    };
    // The evaluation made after the last accepted step of the previous segment is at this
    // record point already: reuse it rather than evaluating twice (transitions are idempotent).
    let mut at_step_end: Option<(T, Eval<T, N, C::State>)> = None;
    loop {
        let reused = at_step_end
            .take()
            .filter(|(te, _)| *te == t)
            .map(|(_, r)| r);
        let (x, ev) = match reused.map_or_else(|| eval_at(t, &y), Ok) {
            Ok(r) => r,
            Err(s) => return Ok(finish(s, t, samples, stats)),
        };
        y.1 = ev.state;
        observer.observe(&Sample {
            t,
            plant: &y.0,
            x,
            measured: x,
            eval: &ev,
        });
        samples += 1;
        if k == last {
            return Ok(finish(Stop::Completed, t, samples, stats));
        }
        let t_next = cfg.t0 + cfg.record_dt * c::<T>((k + 1) as f64);
        let r = integrate(
            &cfg.integrator,
            t,
            t_next,
            y.clone(),
            &mut h,
            &mut stats,
            |tt, s: &(P::State, C::State)| {
                let x = output_checked(plant, monitor, tt, &s.0)?;
                let ev = ctrl
                    .evaluate_stage(tt, &x, &s.1)
                    .map_err(Stop::Controller)?;
                let latched = plant.apply_command(tt, &s.0, &ev.u);
                Ok((plant.derivative(tt, &latched), ev.derivative))
            },
            // Discrete transitions (phase switches, restarts) are taken after every step.
            |tt, s: &mut (P::State, C::State)| {
                let (x, ev) = eval_at(tt, s)?;
                // Report a change only when a transition was taken, so that Dopri5 keeps its
                // first-same-as-last stage otherwise.
                let changed = ev.state != s.1;
                s.1 = ev.state;
                at_step_end = Some((tt, (x, ev)));
                Ok(changed)
            },
        );
        match r {
            Ok(yn) => y = yn,
            Err(s) => return Ok(finish(s, t_next, samples, stats)),
        }
        t = t_next;
        k += 1;
    }
}
