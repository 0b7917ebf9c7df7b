//! What the simulator and the verifier run: [`FeedbackController`], and what one evaluation
//! returns ([`Evaluation`], [`Signals`], [`Step`]).

use crate::error::{ControlError, ParamError};
use crate::real::{to_f64, Real};
use crate::state::StateSpace;
use crate::switching::Gain;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The signals of one evaluation, for observers, metrics and certificates.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Signals<T: Real, const N: usize> {
    /// Unconstrained state `zeta`.
    pub zeta: SVector<T, N>,
    /// Unconstrained error `chi = zeta - zeta0`.
    pub chi: SVector<T, N>,
    /// Sliding variable `sigma`.
    pub sigma: SVector<T, N>,
    /// Reference `kappa` (zero without a generator).
    pub kappa: SVector<T, N>,
    /// `e = sigma - kappa`.
    pub e: SVector<T, N>,
    /// The gain as the law formed it.
    pub gain: Gain<T, N>,
    /// `h = max(alpha0, 1)`.
    pub h: T,
    /// `||f||`.
    pub f_norm: T,
    /// The virtual input `v` (or `w`) before the input map.
    pub v: SVector<T, N>,
    /// Whether this evaluation restarted the reference (Remark 8).
    pub restarted: bool,
    /// Whether this evaluation clamped the measurement into the constraint map's set
    /// ([`ConstraintPolicy::Clamp`](crate::ConstraintPolicy::Clamp)); always `false` under
    /// the default [`ConstraintPolicy::Stop`](crate::ConstraintPolicy::Stop). Not serialised
    /// when `false`.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "is_false"))]
    pub clamped: bool,
}

#[cfg(feature = "serde")]
fn is_false(b: &bool) -> bool {
    !*b
}

/// The result of evaluating a controller at `(t, x, state)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation<T: Real, const N: usize, S> {
    /// The control `u`.
    pub u: SVector<T, N>,
    /// The state in effect for this evaluation, after discrete transitions (phase switches,
    /// restarts). Integrate from this one.
    pub state: S,
    /// The time derivative of the controller's continuous state.
    pub derivative: S,
    /// Internal signals.
    pub signals: Signals<T, N>,
}

/// One sample of a discrete controller: the evaluation and the next state.
pub type Step<T, const N: usize, S> = (Evaluation<T, N, S>, S);

/// Anything the simulator and the verifier can run: a pure function from `(t, x, state)` to a
/// control and a state derivative. The composed [`Controller`](crate::Controller) implements it; so can a
/// hand-written design.
pub trait FeedbackController<T: Real, const N: usize> {
    /// The controller's state (comparable, so a simulator can tell whether a discrete
    /// transition changed it).
    type State: StateSpace<T> + Copy + PartialEq;
    /// The state at `t0` for the first measurement `x0`.
    fn initial_state(&self, t0: T, x0: &SVector<T, N>) -> Result<Self::State, ControlError>;
    /// Evaluates the law. Allocates nothing.
    fn evaluate(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError>;

    /// Evaluates at an integrator stage: as [`FeedbackController::evaluate`] but without discrete
    /// transitions (phase switches, restarts), which belong to accepted points only; a barrier
    /// reached at a stage is an error whatever the policy (the integrator then shortens its
    /// step). The default is [`FeedbackController::evaluate`].
    fn evaluate_stage(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError> {
        self.evaluate(t, x, state)
    }

    /// Whether [`evaluate`](FeedbackController::evaluate) may take a discrete transition
    /// (change the state it is given: a phase switch, a restart). The default `true` is always
    /// safe. A controller whose `evaluate` returns its input state unchanged whatever the
    /// input returns `false`; the continuous simulator then skips its evaluation after each
    /// accepted step (there is nothing to take) and evaluates only at record instants. The
    /// composed [`Controller`](crate::Controller) returns `false` over a gain law without
    /// transitions ([`GainLaw::HAS_TRANSITIONS`](crate::GainLaw::HAS_TRANSITIONS)) unless its
    /// barrier policy restarts the reference.
    fn has_discrete_transitions(&self) -> bool {
        true
    }

    /// Evaluates for one sample of a sampled loop whose controller state then takes a
    /// forward-Euler step of length `dt` ([`FeedbackController::step`] calls it): as
    /// [`FeedbackController::evaluate`], with the step made known to the law (the composed
    /// [`Controller`](crate::Controller) passes it to its gain law as
    /// [`GainContext::dt`](crate::GainContext::dt)). The default is
    /// [`FeedbackController::evaluate`].
    fn evaluate_sampled(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
        dt: T,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError> {
        let _ = dt;
        self.evaluate(t, x, state)
    }

    /// Checks that a sampled loop with period `dt` (forward-Euler state updates) keeps the
    /// controller's states admissible. The default accepts every period.
    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        let _ = dt;
        Ok(())
    }

    /// Checks that a state is admissible at time `t`: finite, and what the parts require of
    /// it (an adaptive gain `>= 0`). [`evaluate`](FeedbackController::evaluate) refuses an
    /// inadmissible state; call this to check one from elsewhere (a snapshot, a hand-built
    /// value) early. The default checks finiteness only.
    fn check_state(&self, t: T, state: &Self::State) -> Result<(), ControlError> {
        if state.is_finite() {
            Ok(())
        } else {
            Err(ControlError::NonFinite {
                t: to_f64(t),
                what: "controller state",
            })
        }
    }

    /// The box the controller keeps `x` in at time `t`, if any (its constraint map's
    /// [`ConstraintMap::bounds`](crate::ConstraintMap::bounds)). For reports and figures; `None` by default.
    fn constraint(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        let _ = t;
        None
    }

    /// One sample of a discrete controller: evaluates at `(t, x)` and advances the state by one
    /// forward-Euler step of length `dt`, as a deployed loop does. Returns the evaluation and
    /// the next state.
    ///
    /// Refused ([`ControlError::StepRefused`]): `dt` not finite or not `> 0`, or longer than
    /// [`check_step`](FeedbackController::check_step) allows. The next state is checked as
    /// [`check_state`](FeedbackController::check_state) checks one (finite, adaptive gains
    /// `>= 0`).
    fn step(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
        dt: T,
    ) -> Result<Step<T, N, Self::State>, ControlError> {
        // `!(..)` also refuses NaN; `<= MAX` refuses infinity.
        if !(dt > T::zero() && dt <= T::max_value().unwrap_or(T::zero())) {
            return Err(ControlError::StepRefused {
                t: to_f64(t),
                dt: to_f64(dt),
                rule: "finite and > 0",
            });
        }
        if self.check_step(dt).is_err() {
            return Err(ControlError::StepRefused {
                t: to_f64(t),
                dt: to_f64(dt),
                rule: "short enough that a forward-Euler step keeps the adaptive states \
                       admissible (see the controller's check_step, which names the bound)",
            });
        }
        let ev = self.evaluate_sampled(t, x, state, dt)?;
        let next = ev.state.axpy(dt, &ev.derivative);
        self.check_state(t, &next)?;
        Ok((ev, next))
    }
}
