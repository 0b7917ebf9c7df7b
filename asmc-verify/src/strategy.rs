//! proptest strategies for the objects of the paper's assumptions (shipped for users, as
//! `nalgebra::proptest` ships matrix strategies).
//!
//! Every strategy generates *parameters* ([`crate::plant`], [`crate::case`]); the objects are
//! built from them, so each generated or shrunk value satisfies the assumptions by construction:
//! `delta1 < 0 < delta2`, `x(0)` strictly inside, `||alpha|| <= max(alpha0, 1) alpha_bar`,
//! `beta in [beta_lo, beta_hi]`, `cond(Phi) <=` the requested bound, gains in the laws'
//! admissible ranges. Floats shrink towards the low end of their range, which here means: the
//! origin, no perturbation, `beta = beta_lo`, the identity regressor, the smallest gains.

use crate::case::{Case, CaseSpace};
use crate::plant::{
    BoxParams, InputGainParams, PerturbationParams, PlantParams, RegressorParams, Sinusoid,
};
use asmc_core::{BarrierLawParams, BarrierPolicy, LeakageLawParams};
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;
use std::ops::RangeInclusive;

/// A vector with components in `r`.
pub fn vector<const N: usize>(r: RangeInclusive<f64>) -> impl Strategy<Value = SVector<f64, N>> {
    proptest::array::uniform::<_, N>(r).prop_map(SVector::from)
}

/// A square matrix with entries in `r`.
pub fn matrix<const N: usize>(r: RangeInclusive<f64>) -> impl Strategy<Value = SMatrix<f64, N, N>> {
    proptest::array::uniform::<_, N>(proptest::array::uniform::<_, N>(r))
        .prop_map(|a| SMatrix::from_fn(|i, j| a[j][i]))
}

/// A constraint box with `|delta1_k|, delta2_k` in `half_width` (`delta1 < 0 < delta2`).
pub fn boxes<const N: usize>(
    half_width: RangeInclusive<f64>,
) -> impl Strategy<Value = BoxParams<N>> {
    (vector::<N>(half_width.clone()), vector::<N>(half_width)).prop_map(|(a, b)| BoxParams {
        delta1: -a,
        delta2: b,
    })
}

/// Signed fractions `s` with `|s_k| <= max_fraction < 1`: an initial state strictly inside
/// any box ([`BoxParams::point`]); shrinks towards the origin.
pub fn interior_fractions<const N: usize>(
    max_fraction: f64,
) -> impl Strategy<Value = SVector<f64, N>> {
    let m = max_fraction.clamp(0.0, 0.999);
    vector::<N>(-m..=m)
}

/// A smooth term of a perturbation.
pub fn sinusoid<const N: usize>(max_freq: f64) -> impl Strategy<Value = Sinusoid<N>> {
    (
        vector::<N>(-1.0..=1.0),
        0.0..=max_freq,
        vector::<N>(0.0..=std::f64::consts::TAU),
        0.0..=5.0,
    )
        .prop_map(|(amp, freq, phase, coupling)| Sinusoid {
            amp,
            freq,
            phase,
            coupling,
        })
}

/// A perturbation satisfying Assumption 1 with `alpha_bar` in the given range, using a random
/// fraction of the bound, with an abrupt change of level at a random time in `[0, t_step_max]`.
pub fn perturbations<const N: usize>(
    alpha_bar: RangeInclusive<f64>,
    t_step_max: f64,
) -> impl Strategy<Value = PerturbationParams<N>> {
    (
        alpha_bar,
        0.0..=1.0,
        0.0..=1.0,
        0.0..=t_step_max,
        [sinusoid::<N>(3.0), sinusoid::<N>(3.0), sinusoid::<N>(3.0)],
    )
        .prop_map(|(alpha_bar, level_before, level_after, step_time, terms)| {
            PerturbationParams {
                alpha_bar,
                level_before,
                level_after,
                step_time,
                terms,
            }
        })
}

/// Input gains with `beta_lo` in the range and `beta_hi/beta_lo` in `ratio`.
pub fn input_gains(
    beta_lo: RangeInclusive<f64>,
    ratio: RangeInclusive<f64>,
) -> impl Strategy<Value = InputGainParams> {
    (
        beta_lo,
        ratio,
        0.0..=3.0,
        0.0..=std::f64::consts::TAU,
        0.0..=3.0,
    )
        .prop_map(|(lo, r, freq, phase, coupling)| InputGainParams {
            beta_lo: lo,
            beta_hi: lo * r,
            freq,
            phase,
            coupling,
        })
}

/// Regressors with condition number at most `max_cond` (`>= 1`).
pub fn regressors<const N: usize>(max_cond: f64) -> impl Strategy<Value = RegressorParams<N>> {
    // Split the budget: scale ratio up to sqrt(max_cond), coupling (1+r)/(1-r) up to sqrt(max_cond).
    let c = max_cond.max(1.0).sqrt();
    let r_max = ((c - 1.0) / (c + 1.0)).min(0.9);
    (
        vector::<N>(1.0..=c),
        0.0..=r_max,
        matrix::<N>(0.0..=3.0),
        matrix::<N>(0.0..=std::f64::consts::TAU),
    )
        .prop_map(|(scale, r, coupling, phase)| RegressorParams {
            scale,
            r,
            coupling,
            phase,
        })
}

