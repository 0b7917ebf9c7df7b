//! The continuous-time loop: [`ContinuousSimulator`] and its one-call driver
//! [`run_continuous`].

use super::config::ContinuousConfig;
use super::dopri5;
use super::integrate::{integrate_segment, Integrator, Segment, StepStats};
use super::locate::Halt;
use super::monitor::{output_checked, BoxMonitor};
use super::observe::{Observer, ObserverRef, Sample};
use super::progress::{self, GridLoop, Progress, Status};
use super::stop::{Outcome, Stop};
use crate::controller::{Evaluation, FeedbackController};
use crate::error::ParamError;
use crate::plant::Plant;
use crate::real::{to_f64, Real};
use nalgebra::SVector;

mod dense_run;
use dense_run::JointPoint;

/// The true output and the controller's evaluation at one accepted point.
type Evaluated<T, const N: usize, S> = (SVector<T, N>, Evaluation<T, N, S>);

/// A continuous-time closed loop that can be advanced in pieces: the controller is evaluated
/// at every integrator stage ([`FeedbackController::evaluate_stage`]) and its states are
/// integrated with the plant's (see the [module docs](super) and [`run_continuous`]).
///
/// It holds the loop's state explicitly between calls: the time and record index, the plant's
/// and the controller's states, the counters, the integrator's step-size memory, the
/// evaluation made after the last accepted step for a controller with discrete transitions
/// (reused at the next record instant), Dopri5's carried first stage and, with dense output,
/// its last step (whose extension gives the next record instants), so that a run advanced in
/// several pieces is bit-for-bit the run made in one.
///
/// The simulator rests at record instants `t_k = t0 + k record_dt`, with the observation at
/// `t_k` pending: [`advance_to(t)`](Self::advance_to) observes every record instant before `t`
/// and integrates up to the last `t_k <= t`; a target at or after `t_end` ends the run.
///
/// ```
/// use asmc_core::sim::{ContinuousConfig, ContinuousSimulator, Status, Stop};
/// use asmc_core::{leakage_law, FnModel, LeakageLawParams, OutputLost, Plant};
/// use nalgebra::{Matrix1, Vector1};
///
/// /// `xdot = -0.2 + u`, the command latched in the state.
/// struct Drifting;
/// impl Plant<f64, 1> for Drifting {
///     type State = (Vector1<f64>, Vector1<f64>);
///     fn derivative(&self, _t: f64, s: &Self::State) -> Self::State {
///         (Vector1::new(-0.2) + s.1, Vector1::zeros())
///     }
///     fn apply_command(&self, _t: f64, s: &Self::State, u: &Vector1<f64>) -> Self::State {
///         (s.0, *u)
///     }
///     fn output(&self, _t: f64, s: &Self::State) -> Result<Vector1<f64>, OutputLost> {
///         Ok(s.0)
///     }
/// }
///
/// let model = FnModel::new(|_x: &Vector1<f64>| Matrix1::identity(), |_x: &Vector1<f64>| 0.0, 1.0)?;
/// let mut p = LeakageLawParams::paper();
/// p.gamma = Matrix1::new(1.0);
/// let law = leakage_law(model, asmc_constraints::IdentityMap, &p)?;
/// let cfg = ContinuousConfig::new(2.0, 0.1)?;
/// let x0 = (Vector1::new(0.5), Vector1::zeros());
/// let mut times = Vec::new();
/// let observer = |s: &asmc_core::sim::Sample<'_, f64, 1, _, _>| times.push(s.t);
/// let mut sim = ContinuousSimulator::new(&Drifting, &law, observer, x0, &cfg)?;
///
/// assert_eq!(sim.advance_to(1.0)?, Status::Reached);
/// assert_eq!((sim.record_index(), sim.samples()), (10, 10));
/// let Status::Ended(out) = sim.advance_to(2.0)? else { unreachable!() };
/// assert_eq!((out.stop, out.samples), (Stop::Completed, 21));
/// drop(sim);
/// assert_eq!(times.len(), 21);
/// # Ok::<(), asmc_core::ParamError>(())
/// ```
#[derive(Debug)]
pub struct ContinuousSimulator<'a, T, const N: usize, P, C, O>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
{
    plant: &'a P,
    ctrl: &'a C,
    observer: O,
    cfg: ContinuousConfig<T, N>,
    progress: Progress<T>,
    plant_state: P::State,
    /// `None` only when the run ended at initialisation.
    ctrl_state: Option<C::State>,
    /// The evaluation made after the last accepted step, or (with dense output) at the
    /// interpolated record instant to check it, with its time: at a record instant already,
    /// so it is reused there rather than evaluated twice (transitions are idempotent).
    at_step_end: Option<(T, Evaluated<T, N, C::State>)>,
    /// Dopri5's last stage of the last segment, `f` at its end: the time, the controller state
    /// it was evaluated with and the stage. The next segment starts from it when it starts
    /// there with that controller state (first-same-as-last across record instants).
    carried_stage: Option<CarriedStage<T, P::State, C::State>>,
    /// Dopri5's settings when the run uses dense output
    /// ([`ContinuousConfig::dense_output`], a Dopri5 run, a controller without transitions).
    dense: Option<dopri5::Settings<T>>,
    /// With dense output, where the integrator is (at or after the pending record instant).
    dense_point: Option<JointPoint<T, P::State, C::State>>,
}

