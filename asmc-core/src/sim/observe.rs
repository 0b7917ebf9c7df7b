//! Observers of a run: [`Sample`], [`Observer`], and the [`Recorder`] that keeps [`Record`]s.

use super::stop::Outcome;
use crate::controller::Evaluation;
use crate::real::Real;
use core::ops::ControlFlow;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// One observation.
#[derive(Debug)]
pub struct Sample<'a, T: Real, const N: usize, PS, CS> {
    /// Time.
    pub t: T,
    /// The plant's full state.
    pub plant: &'a PS,
    /// The true controlled state.
    pub x: SVector<T, N>,
    /// What the controller measured.
    pub measured: SVector<T, N>,
    /// The controller's evaluation (command, signals, state).
    pub eval: &'a Evaluation<T, N, CS>,
}

/// What an observer's `observe` may return: `()` (go on) or a [`ControlFlow`], whose `Break`
/// stops the run with [`Stop::Observer`](super::Stop::Observer).
pub trait IntoControlFlow {
    /// As a [`ControlFlow`]: `Continue` to go on, `Break` to stop the run.
    fn into_control_flow(self) -> ControlFlow<()>;
}

impl IntoControlFlow for () {
    #[inline]
    fn into_control_flow(self) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

impl IntoControlFlow for ControlFlow<()> {
    #[inline]
    fn into_control_flow(self) -> ControlFlow<()> {
        self
    }
}

/// Receives every observation of a run, and may stop it.
///
/// `()` observes nothing; a closure `|s: &Sample<..>| { .. }` returning `()` or a
/// [`ControlFlow<()>`] is an observer; so is a pair `(A, B)` of observers (both see every
/// observation; the run stops if either breaks).
pub trait Observer<T: Real, const N: usize, PS, CS> {
    /// Called once when the run starts, with the start time and the initial plant state, before
    /// the first measurement. The default does nothing.
    fn start(&mut self, t0: T, plant: &PS) {
        let _ = (t0, plant);
    }
    /// Called at every sample (sampled mode) or record time (continuous mode). `Break` stops the
    /// run after this observation ([`Stop::Observer`](super::Stop::Observer)).
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>) -> ControlFlow<()>;
    /// Called once when the run ends (completed or stopped), with its outcome. The default does
    /// nothing.
    fn finish(&mut self, outcome: &Outcome) {
        let _ = outcome;
    }
}

impl<T: Real, const N: usize, PS, CS> Observer<T, N, PS, CS> for () {
    #[inline]
    fn observe(&mut self, _s: &Sample<'_, T, N, PS, CS>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

impl<T, const N: usize, PS, CS, F, R> Observer<T, N, PS, CS> for F
where
    T: Real,
    F: FnMut(&Sample<'_, T, N, PS, CS>) -> R,
    R: IntoControlFlow,
{
    #[inline]
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>) -> ControlFlow<()> {
        self(s).into_control_flow()
    }
}

impl<T, const N: usize, PS, CS, A, B> Observer<T, N, PS, CS> for (A, B)
where
    T: Real,
    A: Observer<T, N, PS, CS>,
    B: Observer<T, N, PS, CS>,
{
    fn start(&mut self, t0: T, plant: &PS) {
        self.0.start(t0, plant);
        self.1.start(t0, plant);
    }
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>) -> ControlFlow<()> {
        let a = self.0.observe(s);
        let b = self.1.observe(s);
        if a.is_break() || b.is_break() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
    fn finish(&mut self, outcome: &Outcome) {
        self.0.finish(outcome);
        self.1.finish(outcome);
    }
}

/// One recorded row: time, `x`, `zeta`, `sigma`, the gain's magnitude and `u`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Record<T: Real, const N: usize> {
    /// Time.
    pub t: T,
    /// True `x`.
    pub x: SVector<T, N>,
    /// Measured `x`.
    pub measured: SVector<T, N>,
    /// `zeta`.
    pub zeta: SVector<T, N>,
    /// `sigma`.
    pub sigma: SVector<T, N>,
    /// `e = sigma - kappa`.
    pub e: SVector<T, N>,
    /// Gain magnitude.
    pub gain: T,
    /// Command.
    pub u: SVector<T, N>,
}

/// An observer that keeps every [`Record`].
#[derive(Debug, Clone, Default)]
pub struct Recorder<T: Real, const N: usize> {
    /// The rows, in time order.
    pub rows: Vec<Record<T, N>>,
}

impl<T: Real, const N: usize, PS, CS> Observer<T, N, PS, CS> for Recorder<T, N> {
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>) -> ControlFlow<()> {
        let g = &s.eval.signals;
        self.rows.push(Record {
            t: s.t,
            x: s.x,
            measured: s.measured,
            zeta: g.zeta,
            sigma: g.sigma,
            e: g.e,
            gain: g.gain.magnitude(&g.e),
            u: s.eval.u,
        });
        ControlFlow::Continue(())
    }
}

/// A borrowed observer, so that the one-call drivers can lend their `&mut` observer to a
/// simulator that owns its observer.
pub(crate) struct ObserverRef<'o, O>(pub &'o mut O);

impl<T: Real, const N: usize, PS, CS, O: Observer<T, N, PS, CS>> Observer<T, N, PS, CS>
    for ObserverRef<'_, O>
{
    #[inline]
    fn start(&mut self, t0: T, plant: &PS) {
        self.0.start(t0, plant);
    }
    #[inline]
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>) -> ControlFlow<()> {
        self.0.observe(s)
    }
    #[inline]
    fn finish(&mut self, outcome: &Outcome) {
        self.0.finish(outcome);
    }
}

/// A closure observer for `plant` and `ctrl`, its sample type inferred: `observer(&plant,
/// &ctrl, |s| ..)` needs no `Sample<'_, T, N, PS, CS>` annotation (a bare closure handed to
/// [`run_sampled`](super::run_sampled) does, E0282, because `Observer` is implemented for every
/// `FnMut(&Sample<..>)` and nothing else fixes the closure's argument). Returns the closure.
///
/// ```
/// use asmc_core::sim::{observer, Sample};
/// # use asmc_core::{FeedbackController, Plant};
/// # fn demo<P: Plant<f64, 2>, C: FeedbackController<f64, 2>>(plant: &P, ctrl: &C) {
/// let mut peak = 0.0f64;
/// let mut watch = observer(plant, ctrl, |s| peak = peak.max(s.eval.u.norm()));
/// # let _ = &mut watch;
/// # }
/// ```
pub fn observer<T, const N: usize, P, C, F, R>(plant: &P, ctrl: &C, f: F) -> F
where
    T: Real,
    P: crate::plant::Plant<T, N>,
    C: crate::controller::FeedbackController<T, N>,
    F: FnMut(&Sample<'_, T, N, P::State, C::State>) -> R,
    R: IntoControlFlow,
{
    let _ = (plant, ctrl);
    f
}
