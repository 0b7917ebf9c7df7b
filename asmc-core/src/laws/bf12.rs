//! The barrier-function design of Obeid et al. \[12\] as a composition.

use crate::controller::{BarrierPolicy, Controller, ControllerParams, InputScaling};
use crate::error::ParamError;
use crate::gain::ObeidGain;
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::{c, Real};
use crate::reference::ZeroReference;
use crate::surface::PlainSurface;
use crate::switching::Sign;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Gains of \[12\] as the Access paper uses it (Sec. V.C).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct ObeidParams<T: Real, const N: usize> {
    /// Reaching-phase adaptation rate `gbar >= 0`.
    pub gbar: T,
    /// Initial reaching-phase gains `gamma_a(0) >= 0`.
    pub gamma0: SVector<T, N>,
    /// Barriers `eps_a > 0`.
    pub eps: SVector<T, N>,
    /// Barrier-phase scales `F_a > 0`.
    pub f: SVector<T, N>,
    /// What the controller does at a barrier (absent in a stored set: reject).
    #[cfg_attr(feature = "serde", serde(default))]
    pub policy: BarrierPolicy,
}

impl<T: Real> ObeidParams<T, 2> {
    /// Sec. V.C: `gbar = 12.2`, `gamma(0) = [15, 10]`, `eps = [0.08, 0.03]`, `F = [17, 9]`;
    /// [`BarrierPolicy::Reject`].
    ///
    /// ```
    /// let p = asmc_core::ObeidParams::<f64, 2>::paper();
    /// assert_eq!(p.eps[1], 0.03);
    /// ```
    pub fn paper() -> Self {
        Self {
            gbar: c(12.2),
            gamma0: SVector::<T, 2>::new(c(15.0), c(10.0)),
            eps: SVector::<T, 2>::new(c(0.08), c(0.03)),
            f: SVector::<T, 2>::new(c(17.0), c(9.0)),
            policy: BarrierPolicy::Reject,
        }
    }
}

impl<T: Real, const N: usize> ObeidParams<T, N> {
    /// The same with another barrier policy.
    pub fn with_policy(mut self, policy: BarrierPolicy) -> Self {
        self.policy = policy;
        self
    }
}

/// The composed design \[12\].
pub type ObeidLaw<T, const N: usize, Mo, Ma> =
    Controller<Mo, Ma, PlainSurface, ZeroReference, ObeidGain<T, N>, Sign, ControllerParams<T, N>>;

/// Composes \[12\]: plain surface `s = chi`, no reference, [`ObeidGain`], componentwise sign,
/// `Gamma = 0`, no `beta_lo` normalisation, the barrier policy `p.policy`:
///
/// `u = -Phi^{-1} J [K_1 sign(s_1), ..., K_N sign(s_N)]`.
///
/// The paper applies it on the unconstrained image-plane error, i.e. with the identity map
/// (`asmc_constraints::IdentityMap`, `J = I`, `s = x`): `u = -Phi^{-1}[K_u sign(s_u), K_v sign(s_v)]`.
/// The map is a parameter so that the same design can be run over any map.
pub fn obeid_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &ObeidParams<T, N>,
) -> Result<ObeidLaw<T, N, Mo, Ma>, ParamError> {
    Controller::new(
        model,
        map,
        PlainSurface,
        ZeroReference,
        ObeidGain::new(p.gbar, p.gamma0, p.eps, p.f)?,
        Sign,
        ControllerParams::new()
            .with_scaling(InputScaling::Unit)
            .with_barrier(p.policy),
    )
}
