//! The sampled (zero-order-hold) loop: [`SampledSimulator`] and its one-call driver
//! [`run_sampled`].

use super::config::{ControllerUpdate, SampledConfig};
use super::exact;
use super::integrate::{integrate_segment, Integrator, Segment, StepStats};
use super::locate::Halt;
use super::monitor::output_checked;
use super::observe::{Observer, ObserverRef, Sample};
use super::progress::{self, GridLoop, Progress, Status};
use super::stop::{Outcome, Stop};
use crate::controller::FeedbackController;
use crate::error::ParamError;
use crate::plant::{Plant, Sensor};
use crate::real::{to_f64, Real};
use crate::state::StateSpace;
use nalgebra::SVector;

/// A sampled closed loop that can be advanced in pieces: a controller sampling at `fs` through
/// a [`Sensor`], its command held over a continuous plant (see the [module docs](super) for the
/// loop).
///
/// It holds the loop's state explicitly between calls: the time and sample index, the plant's
/// and the controller's states, the counters and the integrator's step-size memory, so that a
/// run advanced in several pieces is bit-for-bit the run made in one
/// ([`run_sampled`] is `new` + [`finish`](Self::finish)).
///
/// The simulator rests at sample instants `t_k = t0 + k / fs`, with the sample at `t_k` pending:
/// [`advance_to(t)`](Self::advance_to) takes every sample before `t` and integrates up to the
/// last instant `t_k <= t`, without ever splitting a hold interval; a target at or after
/// `t_end` takes the last sample and ends the run.
///
/// ```
/// use asmc_core::sim::{SampledConfig, SampledSimulator, Recorder, Status, Stop};
/// use asmc_core::{leakage_law, FnModel, LeakageLawParams, OutputLost, PerfectSensor, Plant};
/// use nalgebra::{Matrix1, Vector1};
///
/// /// `xdot = -0.2 + u`, the held command latched in the state.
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
/// let cfg = SampledConfig::new(2.0, 50.0)?;
/// let x0 = (Vector1::new(0.5), Vector1::zeros());
/// let mut sim = SampledSimulator::new(&Drifting, &law, PerfectSensor, Recorder::default(), x0, &cfg)?;
///
/// // First piece: samples 0..=49 taken, resting at t = 1 with the sample there pending.
/// assert_eq!(sim.advance_to(1.0)?, Status::Reached);
/// assert_eq!((sim.time(), sim.sample_index(), sim.samples()), (1.0, 50, 50));
/// let x_mid = sim.plant_state().0[0];
/// assert!(x_mid.abs() < 0.5);
///
/// // Second piece, to the end: the same run as one `run_sampled`.
/// let Status::Ended(out) = sim.advance_to(2.0)? else { unreachable!() };
/// assert_eq!(out.stop, Stop::Completed);
/// assert_eq!(out.samples, 101);
/// assert_eq!(sim.observer().rows.len(), 101);
/// # Ok::<(), asmc_core::ParamError>(())
/// ```
#[derive(Debug)]
pub struct SampledSimulator<'a, T, const N: usize, P, C, Se, O>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
{
    plant: &'a P,
    ctrl: &'a C,
    sensor: Se,
    observer: O,
    cfg: SampledConfig<T, N>,
    progress: Progress<T>,
    plant_state: P::State,
    /// `None` only when the run ended at initialisation.
    ctrl_state: Option<C::State>,
    /// The measurement taken at `t0` to initialise the controller, used by sample 0.
    first_measurement: Option<SVector<T, N>>,
    /// The checked output at the pending sample's instant, when the hold that ended there
    /// already computed it (the exact flow checks the output at the hold's end): valid when
    /// `has_checked_output`. Two fields rather than an `Option`, so that the vector is stored
    /// and read back whole (an `Option`'s copies read its tag and its first component as one
    /// vector, which waits for the two stores that wrote them: a failed store forwarding).
    checked_output: SVector<T, N>,
    has_checked_output: bool,
}

