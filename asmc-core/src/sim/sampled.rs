//! The sampled (zero-order-hold) driver.

use super::config::{last_index, ControllerUpdate, SampledConfig};
use super::integrate::{integrate, Integrator, StepStats};
use super::monitor::output_checked;
use super::observe::{Observer, Sample};
use super::stop::{Outcome, Stop};
use crate::controller::FeedbackController;
use crate::error::ParamError;
use crate::plant::{Plant, Sensor};
use crate::real::{c, to_f64, Real};
use crate::state::StateSpace;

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
