//! The uncertain terms of the random plant (1): the perturbation `alpha(x, t)`, bounded as
//! Assumption 1 requires (`||alpha|| <= max(alpha0(x), 1) alpha_bar`) by construction, and the
//! input gain `beta(x, t) in [beta_lo, beta_hi]`.

use super::sine::sin;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// One term `amp_i sin(freq t + phase_i + coupling x_i)` of a perturbation, per component `i`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sinusoid<const N: usize> {
    /// Amplitudes (any sign; the sum is normalised).
    pub amp: SVector<f64, N>,
    /// Angular frequency (rad/s, `>= 0`; `0` with `phase = pi/2` is a constant bias).
    pub freq: f64,
    /// Phases.
    pub phase: SVector<f64, N>,
    /// State coupling: the term depends on `x_i` through `coupling x_i`.
    pub coupling: f64,
}

/// A perturbation `alpha(x, t)` satisfying Assumption 1 with the stated `alpha_bar`:
///
/// `alpha(x,t) = alpha_bar level(t) h(x) r(x,t) / R`, `r_i = sum_k amp_ki sin(freq_k t + phase_ki + coupling_k x_i)`,
///
/// with `R = sqrt(sum_i (sum_k |amp_ki|)^2) >= ||r||`, `h = max(alpha0(x), 1)`, and
/// `level(t) = level_before` for `t < step_time`, `level_after` after (an abrupt change like the
/// paper's leader step at 39 s), both in `[0, 1]`. Hence `||alpha|| <= h(x) alpha_bar` always.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PerturbationParams<const N: usize> {
    /// The bound `alpha_bar > 0` of Assumption 1 (known to the certificate, not the controller).
    pub alpha_bar: f64,
    /// The fraction of the bound used before the step, in `[0, 1]`.
    pub level_before: f64,
    /// The fraction of the bound used after the step, in `[0, 1]`.
    pub level_after: f64,
    /// Time of the abrupt change.
    pub step_time: f64,
    /// Three smooth terms.
    pub terms: [Sinusoid<N>; 3],
}

impl<const N: usize> PerturbationParams<N> {
    /// No perturbation (with bound `alpha_bar`).
    pub fn zero(alpha_bar: f64) -> Self {
        let t = Sinusoid {
            amp: SVector::zeros(),
            freq: 0.0,
            phase: SVector::zeros(),
            coupling: 0.0,
        };
        Self {
            alpha_bar,
            level_before: 0.0,
            level_after: 0.0,
            step_time: 0.0,
            terms: [t; 3],
        }
    }

    fn normaliser(&self) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let a: f64 = self.terms.iter().map(|t| t.amp[i].abs()).sum();
            s += a * a;
        }
        s.sqrt()
    }

    /// `alpha(x, t)` given `h(x)`.
    #[inline]
    pub fn eval(&self, x: &SVector<f64, N>, t: f64, h: f64) -> SVector<f64, N> {
        let r_norm = self.normaliser();
        if r_norm == 0.0 {
            return SVector::zeros();
        }
        let level = if t < self.step_time {
            self.level_before
        } else {
            self.level_after
        };
        let r = SVector::<f64, N>::from_fn(|i, _| {
            self.terms
                .iter()
                .map(|k| k.amp[i] * sin(k.freq * t + k.phase[i] + k.coupling * x[i]))
                .sum()
        });
        r * (self.alpha_bar * level.clamp(0.0, 1.0) * h / r_norm)
    }
}

/// The uncertain input gain `beta(x,t) = beta_lo + (beta_hi - beta_lo)(1 + sin(freq t + phase + coupling x_0))/2`,
/// in `[beta_lo, beta_hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InputGainParams {
    /// Known lower bound `beta_lo > 0`.
    pub beta_lo: f64,
    /// Upper bound `beta_hi >= beta_lo` (unknown to the controller).
    pub beta_hi: f64,
    /// Angular frequency.
    pub freq: f64,
    /// Phase.
    pub phase: f64,
    /// State coupling.
    pub coupling: f64,
}

impl InputGainParams {
    /// `beta(x, t)`.
    #[inline]
    pub fn eval<const N: usize>(&self, x: &SVector<f64, N>, t: f64) -> f64 {
        let x0 = if N > 0 { x[0] } else { 0.0 };
        let s = 0.5 * (1.0 + sin(self.freq * t + self.phase + self.coupling * x0));
        self.beta_lo + (self.beta_hi - self.beta_lo) * s
    }
}