impl<'a, T, const N: usize, P, C, Se, O> SampledSimulator<'a, T, N, P, C, Se, O>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    Se: Sensor<T, N>,
    O: Observer<T, N, P::State, C::State>,
{
    /// Checks the settings, starts the observer, measures the plant at `t0` and initialises the
    /// controller. Returns `Err` only for invalid settings; a run that cannot start (output lost,
    /// controller error at `t0`) is ended at once, with that [`Stop`] in its
    /// [`outcome`](Self::outcome).
    pub fn new(
        plant: &'a P,
        ctrl: &'a C,
        sensor: Se,
        observer: O,
        x0: P::State,
        cfg: &SampledConfig<T, N>,
    ) -> Result<Self, ParamError> {
        cfg.check()?;
        plant.check_sampling(cfg.fs)?;
        if cfg.integrator == Integrator::ExactFlow {
            let mut probe = x0.clone();
            plant
                .exact_flow(cfg.t0, cfg.t0, &mut probe)
                .map_err(|e| {
                    ParamError::new(
                        "integrator",
                        "ExactFlow",
                        format_args!(
                            "a plant with a closed-form flow (Plant::exact_flow); this one has none: {}",
                            e.reason
                        ),
                    )
                })?;
        }
        let period = T::one() / cfg.fs;
        if cfg.update == ControllerUpdate::ForwardEuler {
            ctrl.check_step(period)?;
        }
        let mut sim = Self {
            plant,
            ctrl,
            sensor,
            observer,
            cfg: *cfg,
            progress: Progress::new(cfg.t0, cfg.t_end, period),
            plant_state: x0,
            ctrl_state: None,
            first_measurement: None,
            checked_output: SVector::zeros(),
            has_checked_output: false,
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
        let xm = sim.sensor.measure(t, &x);
        match ctrl.initial_state(t, &xm) {
            Ok(cs) => {
                sim.ctrl_state = Some(cs);
                sim.first_measurement = Some(xm);
            }
            Err(e) => {
                sim.end(Stop::Controller(e), t);
            }
        }
        Ok(sim)
    }

    /// Advances to the last sample instant `t_k <= t` (taking every sample before it), or to the
    /// end of the run if `t >= t_end`, stopping early at a stop event. Can be called again with
    /// a later target; once the run has ended it returns [`Status::Ended`] again.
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

    /// Takes the pending sample `k` at `t`: the output (already checked at the end of an
    /// exact-flow hold), the measurement, the controller, the observer. Returns the command to
    /// hold and the controller's state after the hold (forward Euler's next state, or the
    /// evaluation's state to integrate from); `Err((stop, t))` when the run ends here (at the
    /// last sample, [`Stop::Completed`]).
    ///
    /// Inlined into both hold paths, so that the evaluation is observed where the controller
    /// wrote it and only the command and the state are carried on.
    #[inline(always)]
    fn sample(&mut self, k: usize, t: T, cs: &C::State) -> Result<Held<T, N, C::State>, (Stop, T)> {
        let x = if self.has_checked_output {
            self.has_checked_output = false;
            self.checked_output
        } else {
            output_checked(self.plant, &self.cfg.monitor, t, &self.plant_state)
                .map_err(|s| (s, t))?
        };
        let meas = match self.first_measurement.take() {
            Some(m) => m,
            None => self.sensor.measure(t, &x),
        };
        let res = match self.cfg.update {
            ControllerUpdate::ForwardEuler => self.ctrl.step(t, &meas, cs, self.progress.dt),
            ControllerUpdate::IntegratedOverHold => {
                self.ctrl.evaluate(t, &meas, cs).map(|ev| (ev, ev.state))
            }
        };
        let (ev, next_cs) = match &res {
            Ok(r) => r,
            Err(e) => return Err((Stop::Controller(*e), t)),
        };
        let flow = self.observer.observe(&Sample {
            t,
            plant: &self.plant_state,
            x,
            measured: meas,
            eval: ev,
        });
        self.progress.samples += 1;
        self.progress.clamps.note(to_f64(t), ev.signals.clamped);
        if flow.is_break() {
            return Err((Stop::Observer { t: to_f64(t) }, t));
        }
        if k == self.progress.last {
            return Err((Stop::Completed, t));
        }
        Ok(Held {
            u: ev.u,
            next_cs: *next_cs,
        })
    }

    /// Takes sample `k` and, unless it is the last, moves the plant over its hold interval to
    /// `t_{k+1}` by the plant's exact flow ([`Integrator::ExactFlow`]; forward Euler, which
    /// [`SampledConfig::check`] requires with it). `Err((stop, t))` when the run ends here.
    ///
    /// The exact flow's own path, apart from [`sample_and_hold`](Self::sample_and_hold)'s
    /// integrators: a hold is the sample, the latch, one flow and one check of the output (the
    /// next sample's), with the stops' work out of line ([`exact::flow_with_events`]).
    #[inline]
    fn sample_and_flow(&mut self, cs: &mut C::State) -> Result<(), (Stop, T)> {
        let k = self.progress.k;
        let t = self.progress.grid_time(k);
        let held = self.sample(k, t, cs)?;
        let t_next = self.progress.grid_time(k + 1);
        self.flow_hold(t, t_next, &held.u, held.next_cs, cs)
    }

    /// Takes sample `k` and, unless it is the last, integrates its hold interval to `t_{k+1}`
    /// with RK4 or Dopri5 (and the controller's state with it for
    /// [`ControllerUpdate::IntegratedOverHold`]). `Err((stop, t))` when the run ends here.
    #[inline(never)]
    fn sample_and_hold(&mut self, cs: &mut C::State) -> Result<(), (Stop, T)> {
        let plant = self.plant;
        let ctrl = self.ctrl;
        let k = self.progress.k;
        let t = self.progress.grid_time(k);
        let Held { u, next_cs } = self.sample(k, t, cs)?;
        let t_next = self.progress.grid_time(k + 1);
        let monitor = &self.cfg.monitor;
        let ps = plant.apply_command(t, &self.plant_state, &u);
        let (h, stats) = (&mut self.progress.h, &mut self.progress.stats);
        let seg = Segment {
            method: &self.cfg.integrator,
            max_steps: self.cfg.budget.max_steps,
            event_tol: Some(self.cfg.event_tolerance),
        };
        let checked = |tt: T, s: &P::State| output_checked(plant, monitor, tt, s).map(|_| ());
        let (ps, next_cs) = match self.cfg.update {
            ControllerUpdate::ForwardEuler => {
                let ps = integrate_with_events(
                    plant,
                    &seg,
                    t,
                    t_next,
                    ps,
                    |s| s,
                    |s| s,
                    h,
                    stats,
                    &mut |tt, s| Ok(plant.derivative(tt, s)),
                    &mut |tt, s: &mut P::State| checked(tt, s).map(|_| false),
                    &mut |tt, s: &P::State| checked(tt, s),
                );
                match ps {
                    Ok(ps) => (ps, next_cs),
                    Err(halt) => {
                        self.plant_state = halt.state;
                        return Err(self.stopped(halt.reason, halt.t));
                    }
                }
            }
            ControllerUpdate::IntegratedOverHold => match integrate_with_events(
                plant,
                &seg,
                t,
                t_next,
                (ps, next_cs),
                |s| &s.0,
                |s| &mut s.0,
                h,
                stats,
                &mut |tt, s: &(P::State, C::State)| {
                    let x = output_checked(plant, monitor, tt, &s.0)?;
                    let ev = ctrl
                        .evaluate_stage(tt, &x, &s.1)
                        .map_err(Stop::Controller)?;
                    Ok((plant.derivative(tt, &s.0), ev.derivative))
                },
                &mut |tt, s: &mut (P::State, C::State)| checked(tt, &s.0).map(|_| false),
                &mut |tt, s: &(P::State, C::State)| checked(tt, &s.0),
            ) {
                Ok(r) => r,
                Err(halt) => {
                    self.plant_state = halt.state.0;
                    *cs = halt.state.1;
                    return Err(self.stopped(halt.reason, halt.t));
                }
            },
        };
        self.plant_state = ps;
        *cs = next_cs;
        self.progress.k = k + 1;
        self.progress.t = t_next;
        Ok(())
    }

    /// The hold `[t, t_next]` on the plant's exact flow ([`Integrator::ExactFlow`]): the command
    /// `u` latched and the plant state moved in place, the controller's state then `next_cs`.
    #[inline]
    fn flow_hold(
        &mut self,
        t: T,
        t_next: T,
        u: &SVector<T, N>,
        next_cs: C::State,
        cs: &mut C::State,
    ) -> Result<(), (Stop, T)> {
        let plant = self.plant;
        let monitor = &self.cfg.monitor;
        plant.latch_command(t, &mut self.plant_state, u);
        let seg = Segment {
            method: &self.cfg.integrator,
            max_steps: self.cfg.budget.max_steps,
            event_tol: Some(self.cfg.event_tolerance),
        };
        let mut check = |tt: T, s: &P::State| output_checked(plant, monitor, tt, s);
        match exact::flow_with_events(
            plant,
            &seg,
            t,
            t_next,
            &mut self.plant_state,
            &mut self.progress.stats,
            &mut check,
        ) {
            // The output at `t_next`, checked there: the next sample's, not computed again.
            Ok(Some(x)) => {
                self.checked_output = x;
                self.has_checked_output = true;
            }
            Ok(None) => {}
            Err(halt) => {
                self.plant_state = halt.state;
                return Err(self.stopped(halt.reason, halt.t));
            }
        }
        *cs = next_cs;
        self.progress.k += 1;
        self.progress.t = t_next;
        Ok(())
    }

    /// Moves the clock to `t`, where the run stops (a located event inside a hold), for the
    /// caller to end the run there.
    fn stopped(&mut self, stop: Stop, t: T) -> (Stop, T) {
        self.progress.t = t;
        (stop, t)
    }

    /// The current time: the sample instant `t_k` whose sample is pending (after the run has
    /// ended, the time where it stopped: a stop event inside a hold is located there).
    pub fn time(&self) -> T {
        self.progress.t
    }
    /// The index `k` of the pending sample.
    pub fn sample_index(&self) -> usize {
        self.progress.k
    }
    /// The plant's state at [`time`](Self::time), the command of the previous sample latched
    /// (after a stop inside a hold, the located state).
    pub fn plant_state(&self) -> &P::State {
        &self.plant_state
    }
    /// The controller's state for the pending sample; `None` if the run ended at
    /// initialisation.
    pub fn controller_state(&self) -> Option<&C::State> {
        self.ctrl_state.as_ref()
    }
    /// Samples taken (and observed) so far.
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
    pub fn config(&self) -> &SampledConfig<T, N> {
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
    /// The sensor.
    pub fn sensor(&self) -> &Se {
        &self.sensor
    }
    /// Gives back the sensor and the observer.
    pub fn into_parts(self) -> (Se, O) {
        (self.sensor, self.observer)
    }
}

impl<'a, T, const N: usize, P, C, Se, O> GridLoop<T> for SampledSimulator<'a, T, N, P, C, Se, O>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    Se: Sensor<T, N>,
    O: Observer<T, N, P::State, C::State>,
{
    fn progress(&self) -> &Progress<T> {
        &self.progress
    }
    #[inline]
    fn instant(&mut self) -> Option<Result<(), (Stop, T)>> {
        let mut cs = self.ctrl_state?;
        let r = if self.cfg.integrator == Integrator::ExactFlow {
            self.sample_and_flow(&mut cs)
        } else {
            self.sample_and_hold(&mut cs)
        };
        self.ctrl_state = Some(cs);
        Some(r)
    }
    fn end(&mut self, stop: Stop, t: T) -> Outcome {
        let outcome = self.progress.end(stop, t);
        self.observer.finish(&outcome);
        outcome
    }
}

/// What a sample hands to its hold: the command `u` and the controller's state after the hold
/// (see [`SampledSimulator::sample`]).
struct Held<T: Real, const N: usize, CS> {
    u: SVector<T, N>,
    next_cs: CS,
}

/// A borrowed sensor, so that [`run_sampled`] can lend its `&mut` sensor to the simulator.
struct SensorRef<'s, Se>(&'s mut Se);

impl<T: Real, const N: usize, Se: Sensor<T, N>> Sensor<T, N> for SensorRef<'_, Se> {
    #[inline]
    fn measure(&mut self, t: T, x: &SVector<T, N>) -> SVector<T, N> {
        self.0.measure(t, x)
    }
}

