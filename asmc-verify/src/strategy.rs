//! proptest strategies for the objects of the paper's assumptions (shipped for users, as
//! `nalgebra::proptest` ships matrix strategies).
//!
//! Every strategy generates *parameters* ([`crate::plant`], [`crate::case`]); the objects are
//! built from them, so each generated or shrunk value satisfies the assumptions by construction:
//! `delta1 < 0 < delta2`, `x(0)` strictly inside, `||alpha|| <= max(alpha0, 1) alpha_bar`,
//! `beta in [beta_lo, beta_hi]`, `cond(Phi) <=` the requested bound, gains in the laws'
//! admissible ranges. Floats shrink towards the low end of their range, which here means: the
//! origin, no perturbation, `beta = beta_lo`, the identity regressor, the smallest gains.
//!
//! Because shrinking goes to the low end of each range, the low end itself must satisfy the
//! assumption: a range `0.0..=1.0` for a box's half-width would shrink to `delta1 = 0`, not a
//! box around the origin. Every strategy therefore **validates its ranges when it is
//! constructed** and panics with a message naming the parameter, the range and the rule (a
//! strategy is built once per test, outside any shrinking; an invalid range is a bug in the
//! test). The rules are available without panicking as [`check_range`],
//! [`CaseSpace::validate`], [`LeakageGainSpace::validate`] and [`BarrierGainSpace::validate`],
//! which return `Err(ParamError)`.

use crate::case::{Case, CaseSpace};
use crate::plant::{
    BoxParams, InputGainParams, PerturbationParams, PlantParams, RegressorParams, Sinusoid,
};
use asmc_core::{BarrierLawParams, BarrierPolicy, LeakageLawParams, ParamError};
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;
use std::ops::RangeInclusive;

/// What a range's ends must satisfy (both ends finite and `lo <= hi` always).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RangeRule {
    /// `lo > 0`.
    Positive,
    /// `lo >= 0`.
    NonNegative,
    /// `lo >= 1`.
    AtLeastOne,
    /// `0 < lo` and `hi <= 1`.
    UnitHalfOpen,
    /// Any finite range.
    Finite,
}

/// Checks `r` against `rule`: `Err` names `name`, the range and the rule.
pub fn check_range(name: &str, r: &RangeInclusive<f64>, rule: RangeRule) -> Result<(), ParamError> {
    let (lo, hi) = (*r.start(), *r.end());
    let shown = format!("{lo}..={hi}");
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err(ParamError::new(
            name,
            shown,
            "a non-empty finite range lo..=hi",
        ));
    }
    let (ok, rule_text) = match rule {
        RangeRule::Positive => (lo > 0.0, "lower end > 0 (shrinking goes to the lower end)"),
        RangeRule::NonNegative => (lo >= 0.0, "lower end >= 0"),
        RangeRule::AtLeastOne => (lo >= 1.0, "lower end >= 1"),
        RangeRule::UnitHalfOpen => (lo > 0.0 && hi <= 1.0, "within (0, 1]"),
        RangeRule::Finite => (true, ""),
    };
    if ok {
        Ok(())
    } else {
        Err(ParamError::new(name, shown, rule_text))
    }
}

fn check_value(name: &str, v: f64, ok: bool, rule: &str) -> Result<(), ParamError> {
    if ok && v.is_finite() {
        Ok(())
    } else {
        Err(ParamError::new(name, v, rule))
    }
}

#[track_caller]
fn valid(r: Result<(), ParamError>) {
    if let Err(e) = r {
        panic!("invalid strategy range: {e}");
    }
}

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
///
/// Panics unless `half_width` is a finite range with lower end `> 0`.
pub fn boxes<const N: usize>(
    half_width: RangeInclusive<f64>,
) -> impl Strategy<Value = BoxParams<N>> {
    valid(check_range("half_width", &half_width, RangeRule::Positive));
    (vector::<N>(half_width.clone()), vector::<N>(half_width)).prop_map(|(a, b)| BoxParams {
        delta1: -a,
        delta2: b,
    })
}

/// Signed fractions `s` with `|s_k| <= max_fraction < 1`: an initial state strictly inside
/// any box ([`BoxParams::point`]); shrinks towards the origin. Panics unless
/// `0 <= max_fraction < 1` (values above 0.999 are capped at 0.999).
pub fn interior_fractions<const N: usize>(
    max_fraction: f64,
) -> impl Strategy<Value = SVector<f64, N>> {
    valid(check_value(
        "max_fraction",
        max_fraction,
        (0.0..1.0).contains(&max_fraction),
        "in [0, 1)",
    ));
    let m = max_fraction.min(0.999);
    vector::<N>(-m..=m)
}

