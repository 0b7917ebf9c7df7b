//! Plants: the truth a simulation integrates.

use crate::real::Real;
use crate::state::StateSpace;
use nalgebra::SVector;

/// Why a plant's controlled output cannot be produced (the feature left the image, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("output lost: {reason}")]
pub struct OutputLost {
    /// Why, in words.
    pub reason: &'static str,
}

/// Why a plant cannot give the time derivative of its controlled output
/// ([`Plant::output_rate`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum OutputRateError {
    /// The plant does not implement [`Plant::output_rate`] (the default): a verifier that
    /// needs `xdot` must refuse it rather than guess one.
    #[error(
        "the plant does not give the rate of its output (Plant::output_rate is not implemented)"
    )]
    NotProvided,
    /// The output itself is lost at this state.
    #[error(transparent)]
    Lost(#[from] OutputLost),
}

/// Why a plant gives no closed-form flow ([`Plant::exact_flow`]) in its current mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("no exact flow: {reason}")]
pub struct NoExactFlow {
    /// Why, in words.
    pub reason: &'static str,
}

/// A continuous plant driven by a held command.
///
/// The state holds everything the truth needs, including the command currently applied (the
/// plant latches it in [`Plant::apply_command`]), so [`Plant::derivative`] is a pure function
/// of time and state. Plants with internal discrete events (an input delay that releases a
/// queued command) report the next event time, and the simulator splits integration there.
pub trait Plant<T: Real, const N: usize> {
    /// The plant's state.
    type State: StateSpace<T>;
    /// The state's time derivative under the latched command.
    fn derivative(&self, t: T, state: &Self::State) -> Self::State;
    /// Latches a new command `u` at time `t` (zero-order hold).
    fn apply_command(&self, t: T, state: &Self::State, u: &SVector<T, N>) -> Self::State;
    /// [`Plant::apply_command`] in place: `*state = apply_command(t, state, u)`, which is the
    /// default. A plant with a large state (a delay line) overrides it to latch the command
    /// without copying the state; it must give the same state as `apply_command`, bit for bit.
    fn latch_command(&self, t: T, state: &mut Self::State, u: &SVector<T, N>) {
        *state = self.apply_command(t, state, u);
    }
    /// The controlled state `x` (noise-free), or why it is lost.
    fn output(&self, t: T, state: &Self::State) -> Result<SVector<T, N>, OutputLost>;
    /// The next internal event strictly after `t`, if any.
    fn next_event(&self, t: T, state: &Self::State) -> Option<T> {
        let _ = (t, state);
        None
    }
    /// Takes the internal event due at `t`.
    fn on_event(&self, t: T, state: &Self::State) -> Self::State {
        let _ = t;
        state.clone()
    }
    /// Checks that the plant can be driven by a zero-order hold at rate `fs` (a delay line of
    /// fixed capacity holds `delay * fs` commands). The default accepts every rate.
    fn check_sampling(&self, fs: T) -> Result<(), crate::ParamError> {
        let _ = fs;
        Ok(())
    }
    /// `d/dt output(t, state)` along [`Plant::derivative`] at a state whose latched command is
    /// the one in effect: the exact rate of the controlled state, which a verifier needs to
    /// evaluate a Lyapunov candidate's derivative from the vector field rather than by
    /// differencing samples (`asmc_verify::check_trajectory`).
    ///
    /// Implement it when the output is a known function of the state (for a state that *is*
    /// `x`, it is `derivative(t, state)`'s `x` part). The default gives
    /// [`OutputRateError::NotProvided`]: a plant that does not implement it is refused by the
    /// verifier with that error, never given a silent default.
    fn output_rate(&self, t: T, state: &Self::State) -> Result<SVector<T, N>, OutputRateError> {
        let _ = (t, state);
        Err(OutputRateError::NotProvided)
    }
    /// Moves `state` from `t0` to `t1` along [`Plant::derivative`] in closed form: the exact
    /// flow of a segment with the latched command held and no internal event inside
    /// `(t0, t1)` (the simulator splits segments at [`Plant::next_event`]), what
    /// `sim::Integrator::ExactFlow` (with the `std` feature) uses instead of integrator
    /// steps. Only the continuous part moves; the discrete part stays as it is.
    ///
    /// It must be a flow: `flow(t1, t2) o flow(t0, t1) = flow(t0, t2)` up to round-off, exact
    /// at any `t` inside a segment (event location evaluates it there), defined backwards
    /// (`t1 < t0`: the inverse, with which event location returns to a segment's start rather
    /// than keeping a copy of the state), leaving `state` as it was when it returns `Err`, and
    /// its answer to
    /// "is there one" must not depend on the span or the state (a simulator asks once before a
    /// run, with `t1 = t0` at the initial state, and refuses the run with a [`ParamError`]
    /// naming `integrator` if the answer is `Err`).
    ///
    /// The default, and a plant or a mode of one without a closed form: [`NoExactFlow`]
    /// (never a silent fallback to a numerical integration).
    ///
    /// [`ParamError`]: crate::ParamError
    fn exact_flow(&self, t0: T, t1: T, state: &mut Self::State) -> Result<(), NoExactFlow> {
        let _ = (t0, t1, state);
        Err(NoExactFlow {
            reason: "the plant does not implement Plant::exact_flow",
        })
    }
    /// Whether the command acts without memory, so that a continuous-time controller may call
    /// [`Plant::apply_command`] inside every integrator stage. False for an input delay.
    fn memoryless_input(&self) -> bool {
        true
    }
}

/// A measurement of the controlled state.
pub trait Sensor<T: Real, const N: usize> {
    /// The measured `x` at `t` given the true `x`.
    fn measure(&mut self, t: T, x: &SVector<T, N>) -> SVector<T, N>;
}

/// A noise-free sensor.
#[derive(Debug, Clone, Copy, Default)]
pub struct PerfectSensor;

impl<T: Real, const N: usize> Sensor<T, N> for PerfectSensor {
    fn measure(&mut self, _t: T, x: &SVector<T, N>) -> SVector<T, N> {
        *x
    }
}
