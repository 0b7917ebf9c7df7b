//! Helpers shared by the integration tests.
#![allow(dead_code)]

use asmc_core::controller::{Evaluation, FeedbackController, Signals};
use asmc_core::sim::{integrate, Integrator, StepStats};
use asmc_core::{ControlError, Gain, Plant};
use nalgebra::Vector2;

/// A tight Dormand-Prince setting.
pub fn dopri() -> Integrator<f64> {
    Integrator::Dopri5 {
        rtol: 1e-11,
        atol: 1e-13,
        max_step: 0.01,
    }
}

/// Integrates a plant from `t0` to `t1` under its latched command, splitting at plant events
/// and taking them, as `asmc_core::sim` does within a hold interval.
pub fn advance<P: Plant<f64, 2>>(
    plant: &P,
    s: P::State,
    t0: f64,
    t1: f64,
    method: &Integrator<f64>,
) -> P::State {
    let mut t = t0;
    let mut y = s;
    let mut h = 0.0;
    let mut stats = StepStats::default();
    loop {
        let next = plant.next_event(t, &y).filter(|&te| te > t && te < t1);
        let end = next.unwrap_or(t1);
        y = integrate(
            method,
            t,
            end,
            y,
            &mut h,
            &mut stats,
            |tt, s: &P::State| Ok::<_, ()>(plant.derivative(tt, s)),
            |_, _| Ok(false),
        )
        .unwrap();
        t = end;
        match next {
            Some(te) => y = plant.on_event(te, &y),
            None => return y,
        }
    }
}

/// The same without event splitting (integration straddles every event).
pub fn advance_ignoring_events<P: Plant<f64, 2>>(
    plant: &P,
    s: P::State,
    t0: f64,
    t1: f64,
    method: &Integrator<f64>,
) -> P::State {
    let mut h = 0.0;
    let mut stats = StepStats::default();
    integrate(
        method,
        t0,
        t1,
        s,
        &mut h,
        &mut stats,
        |tt, s: &P::State| Ok::<_, ()>(plant.derivative(tt, s)),
        |_, _| Ok(false),
    )
    .unwrap()
}

/// An open-loop controller: `u = 0` before `t_on`, `u_on` from then on.
#[derive(Debug, Clone, Copy)]
pub struct StepCommand {
    pub t_on: f64,
    pub u_on: Vector2<f64>,
}

impl FeedbackController<f64, 2> for StepCommand {
    type State = ();
    fn initial_state(&self, _t0: f64, _x0: &Vector2<f64>) -> Result<(), ControlError> {
        Ok(())
    }
    fn evaluate(
        &self,
        t: f64,
        x: &Vector2<f64>,
        _state: &(),
    ) -> Result<Evaluation<f64, 2, ()>, ControlError> {
        let u = if t >= self.t_on {
            self.u_on
        } else {
            Vector2::zeros()
        };
        Ok(Evaluation {
            u,
            state: (),
            derivative: (),
            signals: Signals {
                zeta: *x,
                chi: *x,
                sigma: *x,
                kappa: Vector2::zeros(),
                e: *x,
                gain: Gain::Scalar(0.0),
                h: 1.0,
                f_norm: 0.0,
                v: u,
                restarted: false,
                clamped: false,
            },
        })
    }
}
