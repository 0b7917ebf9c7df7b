//! Gain laws: the adaptive (or state-dependent) gain `K` of a law's robust term, with its state.
//!
//! One file per gain, named by the law it comes from:
//!
//! | gain | law | file |
//! |---|---|---|
//! | [`LeakageGain`] | (9), (19) | `leakage.rs` |
//! | [`BarrierGain`] | (21), and \[13\] without the state-dependent factor | `barrier.rs` |
//! | [`ObeidGain`], [`ObeidState`] | \[12\] | `obeid.rs` |
//! | [`ConstantGain`] | \[1\] (`K1`) | `constant.rs` |
//! | [`AdaptivePiGain`] | \[31\] | `adaptive_pi.rs` |
//! | [`PerChannelLeakageGain`] | PLASMC's per-axis `kappa` (issue 15) | `per_channel.rs` |
//!
//! A barrier gain is finite only strictly inside its barrier. Evaluated on or beyond it (which
//! only a sampled loop, or an integrator's trial stage, can see: reading 8 of `docs/readings.md`) it returns
//! [`ControlError::BarrierExceeded`], never a negative or clamped gain; the controller's
//! [`BarrierPolicy`](crate::BarrierPolicy) decides what happens then (stop, or restart the
//! reference, Remark 8).

use crate::error::{ControlError, ParamError};
use crate::real::Real;
use crate::state::StateSpace;
use crate::switching::Gain;
use nalgebra::SVector;

mod adaptive_pi;
mod barrier;
mod constant;
mod leakage;
mod obeid;
mod per_channel;

pub use adaptive_pi::{AdaptivePiGain, AdaptivePiGainSpec};
pub use barrier::{BarrierGain, BarrierGainSpec};
pub use constant::{ConstantGain, ConstantGainSpec};
pub use leakage::{LeakageGain, LeakageGainSpec};
pub use obeid::{ObeidGain, ObeidGainSpec, ObeidState};
pub use per_channel::{PerChannelLeakageGain, PerChannelLeakageGainSpec};

/// What a gain law sees at one evaluation.
///
/// The controller fills every field at each evaluation (the regressor norm only for a gain
/// law that reads it, [`GainLaw::USES_REGRESSOR_NORM`]); a test or a hand-written design builds
/// one with [`GainContext::new`] and the `with_*` setters (the fields are public to read and
/// write, but the struct is `#[non_exhaustive]`: a later field does not break a literal
/// outside this crate, because there is none).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct GainContext<T: Real, const N: usize> {
    /// Time.
    pub t: T,
    /// The step the controller's state is about to take: the sample period `1/fs` when a
    /// sampled loop steps the controller ([`FeedbackController::step`](crate::FeedbackController::step),
    /// through [`evaluate_sampled`](crate::FeedbackController::evaluate_sampled)), and **zero in
    /// continuous time** ([`evaluate`](crate::FeedbackController::evaluate),
    /// [`evaluate_stage`](crate::FeedbackController::evaluate_stage)): the continuous-time law
    /// has no step, its state moves by the derivative the law returns, integrated by whoever
    /// runs it. A law that uses `dt` (to bound a one-step jump, say) reads `0` as "no step".
    pub dt: T,
    /// The measured state `x` the controller was evaluated at.
    pub x: SVector<T, N>,
    /// The unconstrained error `chi = zeta - zeta0` (`zeta = Psi^{-1}(x, t)`, the map's
    /// coordinates; `chi = x - zeta0` over the identity map).
    pub chi: SVector<T, N>,
    /// The sliding variable `sigma`.
    pub sigma: SVector<T, N>,
    /// The error the robust term acts on, `e = sigma - kappa` (`= sigma` without a reference).
    pub e: SVector<T, N>,
    /// `h = max(alpha0(x), 1)` (Sec. III.A).
    pub h: T,
    /// `||f||` with `f = [g, -drift]`, in the Frobenius norm (reading 6 of `docs/readings.md`).
    pub f_norm: T,
    /// The diagonal of the factor by which the controller maps `v` into `x` coordinates: the
    /// map's Jacobian `J = dx/dzeta` at `(zeta, t)` with [`InputMap::Jacobian`](crate::InputMap::Jacobian)
    /// (the default), its reciprocal `1/J` with [`InputMap::InverseJacobian`](crate::InputMap::InverseJacobian);
    /// all ones over the identity map.
    pub jacobian: SVector<T, N>,
    /// The norm of the known-term regressor, `||Theta||_F` with `Theta = [w, I_N]` and
    /// `w = a_k(x,t) + d - partial_t x + j drift` (`j` the [`jacobian`](Self::jacobian) field's
    /// factor: `J`, or `1/J` with the inverse input map) the known term the controller's equivalent
    /// control cancels, in `x` coordinates (`a_k` the model's known drift, `d` an external one,
    /// `partial_t x` the map's motion, `drift` the surface's): `sqrt(||w||^2 + N)`. The regressor
    /// of a design that bounds its uncertainty as `Theta theta` with unknown `theta` (PLASMC's
    /// `Theta`, whose first column is `-w`); a gain scaled by it grows with the term it must
    /// dominate. `sqrt(N)` at least. NaN (not formed) when the controller's gain law declares
    /// that it does not read it ([`GainLaw::USES_REGRESSOR_NORM`] `= false`).
    pub regressor_norm: T,
}