/// Runs a sampled (ZOH) controller over a continuous plant from plant state `x0`: a
/// [`SampledSimulator`] run to the end in one call.
///
/// Returns `Err` only for invalid settings; how the run ended (completed, constraint violated,
/// output lost, controller error, observer) is the [`Outcome`]'s `stop`.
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
    let (sensor, observer) = (SensorRef(sensor), ObserverRef(observer));
    Ok(SampledSimulator::new(plant, ctrl, sensor, observer, x0, cfg)?.finish())
}

/// Integrates a plant-side segment `[ta, tb]`, splitting at plant events, locating a stop
/// event inside its step (`check` is `after`'s test without side effects).
#[allow(clippy::too_many_arguments)]
fn integrate_with_events<T, const N: usize, P, S, F, A, K>(
    plant: &P,
    seg: &Segment<'_, T>,
    ta: T,
    tb: T,
    y: S,
    plant_of: fn(&S) -> &P::State,
    plant_of_mut: fn(&mut S) -> &mut P::State,
    h: &mut T,
    stats: &mut StepStats,
    f: &mut F,
    after: &mut A,
    check: &mut K,
) -> Result<S, Halt<T, S, Stop>>
where
    T: Real,
    P: Plant<T, N>,
    S: StateSpace<T>,
    F: FnMut(T, &S) -> Result<S, Stop>,
    A: FnMut(T, &mut S) -> Result<bool, Stop>,
    K: FnMut(T, &S) -> Result<(), Stop>,
{
    let mut t = ta;
    let mut y = y;
    loop {
        let next = plant
            .next_event(t, plant_of(&y))
            .filter(|&te| te > t && te < tb);
        let seg_end = next.unwrap_or(tb);
        y = integrate_segment(seg, t, seg_end, y, h, stats, f, after, check)?;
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