/// A smooth term of a perturbation. Panics unless `max_freq >= 0` (finite).
pub fn sinusoid<const N: usize>(max_freq: f64) -> impl Strategy<Value = Sinusoid<N>> {
    valid(check_value("max_freq", max_freq, max_freq >= 0.0, ">= 0"));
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
/// Panics unless `alpha_bar` has lower end `> 0` and `t_step_max >= 0`.
pub fn perturbations<const N: usize>(
    alpha_bar: RangeInclusive<f64>,
    t_step_max: f64,
) -> impl Strategy<Value = PerturbationParams<N>> {
    valid(check_range("alpha_bar", &alpha_bar, RangeRule::Positive));
    valid(check_value(
        "t_step_max",
        t_step_max,
        t_step_max >= 0.0,
        ">= 0",
    ));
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

/// Input gains with `beta_lo` in the range and `beta_hi/beta_lo` in `ratio`. Panics unless
/// `beta_lo`'s lower end is `> 0` and `ratio`'s is `>= 1`.
pub fn input_gains(
    beta_lo: RangeInclusive<f64>,
    ratio: RangeInclusive<f64>,
) -> impl Strategy<Value = InputGainParams> {
    valid(check_range("beta_lo", &beta_lo, RangeRule::Positive));
    valid(check_range("beta_ratio", &ratio, RangeRule::AtLeastOne));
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

/// Regressors with condition number at most `max_cond`. Panics unless `max_cond >= 1`.
pub fn regressors<const N: usize>(max_cond: f64) -> impl Strategy<Value = RegressorParams<N>> {
    valid(check_value("max_cond", max_cond, max_cond >= 1.0, ">= 1"));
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

/// A random plant (1) for the given space. Panics if [`CaseSpace::validate`] fails.
pub fn plants<const N: usize>(space: &CaseSpace) -> impl Strategy<Value = PlantParams<N>> {
    valid(space.validate());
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
    /// `lambda_min(Gamma) >= 0.5`, `rho >= 1`), not the paper's (reading 5).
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
    /// Every range's lower end satisfies the law's rule (`Omega`, `Gamma`, `eta`, `rho`, `eps`,
    /// `Kbar(0)` `> 0`, `mu` in `(0, 1]`), so shrinking keeps the gains admissible.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("omega", &self.omega, RangeRule::Positive)?;
        check_range("mu", &self.mu, RangeRule::UnitHalfOpen)?;
        check_range("gamma", &self.gamma, RangeRule::Positive)?;
        check_range("eta", &self.eta, RangeRule::Positive)?;
        check_range("rho", &self.rho, RangeRule::Positive)?;
        check_range("eps", &self.eps, RangeRule::Positive)?;
        check_range("kbar0", &self.kbar0, RangeRule::Positive)
    }
}

/// Leakage-law gains in the admissible ranges (`Gamma` diagonal positive definite). Panics if
/// [`LeakageGainSpace::validate`] fails.
pub fn leakage_gains<const N: usize>(
    s: &LeakageGainSpace,
) -> impl Strategy<Value = LeakageLawParams<f64, N>> {
    valid(s.validate());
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
    /// Every range's lower end satisfies the law's rule (`Omega`, `iota`, `Tc`, `eps_t`,
    /// `varrho` `> 0`, `mu` in `(0, 1]`), so shrinking keeps the gains admissible.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("omega", &self.omega, RangeRule::Positive)?;
        check_range("mu", &self.mu, RangeRule::UnitHalfOpen)?;
        check_range("iota", &self.iota, RangeRule::Positive)?;
        check_range("tc", &self.tc, RangeRule::Positive)?;
        check_range("eps_t", &self.eps_t, RangeRule::Positive)?;
        check_range("varrho", &self.varrho, RangeRule::Positive)
    }
}

/// Law (21) gains in the admissible ranges (`theta_dot` form, reject at the barrier). Panics
/// if [`BarrierGainSpace::validate`] fails.
pub fn barrier_gains<const N: usize>(
    s: &BarrierGainSpace,
) -> impl Strategy<Value = BarrierLawParams<f64, N>> {
    valid(s.validate());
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

/// Whole cases: box, initial state, plant and gains. Panics if [`CaseSpace::validate`] fails.
pub fn cases<const N: usize, G: std::fmt::Debug + Clone>(
    space: &CaseSpace,
    gains: impl Strategy<Value = G>,
) -> impl Strategy<Value = Case<N, G>> {
    valid(space.validate());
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
