//! Law (21): the barrier-function composition with the time-base generator (20), (22).

use crate::controller::{BarrierPolicy, Controller, ControllerParams, LawRules};
use crate::error::ParamError;
use crate::gain::BarrierGain;
use crate::generator::{PForm, TimeBaseGenerator};
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::{c, Real};
use crate::surface::PiSurface;
use crate::switching::UnitVector;
use crate::validate;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Gains of the barrier-function law (21): `Omega`, `mu` (surface (7)), the generator's `iota`
/// and `Tc` ((20), (22)), the barrier `eps_t` and `varrho`, the form of `p` and the barrier
/// policy.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct BarrierLawParams<T: Real, const N: usize> {
    /// Diagonal of `Omega > 0`.
    pub omega: SVector<T, N>,
    /// Surface exponent, `0 < mu <= 1`.
    pub mu: T,
    /// Generator offset `iota > 0`.
    pub iota: T,
    /// Prescribed time `Tc > 0`.
    pub tc: T,
    /// Barrier `eps_t > 0`.
    pub eps_t: T,
    /// Barrier gain `varrho > 0`.
    pub varrho: T,
    /// Form of the generator's rate (reading 1 of `docs/readings.md`).
    pub p_form: PForm,
    /// What the controller does when a sample finds `||e|| >= eps_t` (reading 8 of `docs/readings.md`).
    pub policy: BarrierPolicy,
}

impl<T: Real, const N: usize> BarrierLawParams<T, N> {
    /// The gains of the paper's experiment (Sec. V.C): `Omega = 0.1 I`, `iota = 0.1`,
    /// `eps_t = 1`, `varrho = 0.015`, `Tc = 10 s`, `mu = 1`; the `theta_dot` form of `p`
    /// (reading 1) and [`BarrierPolicy::Reject`](crate::BarrierPolicy::Reject).
    ///
    /// ```
    /// let p = asmc_core::BarrierLawParams::<f64, 2>::paper();
    /// assert_eq!(p.varrho, 0.015);
    /// ```
    pub fn paper() -> Self {
        Self {
            omega: SVector::repeat(c(0.1)),
            mu: T::one(),
            iota: c(0.1),
            tc: c(10.0),
            eps_t: T::one(),
            varrho: c(0.015),
            p_form: PForm::ThetaDot,
            policy: BarrierPolicy::Reject,
        }
    }
    /// The same with another `mu`.
    pub fn with_mu(mut self, mu: T) -> Self {
        self.mu = mu;
        self
    }
    /// The same with another barrier policy.
    pub fn with_policy(mut self, policy: BarrierPolicy) -> Self {
        self.policy = policy;
        self
    }
}

/// Law (21) over a constraint map.
pub type BarrierLaw<T, const N: usize, Mo, Ma> = Controller<
    Mo,
    Ma,
    PiSurface<T, N>,
    TimeBaseGenerator<T>,
    BarrierGain<T>,
    UnitVector,
    ControllerParams<T, N>,
>;

/// Composes law (21): PI surface (7) + time-base generator (20), (22) + barrier gain +
/// unit vector, `Gamma = 0`, `beta_lo` normalisation:
///
/// ```text
/// e = sigma - kappa,  kappa' = -p kappa,  kappa(0) = sigma(0)
/// w = -p kappa - K h ||f|| [e]^0 - Omega [chi]^mu,   K = varrho ||e|| / (eps_t - ||e||)
/// u = beta_lo^{-1} Phi^{-1} Lambda Psi_zeta w
/// ```
///
/// (the composition's `v = kappa_dot - K s(e) - drift` with `kappa_dot = -p kappa`, the
/// generator's rate). Every gain is validated.
pub fn barrier_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &BarrierLawParams<T, N>,
) -> Result<BarrierLaw<T, N, Mo, Ma>, ParamError> {
    validate::positive("beta_lo", model.beta_lo())?;
    Controller::new(
        model,
        map,
        PiSurface::new(p.omega, p.mu)?,
        TimeBaseGenerator::new(p.tc, p.iota, p.p_form)?,
        BarrierGain::new(p.varrho, p.eps_t)?,
        UnitVector,
        ControllerParams::new().with_barrier(p.policy),
    )?
    .with_law_rules(LawRules::BETA_LO)
}
