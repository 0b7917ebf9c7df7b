//! The random plant's vector field `xdot = alpha(x,t) + beta(x,t) Phi(x) u` (1) as an
//! `asmc_core::Plant` with a latched command, its memoised forcing, and its exact output rate
//! (`Plant::output_rate`).

use super::PlantParams;
use crate::memo::{memoised, Key, Memo};
use asmc_core::{OutputLost, OutputRateError, Plant};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

thread_local! {
    static FORCING_MEMO: RefCell<Memo> = const { RefCell::new(Memo::EMPTY) };
}

/// The key of the plant's forcing (`alpha(x, t)` and `beta(x, t)`): `t`, `x`, then every
/// parameter they depend on.
struct ForcingKey<'a, const N: usize> {
    p: &'a PlantParams<N>,
    t: f64,
    x: &'a SVector<f64, N>,
}

impl<const N: usize> Key for ForcingKey<'_, N> {
    const LEN: usize = N + 1 + 1 + 4 + 3 * (2 * N + 2) + 5;
    #[inline(always)]
    fn lead(&self, f: &mut impl FnMut(f64)) {
        f(self.t);
        self.x.iter().for_each(|&v| f(v));
    }
    #[inline(always)]
    fn rest(&self, f: &mut impl FnMut(f64)) {
        let p = self.p;
        f(p.alpha0_gain);
        let a = &p.perturbation;
        f(a.alpha_bar);
        f(a.level_before);
        f(a.level_after);
        f(a.step_time);
        for k in &a.terms {
            k.amp.iter().for_each(|&v| f(v));
            f(k.freq);
            k.phase.iter().for_each(|&v| f(v));
            f(k.coupling);
        }
        let b = &p.input_gain;
        f(b.beta_lo);
        f(b.beta_hi);
        f(b.freq);
        f(b.phase);
        f(b.coupling);
    }
}

/// The random plant `xdot = alpha(x,t) + beta(x,t) Phi(x) u` (1) with a memoryless input.
/// Its state is `(x, u)`: the latched command is part of the state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RandomPlant<const N: usize> {
    /// The parameters.
    pub params: PlantParams<N>,
}

impl<const N: usize> RandomPlant<N> {
    /// `xdot` at `(t, x)` under command `u`: the closed-loop vector field a certificate's
    /// derivative is evaluated on.
    #[inline]
    pub fn velocity(&self, t: f64, x: &SVector<f64, N>, u: &SVector<f64, N>) -> SVector<f64, N> {
        let (alpha, beta) = self.forcing(t, x);
        alpha + self.params.regressor.eval(x) * u * beta
    }
    /// `(alpha(x, t), beta(x, t))`, memoised per thread on the bits of `t`, `x` and every
    /// parameter: the checker's exact `xdot` at a record instant and the next segment's first
    /// integrator stage repeat the last stage's point.
    #[inline]
    fn forcing(&self, t: f64, x: &SVector<f64, N>) -> (SVector<f64, N>, f64) {
        let p = &self.params;
        memoised(
            &FORCING_MEMO,
            &ForcingKey { p, t, x },
            N + 1,
            || {
                let h = p.alpha0(x).max(1.0);
                (p.perturbation.eval(x, t, h), p.input_gain.eval(x, t))
            },
            |(a, b), out| {
                out[..N].copy_from_slice(a.as_slice());
                out[N] = *b;
            },
            |v| (SVector::from_column_slice(&v[..N]), v[N]),
        )
    }
    /// The initial plant state at `x0` (zero command).
    pub fn state(&self, x0: SVector<f64, N>) -> (SVector<f64, N>, SVector<f64, N>) {
        (x0, SVector::zeros())
    }
}

impl<const N: usize> Plant<f64, N> for RandomPlant<N> {
    type State = (SVector<f64, N>, SVector<f64, N>);
    #[inline]
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        (self.velocity(t, &s.0, &s.1), SVector::zeros())
    }
    #[inline]
    fn apply_command(&self, _t: f64, s: &Self::State, u: &SVector<f64, N>) -> Self::State {
        (s.0, *u)
    }
    #[inline]
    fn output(&self, _t: f64, s: &Self::State) -> Result<SVector<f64, N>, OutputLost> {
        Ok(s.0)
    }
    #[inline]
    fn output_rate(&self, t: f64, s: &Self::State) -> Result<SVector<f64, N>, OutputRateError> {
        Ok(self.velocity(t, &s.0, &s.1))
    }
}
