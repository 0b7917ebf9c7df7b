//! A known drift given at each evaluation: [`ExternalDrift`].

use super::{Controller, ControllerParams, Evaluation, FeedbackController, StateOf, Step};
use crate::error::ControlError;
use crate::gain::GainLaw;
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::{to_f64, Real};
use crate::reference::Reference;
use crate::state::StateSpace;
use crate::surface::SlidingSurface;
use crate::switching::Switching;
use nalgebra::SVector;

/// A controller that takes a known drift `d` at each evaluation, beside its model's own
/// ([`Model::known_drift`]): for a plant `xdot = a_k(x,t) + d(t) + alpha + beta Phi u` whose
/// known drift depends on signals outside `x` (the body rates and features of a vision loop,
/// or the `-r_dot` of a cascade's moving reference, [`Cascade`](crate::Cascade)). The composed
/// [`Controller`] cancels it with its model's:
/// `u = c Phi^{-1} (J v + partial_t x - a_k(x,t) - d)`; through [`FeedbackController`] it is
/// evaluated with `d = 0`.
pub trait ExternalDrift<T: Real, const N: usize>: FeedbackController<T, N> {
    /// Evaluates with the external known drift `drift`: with `dt > 0` as
    /// [`evaluate_sampled`](FeedbackController::evaluate_sampled) (a sample of a sampled loop),
    /// with `dt = 0` as [`evaluate`](FeedbackController::evaluate). A non-finite `drift` is
    /// [`ControlError::NonFinite`].
    fn evaluate_with_drift(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
        drift: &SVector<T, N>,
        dt: T,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError>;

    /// One sample with the external known drift, as [`FeedbackController::step`] (the same
    /// refusals: `dt` finite and `> 0` and allowed by `check_step`; the next state checked).
    fn step_with_drift(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
        drift: &SVector<T, N>,
        dt: T,
    ) -> Result<Step<T, N, Self::State>, ControlError> {
        if !(crate::real::is_finite(dt) && dt > T::zero()) || self.check_step(dt).is_err() {
            return Err(ControlError::StepRefused {
                t: to_f64(t),
                dt: to_f64(dt),
                rule: "finite, > 0 and short enough that a forward-Euler step keeps the \
                       adaptive states admissible (see the controller's check_step)",
            });
        }
        let ev = self.evaluate_with_drift(t, x, state, drift, dt)?;
        let next = ev.state.axpy(dt, &ev.derivative);
        self.check_state(t, &next)?;
        Ok((ev, next))
    }
}

impl<T: Real, const N: usize, Mo, Ma, S, R, G, W> ExternalDrift<T, N>
    for Controller<Mo, Ma, S, R, G, W, ControllerParams<T, N>>
where
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N>,
    S: SlidingSurface<T, N>,
    R: Reference<T, N>,
    G: GainLaw<T, N>,
    W: Switching<T, N>,
{
    fn evaluate_with_drift(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &StateOf<S, R, G, T, N>,
        drift: &SVector<T, N>,
        dt: T,
    ) -> Result<Evaluation<T, N, StateOf<S, R, G, T, N>>, ControlError> {
        self.evaluate_with(t, x, state, drift, true, dt)
    }
}