/// The stage `f(t, (plant, controller))` at a segment's end, with its time and controller
/// state.
type CarriedStage<T, PS, CS> = (T, CS, (PS, CS));

/// Evaluates the controller at an accepted point `(t, plant, controller)`, with the true
/// output, taking its discrete transitions.
fn evaluate_at<T, const N: usize, P, C>(
    plant: &P,
    ctrl: &C,
    monitor: &Option<BoxMonitor<T, N>>,
    t: T,
    ps: &P::State,
    cs: &C::State,
) -> Result<Evaluated<T, N, C::State>, Stop>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
{
    let x = output_checked(plant, monitor, t, ps)?;
    let ev = ctrl.evaluate(t, &x, cs).map_err(Stop::Controller)?;
    Ok((x, ev))
}

/// [`integrate_segment`] over `[t0, t1]`, with Dopri5's first stage `first` (`f(t0, y0)`,
/// carried from the previous segment) and its last stage returned for the next one; the other
/// methods integrate as [`integrate_segment`] does and carry nothing.
#[allow(clippy::too_many_arguments)]
fn integrate_carrying<T, S, E, F, A, K>(
    seg: &Segment<'_, T>,
    t0: T,
    t1: T,
    y0: S,
    first: Option<S>,
    h_hint: &mut T,
    stats: &mut StepStats,
    f: &mut F,
    after: &mut A,
    check: &mut K,
) -> Result<(S, Option<S>), Halt<T, S, E>>
where
    T: Real,
    S: crate::state::StateSpace<T>,
    E: From<super::IntegrationLimit>,
    F: FnMut(T, &S) -> Result<S, E>,
    A: FnMut(T, &mut S) -> Result<bool, E>,
    K: FnMut(T, &S) -> Result<(), E>,
{
    match *seg.method {
        Integrator::Dopri5 {
            rtol,
            atol,
            max_step,
        } if t1 - t0 > T::zero() => dopri5::integrate_carrying(
            seg,
            dopri5::Settings {
                rtol,
                atol,
                max_step,
            },
            t0,
            t1,
            y0,
            first,
            h_hint,
            stats,
            f,
            after,
            check,
        ),
        _ => integrate_segment(seg, t0, t1, y0, h_hint, stats, f, after, check).map(|y| (y, None)),
    }
}

impl<'a, T, const N: usize, P, C, O> ContinuousSimulator<'a, T, N, P, C, O>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    O: Observer<T, N, P::State, C::State>,
{
    /// Checks the settings (the plant's input must be memoryless,
    /// [`Plant::memoryless_input`]), starts the observer and initialises the controller from
    /// the true output at `t0`. Returns `Err` only for invalid settings; a run that cannot start
    /// is ended at once, with that [`Stop`] in its [`outcome`](Self::outcome).
    pub fn new(
        plant: &'a P,
        ctrl: &'a C,
        observer: O,
        x0: P::State,
        cfg: &ContinuousConfig<T, N>,
    ) -> Result<Self, ParamError> {
        cfg.check()?;
        if !plant.memoryless_input() {
            return Err(ParamError::new(
                "plant",
                "a plant with input memory (delay)",
                "a memoryless input for continuous-time control",
            ));
        }
        let mut sim = Self {
            plant,
            ctrl,
            observer,
            cfg: *cfg,
            progress: Progress::new(cfg.t0, cfg.t_end, cfg.record_dt),
            plant_state: x0,
            ctrl_state: None,
            at_step_end: None,
            carried_stage: None,
            dense: match cfg.integrator {
                Integrator::Dopri5 {
                    rtol,
                    atol,
                    max_step,
                } if cfg.dense_output && !ctrl.has_discrete_transitions() => {
                    Some(dopri5::Settings {
                        rtol,
                        atol,
                        max_step,
                    })
                }
                _ => None,
            },
            dense_point: None,
        };
        let t = cfg.t0;
        sim.observer.start(t, &sim.plant_state);
        let x = match output_checked(plant, &cfg.monitor, t, &sim.plant_state) {
            Ok(x) => x,
            Err(stop) => {
                sim.end(stop, t);
                return Ok(sim);
            }
        };
        match ctrl.initial_state(t, &x) {
            Ok(cs) => sim.ctrl_state = Some(cs),
            Err(e) => {
                sim.end(Stop::Controller(e), t);
            }
        }
        Ok(sim)
    }

