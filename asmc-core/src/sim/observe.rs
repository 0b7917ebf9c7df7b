//! Observers of a run: [`Sample`], [`Observer`], and the [`Recorder`] that keeps [`Record`]s.

use crate::controller::Evaluation;
use crate::real::Real;
use nalgebra::SVector;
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

/// Receives every observation of a run.
pub trait Observer<T: Real, const N: usize, PS, CS> {
    /// Called at every sample (sampled mode) or record time (continuous mode).
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>);
}

impl<T: Real, const N: usize, PS, CS> Observer<T, N, PS, CS> for () {
    fn observe(&mut self, _s: &Sample<'_, T, N, PS, CS>) {}
}

impl<T: Real, const N: usize, PS, CS, F: FnMut(&Sample<'_, T, N, PS, CS>)> Observer<T, N, PS, CS>
    for F
{
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>) {
        self(s)
    }
}

/// One recorded row: time, `x`, `zeta`, `sigma`, the gain's magnitude and `u`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    fn observe(&mut self, s: &Sample<'_, T, N, PS, CS>) {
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
    }
}
