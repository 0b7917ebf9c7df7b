//! The prescribed-time prescribed-bound design \[13\] as a composition (reconstruction).

use crate::controller::{BarrierPolicy, Controller, ControllerParams, LawRules};
use crate::error::ParamError;
use crate::gain::BarrierGain;
use crate::generator::{PForm, TimeBaseGenerator};
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::{c, Real};
use crate::surface::PlainSurface;
use crate::switching::UnitVector;
use crate::validate;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Gains of the PTPB design \[13\] as reconstructed here (confidence low: the source was not
/// found; see `docs/reconstructions.md`).
///
/// The mapping of Sec. V.C's parameter names onto law (21)'s structure is a **guess**:
/// `Tc = 1` is the generator's prescribed time, `eps = 0.18` the barrier, `alpha = 0.06` the
/// barrier gain (law (21)'s `varrho`), `kappa = 0.1` the generator's offset `iota`, and
/// `Theta = 1` a dimensionless scale of the robust gain, `K = Theta alpha ||e||/(eps - ||e||)`
/// (idle at the paper's value).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct PtpbParams<T: Real> {
    /// Prescribed time `Tc > 0`.
    pub tc: T,
    /// Barrier `eps > 0`.
    pub eps: T,
    /// Barrier gain `alpha > 0`.
    pub alpha: T,
    /// Generator offset `iota > 0` (the paper's "kappa = 0.1").
    pub iota: T,
    /// Scale `Theta > 0` of the robust gain.
    pub theta: T,
    /// Form of the generator's rate.
    pub p_form: PForm,
    /// What the controller does at the barrier.
    pub policy: BarrierPolicy,
}

impl<T: Real> PtpbParams<T> {
    /// Sec. V.C: `Tc = 1`, `eps = 0.18`, `alpha = 0.06`, `iota = kappa = 0.1`, `Theta = 1`;
    /// `theta_dot` form, and [`BarrierPolicy::RestartReference`] because Remark 8 credits \[13\]
    /// with the time-resetting scheme.
    pub fn paper() -> Self {
        Self {
            tc: T::one(),
            eps: c(0.18),
            alpha: c(0.06),
            iota: c(0.1),
            theta: T::one(),
            p_form: PForm::ThetaDot,
            policy: BarrierPolicy::RestartReference,
        }
    }
    /// The same with another barrier policy.
    pub fn with_policy(mut self, policy: BarrierPolicy) -> Self {
        self.policy = policy;
        self
    }
}

/// The composed reconstruction of \[13\].
pub type PtpbLaw<T, const N: usize, Mo, Ma> = Controller<
    Mo,
    Ma,
    PlainSurface,
    TimeBaseGenerator<T>,
    BarrierGain<T>,
    UnitVector,
    ControllerParams<T, N>,
>;

/// Composes the PTPB reconstruction of \[13\]: `sigma = chi` (plain surface), the time-base
/// generator (20), [`BarrierGain::without_state_dependence`], unit vector, `Gamma = 0`,
/// `beta_lo` normalisation:
///
/// `u = beta_lo^{-1} Phi^{-1} J (-p kappa - K e/||e||)`, `K = Theta alpha ||e||/(eps - ||e||)`.
///
/// \[13\] has no constraint map: use the identity map (`asmc_constraints::IdentityMap`, `J = I`,
/// `sigma = x`) for the design as reconstructed. Validates `Tc, eps, alpha, iota, Theta > 0`.
pub fn ptpb_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &PtpbParams<T>,
) -> Result<PtpbLaw<T, N, Mo, Ma>, ParamError> {
    let eps = validate::positive("eps", p.eps)?;
    let alpha = validate::positive("alpha", p.alpha)?;
    let theta = validate::positive("Theta", p.theta)?;
    validate::positive("beta_lo", model.beta_lo())?;
    Controller::new(
        model,
        map,
        PlainSurface,
        TimeBaseGenerator::new(p.tc, p.iota, p.p_form)?,
        BarrierGain::without_state_dependence(theta * alpha, eps)?,
        UnitVector,
        ControllerParams::new().with_barrier(p.policy),
    )?
    .with_law_rules(LawRules::BETA_LO)
}