    /// Advances to the last record instant `t_k <= t` (observing every one before it), or to
    /// the end of the run if `t >= t_end`, stopping early at a stop event. Can be called again
    /// with a later target; once the run has ended it returns [`Status::Ended`] again.
    ///
    /// "At or before `t`" uses the relative tolerance that decides the run's last grid instant,
    /// so `advance_to(1.0)` reaches the instant meant to be `t = 1` even where `t0 + k dt`
    /// rounds to just above it. `Err` for a NaN target or one before [`time`](Self::time).
    pub fn advance_to(&mut self, t: T) -> Result<Status, ParamError> {
        progress::advance_to(self, t)
    }

    /// Runs to the end (as `advance_to(t_end)`) and returns the outcome.
    pub fn finish(&mut self) -> Outcome {
        progress::finish(self)
    }

    /// Observes record instant `k` and, unless it is the last, integrates to `t_{k+1}`.
    /// `Err((stop, t))` when the run ends here.
    fn record_and_integrate(&mut self, cs: &mut C::State) -> Result<(), (Stop, T)> {
        let plant = self.plant;
        let ctrl = self.ctrl;
        let monitor = &self.cfg.monitor;
        let k = self.progress.k;
        let t = self.progress.t;
        let reused = self
            .at_step_end
            .take()
            .filter(|(te, _)| *te == t)
            .map(|(_, r)| r);
        let (x, ev) = match reused {
            Some(r) => r,
            None => {
                evaluate_at(plant, ctrl, monitor, t, &self.plant_state, cs).map_err(|s| (s, t))?
            }
        };
        let transition = ev.state != *cs;
        *cs = ev.state;
        let flow = self.observer.observe(&Sample {
            t,
            plant: &self.plant_state,
            x,
            measured: x,
            eval: &ev,
        });
        self.progress.samples += 1;
        self.progress.clamps.note(to_f64(t), ev.signals.clamped);
        if flow.is_break() {
            return Err((Stop::Observer { t: to_f64(t) }, t));
        }
        if k == self.progress.last {
            return Err((Stop::Completed, t));
        }
        let t_next = self.progress.grid_time(k + 1);
        if let Some(set) = self.dense {
            if transition {
                // The record's evaluation changed the state, although the controller declares
                // no transitions: integrate on from the record instant, as the state now is.
                self.dense_point = None;
            }
            return self.advance_dense(&set, t, t_next, cs);
        }
        let at_step_end = &mut self.at_step_end;
        // Without discrete transitions there is nothing to take after a step: the record
        // instants evaluate on their own (the same values; the step's end was already checked
        // by its last stage, which evaluates the same law at the same point).
        let transitions = ctrl.has_discrete_transitions();
        let seg = Segment {
            method: &self.cfg.integrator,
            max_steps: self.cfg.budget.max_steps,
            event_tol: Some(self.cfg.event_tolerance),
        };
        let first = self
            .carried_stage
            .take()
            .filter(|(tc, cc, _)| *tc == t && cc == cs)
            .map(|(_, _, k)| k);
        let integrated = integrate_carrying(
            &seg,
            t,
            t_next,
            (self.plant_state.clone(), *cs),
            first,
            &mut self.progress.h,
            &mut self.progress.stats,
            &mut |tt, s: &(P::State, C::State)| {
                let x = output_checked(plant, monitor, tt, &s.0)?;
                let ev = ctrl
                    .evaluate_stage(tt, &x, &s.1)
                    .map_err(Stop::Controller)?;
                let latched = plant.apply_command(tt, &s.0, &ev.u);
                Ok((plant.derivative(tt, &latched), ev.derivative))
            },
            // Discrete transitions (phase switches, restarts) are taken after every step.
            &mut |tt, s: &mut (P::State, C::State)| {
                if !transitions {
                    return Ok(false);
                }
                let (x, ev) = evaluate_at(plant, ctrl, monitor, tt, &s.0, &s.1)?;
                // Report a change only when a transition was taken, so that Dopri5 keeps its
                // first-same-as-last stage otherwise.
                let changed = ev.state != s.1;
                s.1 = ev.state;
                *at_step_end = Some((tt, (x, ev)));
                Ok(changed)
            },
            // The same test without the transition, for event location.
            &mut |tt, s: &(P::State, C::State)| {
                evaluate_at(plant, ctrl, monitor, tt, &s.0, &s.1).map(|_| ())
            },
        );
        let ((ps, next_cs), last_stage) = match integrated {
            Ok(r) => r,
            Err(halt) => {
                // Stopped inside the segment: at the located point.
                self.plant_state = halt.state.0;
                *cs = halt.state.1;
                self.progress.t = halt.t;
                return Err((halt.reason, halt.t));
            }
        };
        self.plant_state = ps;
        *cs = next_cs;
        self.carried_stage = last_stage.map(|k| (t_next, next_cs, k));
        self.progress.k = k + 1;
        self.progress.t = t_next;
        Ok(())
    }