/// A random plant (1) for the given space.
pub fn plants<const N: usize>(space: &CaseSpace) -> impl Strategy<Value = PlantParams<N>> {
    (
        0.0..=space.alpha0_gain_max,
        perturbations::<N>(space.alpha_bar.clone(), space.t_end),
        input_gains(space.beta_lo.clone(), space.beta_ratio.clone()),
        regressors::<N>(space.max_cond),
    )
        .prop_map(
            |(alpha0_gain, perturbation, input_gain, regressor)| PlantParams {
                alpha0_gain,
                perturbation,
                input_gain,
                regressor,
            },
        )
}

/// Ranges of the leakage law's gains.
#[derive(Debug, Clone, PartialEq)]
pub struct LeakageGainSpace {
    /// `Omega` diagonal.
    pub omega: RangeInclusive<f64>,
    /// `mu` (use `1.0..=1.0` for the conventional PI surface).
    pub mu: RangeInclusive<f64>,
    /// `Gamma = diag(...)`.
    pub gamma: RangeInclusive<f64>,
    /// `eta`.
    pub eta: RangeInclusive<f64>,
    /// `rho`.
    pub rho: RangeInclusive<f64>,
    /// `eps`.
    pub eps: RangeInclusive<f64>,
    /// `Kbar(0)`.
    pub kbar0: RangeInclusive<f64>,
}

impl LeakageGainSpace {
    /// Gains for which Theorem 1's bound is informative (`omega1 >= 1`: `eta >= 1`,
    /// `lambda_min(Gamma) >= 0.5`, `rho >= 1`), not the paper's (note 5).
    pub fn informative() -> Self {
        Self {
            omega: 0.1..=1.0,
            mu: 0.6..=1.0,
            gamma: 0.5..=3.0,
            eta: 1.0..=4.0,
            rho: 1.0..=6.0,
            eps: 0.02..=1.0,
            kbar0: 0.01..=3.0,
        }
    }
}

/// Leakage-law gains in the admissible ranges (`Gamma` diagonal positive definite).
pub fn leakage_gains<const N: usize>(
    s: &LeakageGainSpace,
) -> impl Strategy<Value = LeakageLawParams<f64, N>> {
    (
        vector::<N>(s.omega.clone()),
        s.mu.clone(),
        vector::<N>(s.gamma.clone()),
        s.eta.clone(),
        s.rho.clone(),
        s.eps.clone(),
        s.kbar0.clone(),
    )
        .prop_map(|(omega, mu, g, eta, rho, eps, kbar0)| LeakageLawParams {
            omega,
            mu,
            gamma: SMatrix::from_diagonal(&g),
            eta,
            rho,
            eps,
            kbar0,
        })
}

/// Ranges of law (21)'s gains.
#[derive(Debug, Clone, PartialEq)]
pub struct BarrierGainSpace {
    /// `Omega` diagonal.
    pub omega: RangeInclusive<f64>,
    /// `mu`.
    pub mu: RangeInclusive<f64>,
    /// `iota`.
    pub iota: RangeInclusive<f64>,
    /// `Tc`.
    pub tc: RangeInclusive<f64>,
    /// `eps_t`.
    pub eps_t: RangeInclusive<f64>,
    /// `varrho`.
    pub varrho: RangeInclusive<f64>,
}

impl BarrierGainSpace {
    /// Moderate gains around the paper's.
    pub fn moderate() -> Self {
        Self {
            omega: 0.05..=1.0,
            mu: 0.6..=1.0,
            iota: 0.02..=0.5,
            tc: 1.0..=8.0,
            eps_t: 0.2..=2.0,
            varrho: 0.01..=1.0,
        }
    }
}

/// Law (21) gains in the admissible ranges (`theta_dot` form, reject at the barrier).
pub fn barrier_gains<const N: usize>(
    s: &BarrierGainSpace,
) -> impl Strategy<Value = BarrierLawParams<f64, N>> {
    (
        vector::<N>(s.omega.clone()),
        s.mu.clone(),
        s.iota.clone(),
        s.tc.clone(),
        s.eps_t.clone(),
        s.varrho.clone(),
    )
        .prop_map(|(omega, mu, iota, tc, eps_t, varrho)| BarrierLawParams {
            omega,
            mu,
            iota,
            tc,
            eps_t,
            varrho,
            p_form: asmc_core::PForm::ThetaDot,
            policy: BarrierPolicy::Reject,
        })
}

/// Whole cases: box, initial state, plant and gains.
pub fn cases<const N: usize, G: std::fmt::Debug + Clone>(
    space: &CaseSpace,
    gains: impl Strategy<Value = G>,
) -> impl Strategy<Value = Case<N, G>> {
    let t_end = space.t_end;
    (
        boxes::<N>(space.half_width.clone()),
        interior_fractions::<N>(space.max_fraction),
        plants::<N>(space),
        gains,
    )
        .prop_map(move |(bx, s0, plant, gains)| Case {
            bx,
            s0,
            plant,
            gains,
            t_end,
        })
}
