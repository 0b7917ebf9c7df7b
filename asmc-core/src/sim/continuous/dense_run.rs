//! The continuous simulator's loop with dense output
//! ([`ContinuousConfig::dense_output`](crate::sim::ContinuousConfig::dense_output)):
//! whole Dopri5 steps, the record instants interpolated inside them.

use super::{evaluate_at, integrate_carrying, ContinuousSimulator};
use crate::controller::FeedbackController;
use crate::plant::Plant;
use crate::real::Real;
use crate::sim::dopri5;
use crate::sim::dopri5::dense::{self, DenseStep};
use crate::sim::integrate::Segment;
use crate::sim::locate::Halt;
use crate::sim::monitor::output_checked;
use crate::sim::observe::Observer;
use crate::sim::stop::Stop;

/// The integrator's own point in a run with dense output: its time and state, the first stage
/// there, and the last accepted step (whose extension gives the record instants inside it).
#[derive(Debug)]
pub(super) struct DensePoint<T, S> {
    t: T,
    y: S,
    k1: S,
    last: Option<DenseStep<T, S>>,
}

/// The integrator's point over the joint state, the plant's and the controller's.
pub(super) type JointPoint<T, PS, CS> = DensePoint<T, (PS, CS)>;

impl<'a, T, const N: usize, P, C, O> ContinuousSimulator<'a, T, N, P, C, O>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    O: Observer<T, N, P::State, C::State>,
{
    /// With dense output: from record instant `t` to `t_next`, by whole Dopri5 steps (ended
    /// only at the last record instant) and the extension of the step that contains `t_next`.
    /// A stop event in a step is located as without dense output; one located after `t_next`
    /// (a failed step that crosses it) has the segment to `t_next` integrated as without dense
    /// output, so that every record instant before the event is observed. So has a record
    /// instant whose interpolated state the evaluation refuses (the interpolant over a wall
    /// between two step ends inside): from the start of its step, by the segment loop.
    pub(super) fn advance_dense(
        &mut self,
        set: &dopri5::Settings<T>,
        t: T,
        t_next: T,
        cs: &mut C::State,
    ) -> Result<(), (Stop, T)> {
        let plant = self.plant;
        let ctrl = self.ctrl;
        let monitor = &self.cfg.monitor;
        let t_limit = self.progress.grid_time(self.progress.last);
        // The segment loop's smallest step, for one record spacing.
        let h_min = (t_next - t) * crate::real::c::<T>(1e-12);
        let seg = Segment {
            method: &self.cfg.integrator,
            max_steps: self.cfg.budget.max_steps,
            event_tol: Some(self.cfg.event_tolerance),
        };
        let mut f = |tt, s: &(P::State, C::State)| {
            let x = output_checked(plant, monitor, tt, &s.0)?;
            let ev = ctrl
                .evaluate_stage(tt, &x, &s.1)
                .map_err(Stop::Controller)?;
            let latched = plant.apply_command(tt, &s.0, &ev.u);
            Ok((plant.derivative(tt, &latched), ev.derivative))
        };
        let mut check = |tt, s: &(P::State, C::State)| {
            evaluate_at(plant, ctrl, monitor, tt, &s.0, &s.1).map(|_| ())
        };
        if !(self.progress.h > T::zero()) {
            // The first step, as the segment loop starts one, the whole run being the segment
            // (so that the steps do not depend on the record spacing).
            self.progress.h = (t_limit - t).min(set.max_step) * crate::real::c::<T>(0.1);
        }
        let mut point = match self.dense_point.take() {
            Some(p) => p,
            None => {
                let y = (self.plant_state.clone(), *cs);
                let k1 = f(t, &y).map_err(|e| (e, t))?;
                DensePoint {
                    t,
                    y,
                    k1,
                    last: None,
                }
            }
        };
        let stop_at =
            |sim: &mut Self, cs: &mut C::State, halt: Halt<T, (P::State, C::State), Stop>| {
                sim.plant_state = halt.state.0;
                *cs = halt.state.1;
                sim.progress.t = halt.t;
                Err((halt.reason, halt.t))
            };
        loop {
            // Either the record instant is reached here, or the segment loop takes over from a
            // step's start (time, state, first stage) to reach it.
            let (t0, y0, k1) = if point.t >= t_next || t_next - point.t <= h_min {
                let interpolated = match &point.last {
                    Some(step) if point.t > t_next && step.t0 <= t_next => Some(step.at(t_next)),
                    _ => None,
                };
                // The interpolated point's evaluation is kept for the record instant, which
                // would otherwise evaluate the same law at the same point again.
                let reached = match interpolated {
                    Some(y) => evaluate_at(plant, ctrl, monitor, t_next, &y.0, &y.1)
                        .map(|r| (y, Some(r)))
                        .map_err(|_| ()),
                    None => Ok((point.y.clone(), None)),
                };
                match reached {
                    // The interpolant left the domain (over a wall) where both ends of its
                    // step are inside: the record instant is reached by the segment loop from
                    // the step's start instead, so that a stop is located, or not made, as
                    // without dense output.
                    Err(()) => {
                        let step = point.last.take().expect("interpolated from the last step");
                        let k1 = step.k[0].clone();
                        (step.t0, step.y0, k1)
                    }
                    Ok((y, evaluated)) => {
                        self.plant_state = y.0;
                        *cs = y.1;
                        self.at_step_end = evaluated.map(|r| (t_next, r));
                        self.dense_point = Some(point);
                        self.progress.k += 1;
                        self.progress.t = t_next;
                        return Ok(());
                    }
                }
            } else {
                match dense::step(
                    &seg,
                    set,
                    point.t,
                    &point.y,
                    &point.k1,
                    &mut self.progress.h,
                    t_limit,
                    h_min,
                    &mut self.progress.stats,
                    &mut f,
                    &mut check,
                ) {
                    Ok(step) => {
                        point.t = step.t1;
                        point.y = step.y1.clone();
                        point.k1 = step.k[5].clone();
                        point.last = Some(step);
                        continue;
                    }
                    Err(halt) if halt.t <= t_next => return stop_at(self, cs, halt),
                    // The event is after `t_next`: reach `t_next` as the segment loop does.
                    Err(_) => (point.t, point.y, point.k1),
                }
            };
            match integrate_carrying(
                &seg,
                t0,
                t_next,
                y0,
                Some(k1),
                &mut self.progress.h,
                &mut self.progress.stats,
                &mut f,
                &mut |_, _: &mut (P::State, C::State)| Ok(false),
                &mut check,
            ) {
                Ok((y, k1)) => {
                    let k1 = match k1 {
                        Some(k) => k,
                        None => f(t_next, &y).map_err(|e| (e, t_next))?,
                    };
                    point = DensePoint {
                        t: t_next,
                        y,
                        k1,
                        last: None,
                    };
                }
                Err(halt) => return stop_at(self, cs, halt),
            }
        }
    }
}