    /// The current time: the record instant `t_k` whose observation is pending (after the run
    /// has ended, the time where it stopped: a stop event inside a step is located there).
    pub fn time(&self) -> T {
        self.progress.t
    }
    /// The index `k` of the pending record instant.
    pub fn record_index(&self) -> usize {
        self.progress.k
    }
    /// The plant's state at [`time`](Self::time) (after a stop inside a step, the located
    /// state).
    pub fn plant_state(&self) -> &P::State {
        &self.plant_state
    }
    /// The controller's state at [`time`](Self::time) (after the transitions of the last
    /// accepted step); `None` if the run ended at initialisation.
    pub fn controller_state(&self) -> Option<&C::State> {
        self.ctrl_state.as_ref()
    }
    /// Observations made so far.
    pub fn samples(&self) -> usize {
        self.progress.samples
    }
    /// The integrator's counters so far.
    pub fn step_stats(&self) -> StepStats {
        self.progress.stats
    }
    /// The adaptive integrator's step-size memory (zero before its first step, and for RK4).
    pub fn step_size(&self) -> T {
        self.progress.h
    }
    /// The settings of the run.
    pub fn config(&self) -> &ContinuousConfig<T, N> {
        &self.cfg
    }
    /// How the run ended, once it has.
    pub fn outcome(&self) -> Option<Outcome> {
        self.progress.outcome
    }
    /// The observer.
    pub fn observer(&self) -> &O {
        &self.observer
    }
    /// The observer, mutably.
    pub fn observer_mut(&mut self) -> &mut O {
        &mut self.observer
    }
    /// Gives back the observer.
    pub fn into_observer(self) -> O {
        self.observer
    }
}

impl<'a, T, const N: usize, P, C, O> GridLoop<T> for ContinuousSimulator<'a, T, N, P, C, O>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    O: Observer<T, N, P::State, C::State>,
{
    fn progress(&self) -> &Progress<T> {
        &self.progress
    }
    fn instant(&mut self) -> Option<Result<(), (Stop, T)>> {
        let mut cs = self.ctrl_state?;
        let r = self.record_and_integrate(&mut cs);
        self.ctrl_state = Some(cs);
        Some(r)
    }
    fn end(&mut self, stop: Stop, t: T) -> Outcome {
        let outcome = self.progress.end(stop, t);
        self.observer.finish(&outcome);
        outcome
    }
}

/// Runs a continuous-time closed loop to the end in one call (a [`ContinuousSimulator`]): the
/// controller is evaluated at every integrator stage ([`FeedbackController::evaluate_stage`])
/// and its states are integrated with the plant.
/// Discrete transitions of the controller (phase switches) are taken after every accepted step.
/// A trial stage outside the controller's domain (a box wall, a barrier) makes Dopri5 reject and
/// shorten the step; reaching it at an accepted point stops the run. A barrier is therefore a
/// stop in this mode whatever the policy: in continuous time the theory says it is never
/// reached, and restarting (Remark 8) is a remedy for sampled loops. Observations at
/// `t0 + k record_dt`: the ends of Dopri5's steps, or with dense output
/// ([`ContinuousConfig::dense_output`]) interpolated inside them.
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
    Ok(ContinuousSimulator::new(plant, ctrl, ObserverRef(observer), x0, cfg)?.finish())
}