impl<T: Real, const N: usize> GainContext<T, N> {
    /// A context at time `t` and state `x`, in continuous time (`dt = 0`), with `chi`,
    /// `sigma` and `e` zero, `h = 1`, `||f|| = 0`, the Jacobian all ones and the regressor
    /// norm `sqrt(N)` (that of `Theta = [0, I_N]`); set the others with the `with_*` setters.
    ///
    /// ```
    /// use asmc_core::GainContext;
    /// use nalgebra::Vector2;
    /// let ctx = GainContext::new(0.5, Vector2::new(0.1, 0.2))
    ///     .with_e(Vector2::new(0.3, 0.4))
    ///     .with_h(2.0)
    ///     .with_f_norm(1.5);
    /// assert_eq!((ctx.t, ctx.dt, ctx.h, ctx.f_norm), (0.5, 0.0, 2.0, 1.5));
    /// assert_eq!(ctx.sigma, Vector2::zeros());
    /// ```
    pub fn new(t: T, x: SVector<T, N>) -> Self {
        Self {
            t,
            dt: T::zero(),
            x,
            chi: SVector::zeros(),
            sigma: SVector::zeros(),
            e: SVector::zeros(),
            h: T::one(),
            f_norm: T::zero(),
            jacobian: SVector::repeat(T::one()),
            regressor_norm: crate::real::c::<T>(N as f64).sqrt(),
        }
    }
    /// The same with the step `dt` (the sample period of a sampled loop).
    pub fn with_dt(mut self, dt: T) -> Self {
        self.dt = dt;
        self
    }
    /// The same with the unconstrained error `chi`.
    pub fn with_chi(mut self, chi: SVector<T, N>) -> Self {
        self.chi = chi;
        self
    }
    /// The same with the sliding variable `sigma`.
    pub fn with_sigma(mut self, sigma: SVector<T, N>) -> Self {
        self.sigma = sigma;
        self
    }
    /// The same with the error `e` the robust term acts on.
    pub fn with_e(mut self, e: SVector<T, N>) -> Self {
        self.e = e;
        self
    }
    /// The same with `h = max(alpha0(x), 1)`.
    pub fn with_h(mut self, h: T) -> Self {
        self.h = h;
        self
    }
    /// The same with `||f||`.
    pub fn with_f_norm(mut self, f_norm: T) -> Self {
        self.f_norm = f_norm;
        self
    }
    /// The same with the map's Jacobian diagonal `J`.
    ///
    /// ```
    /// use asmc_core::GainContext;
    /// use nalgebra::Vector2;
    /// let ctx = GainContext::new(0.0, Vector2::zeros()).with_jacobian(Vector2::new(0.5, 2.0));
    /// assert_eq!(ctx.jacobian, Vector2::new(0.5, 2.0));
    /// assert_eq!(GainContext::<f64, 2>::new(0.0, Vector2::zeros()).regressor_norm, 2f64.sqrt());
    /// ```
    pub fn with_jacobian(mut self, jacobian: SVector<T, N>) -> Self {
        self.jacobian = jacobian;
        self
    }
    /// The same with the regressor norm `||Theta||_F`.
    pub fn with_regressor_norm(mut self, regressor_norm: T) -> Self {
        self.regressor_norm = regressor_norm;
        self
    }
}

