//! The continuous-time driver.

use super::config::{last_index, ContinuousConfig};
use super::integrate::{integrate, StepStats};
use super::monitor::output_checked;
use super::observe::{Observer, Sample};
use super::stop::{Outcome, Stop};
use crate::controller::{Evaluation, FeedbackController};
use crate::error::ParamError;
use crate::plant::Plant;
use crate::real::{c, to_f64, Real};
use nalgebra::SVector;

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