/// An adaptive (or state-dependent) gain with its own state.
///
/// A law's own failure is its associated [`Error`](GainLaw::Error): the library's laws use
/// [`ControlError`] itself; a user's law may declare its own error type (allocation-free,
/// `no_std`: a `Copy` enum, say) and convert it into a [`ControlError`] (typically
/// [`ControlError::GainLaw`], which carries the law's name, the condition, the value and the
/// limit), which is what the controller returns from its control step. The guide
/// ([`guide`](crate::guide)) writes one.
pub trait GainLaw<T: Real, const N: usize> {
    /// The gain's state (an adaptive gain, a phase flag, or nothing).
    type State: StateSpace<T> + Copy + PartialEq;
    /// What [`gain`](GainLaw::gain) returns when it cannot form the gain; converted into a
    /// [`ControlError`] by the controller.
    type Error: Into<ControlError>;
    /// Whether the law reads [`GainContext::regressor_norm`]. The default `true` has the
    /// controller form it at every evaluation; a law that never reads it sets `false` and the
    /// controller skips that norm and square root, leaving the field NaN (not formed). The
    /// library's gains other than [`PerChannelLeakageGain`] set `false`.
    const USES_REGRESSOR_NORM: bool = true;
    /// Whether [`update`](GainLaw::update) may change the state (take a discrete
    /// transition). The default `true` is always safe; a law that keeps the default `update`
    /// (no transitions) sets `false`, and a composed controller over it declares that it has
    /// none ([`FeedbackController::has_discrete_transitions`](crate::FeedbackController::has_discrete_transitions)),
    /// so that the continuous simulator skips its evaluation after each accepted step. The
    /// library's gains other than [`ObeidGain`] set `false`.
    const HAS_TRANSITIONS: bool = true;
    /// The state at the start of a run.
    fn initial_state(&self) -> Self::State;
    /// Discrete transitions taken at an evaluation before the gain is formed (a one-shot phase
    /// switch). The default takes none.
    #[inline]
    fn update(&self, ctx: &GainContext<T, N>, state: &Self::State) -> Self::State {
        let _ = ctx;
        *state
    }
    /// The gain. A barrier gain evaluated beyond its barrier returns
    /// [`ControlError::BarrierExceeded`]; a law may fail on a condition of its own with its
    /// [`Error`](GainLaw::Error).
    fn gain(&self, ctx: &GainContext<T, N>, state: &Self::State)
        -> Result<Gain<T, N>, Self::Error>;
    /// The state's time derivative.
    fn state_derivative(&self, ctx: &GainContext<T, N>, state: &Self::State) -> Self::State;
    /// Checks that one forward-Euler step of length `dt` keeps the state admissible (a sampled
    /// controller advances its states that way). The default accepts every step.
    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        let _ = dt;
        Ok(())
    }
    /// Checks that a (finite) state is admissible at time `t`: an adaptive gain `>= 0`, as
    /// the law keeps it from an admissible start. A state from elsewhere (a snapshot, a
    /// hand-built value) is checked here before it is used. The default accepts every state.
    fn check_state(&self, t: T, state: &Self::State) -> Result<(), ControlError> {
        let _ = (t, state);
        Ok(())
    }
}

/// `Ok` if `value >= 0` (NaN refused), else [`ControlError::InadmissibleState`] for `what`:
/// the check of an adaptive gain's state.
#[inline]
pub(crate) fn non_negative_state<T: Real>(
    t: T,
    what: &'static str,
    value: T,
) -> Result<(), ControlError> {
    if value >= T::zero() {
        Ok(())
    } else {
        Err(ControlError::InadmissibleState {
            t: crate::real::to_f64(t),
            what,
            value: crate::real::to_f64(value),
            rule: ">= 0",
        })
    }
}

/// `Ok` if every component of the gain is finite and `>= 0` (a robust term with a negative
/// gain pushes away from the surface), else [`ControlError::NonFinite`] or
/// [`ControlError::InadmissibleState`] naming `gain K`.
#[inline]
pub(crate) fn check_gain<T: Real, const N: usize>(
    t: T,
    gain: &Gain<T, N>,
) -> Result<(), ControlError> {
    let one = |k: T| {
        if !crate::real::is_finite(k) {
            Err(ControlError::NonFinite {
                t: crate::real::to_f64(t),
                what: "gain K",
            })
        } else {
            non_negative_state(t, "gain K", k)
        }
    };
    match gain {
        Gain::Scalar(k) | Gain::NormProportional(k) => one(*k),
        Gain::PerChannel(k) => k.iter().try_for_each(|v| one(*v)),
    }
}
