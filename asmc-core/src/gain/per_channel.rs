//! A leakage-adapted gain per channel, scaled by the regressor norm and the map's Jacobian:
//! PLASMC's per-axis `kappa` (issue 15).

use super::{GainContext, GainLaw};
use crate::error::{ControlError, ParamError};
use crate::real::{to_f64, Real};
use crate::switching::Gain;
use crate::validate;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A leakage (sigma-modification) adaptive gain with one adaptive state per channel, scaled by
/// the regressor norm `r = ||Theta||_F` ([`GainContext::regressor_norm`]) and by the inverse of
/// the map's Jacobian `J` ([`GainContext::jacobian`]):
///
/// ```text
/// K_k     = Kbar_k r / J_k                                   (a Gain::PerChannel)
/// Kbar_k' = eta_k r |sigma_k| / J_k - rho_k eta_k Kbar_k,    Kbar_k(0) > 0
/// ```
///
/// Channel by channel this is the leakage law (9) ([`LeakageGain`](crate::LeakageGain),
/// `K = Kbar h ||f||`, `Kbar' = eta h ||sigma|| ||f|| - rho eta Kbar`) with `h ||f||` replaced
/// by `r / J_k` and `||sigma||` by `|sigma_k|`: the gain in the map's coordinates that dominates
/// a perturbation `Theta theta` entering in `x` coordinates, which the map's inverse Jacobian
/// `1/J_k = dzeta_k/dx_k` magnifies near a wall. It is PLASMC's `kappa` (the lab's
/// `kappa_Solver.m`: `kappa' = ||Theta|| N G |sigma| - N P kappa`, `N = diag(eta)`,
/// `P = diag(rho)`, `G = 1/J`), whose robust term is `||Theta|| G diag(kappa) sat(sigma/E)`:
/// with [`PerChannelSaturation`](crate::PerChannelSaturation) as the switching, the composed
/// controller forms exactly that. From `Kbar_k(0) > 0` every `Kbar_k` stays positive
/// (`Kbar_k' >= -rho_k eta_k Kbar_k`).
///
/// Serialised as its [`PerChannelLeakageGainSpec`]: deserialising goes through the
/// constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        try_from = "PerChannelLeakageGainSpec<T, N>",
        into = "PerChannelLeakageGainSpec<T, N>"
    )
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct PerChannelLeakageGain<T: Real, const N: usize> {
    eta: SVector<T, N>,
    rho: SVector<T, N>,
    kbar0: SVector<T, N>,
}

impl<T: Real, const N: usize> PerChannelLeakageGain<T, N> {
    /// Validates `eta_k > 0`, `rho_k > 0` and `Kbar_k(0) > 0` for every channel (the error
    /// names the component, e.g. `eta[2]`).
    ///
    /// ```
    /// use asmc_core::PerChannelLeakageGain;
    /// use nalgebra::Vector3;
    /// let g = PerChannelLeakageGain::new(Vector3::new(1.0, 1.0, 2.0), Vector3::repeat(0.1), Vector3::repeat(0.5))?;
    /// assert_eq!(g.eta()[2], 2.0);
    /// let bad = PerChannelLeakageGain::new(Vector3::new(1.0, 0.0, 2.0), Vector3::repeat(0.1), Vector3::repeat(0.5));
    /// assert_eq!(bad.unwrap_err().name(), "eta[1]");
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn new(
        eta: SVector<T, N>,
        rho: SVector<T, N>,
        kbar0: SVector<T, N>,
    ) -> Result<Self, ParamError> {
        for k in 0..N {
            validate::positive_as(&validate::component_name("eta", k), eta[k], "> 0")?;
            validate::positive_as(&validate::component_name("rho", k), rho[k], "> 0")?;
            validate::positive_as(&validate::component_name("Kbar(0)", k), kbar0[k], "> 0")?;
        }
        Ok(Self { eta, rho, kbar0 })
    }
    /// The adaptation rates `eta_k`.
    pub fn eta(&self) -> SVector<T, N> {
        self.eta
    }
    /// The leakages `rho_k`.
    pub fn rho(&self) -> SVector<T, N> {
        self.rho
    }
    /// The initial gains `Kbar_k(0)`.
    pub fn kbar0(&self) -> SVector<T, N> {
        self.kbar0
    }
}

/// The serialised form of a [`PerChannelLeakageGain`], its constructor's arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct PerChannelLeakageGainSpec<T: Real, const N: usize> {
    /// Adaptation rates `eta_k > 0`.
    pub eta: SVector<T, N>,
    /// Leakages `rho_k > 0`.
    pub rho: SVector<T, N>,
    /// Initial gains `Kbar_k(0) > 0`.
    pub kbar0: SVector<T, N>,
}

impl<T: Real, const N: usize> TryFrom<PerChannelLeakageGainSpec<T, N>>
    for PerChannelLeakageGain<T, N>
{
    type Error = ParamError;
    fn try_from(s: PerChannelLeakageGainSpec<T, N>) -> Result<Self, ParamError> {
        PerChannelLeakageGain::new(s.eta, s.rho, s.kbar0)
    }
}

impl<T: Real, const N: usize> From<PerChannelLeakageGain<T, N>>
    for PerChannelLeakageGainSpec<T, N>
{
    fn from(v: PerChannelLeakageGain<T, N>) -> Self {
        Self {
            eta: v.eta,
            rho: v.rho,
            kbar0: v.kbar0,
        }
    }
}

impl<T: Real, const N: usize> GainLaw<T, N> for PerChannelLeakageGain<T, N> {
    const HAS_TRANSITIONS: bool = false;
    type State = SVector<T, N>;
    type Error = ControlError;
    fn initial_state(&self) -> SVector<T, N> {
        self.kbar0
    }
    #[inline]
    fn gain(
        &self,
        ctx: &GainContext<T, N>,
        kbar: &SVector<T, N>,
    ) -> Result<Gain<T, N>, ControlError> {
        Ok(Gain::PerChannel(
            kbar.component_div(&ctx.jacobian) * ctx.regressor_norm,
        ))
    }
    #[inline]
    fn state_derivative(&self, ctx: &GainContext<T, N>, kbar: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|k, _| {
            self.eta[k] * ctx.regressor_norm * ctx.sigma[k].abs() / ctx.jacobian[k]
                - self.rho[k] * self.eta[k] * kbar[k]
        })
    }
    /// Every `Kbar_k >= 0`, as the law keeps them from `Kbar_k(0) > 0`.
    fn check_state(&self, t: T, kbar: &SVector<T, N>) -> Result<(), ControlError> {
        kbar.iter()
            .try_for_each(|k| super::non_negative_state(t, "adaptive gain Kbar_k", *k))
    }
    /// One Euler step keeps every `Kbar_k > 0` only if `rho_k eta_k dt < 1` for every channel.
    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        let fastest = self.rho.component_mul(&self.eta).max();
        if fastest * dt < T::one() {
            Ok(())
        } else {
            Err(ParamError::new(
                "fs",
                to_f64(T::one() / dt),
                format_args!(
                    "> max_k rho_k eta_k = {} so that a forward-Euler step keeps every Kbar_k > 0",
                    to_f64(fastest)
                ),
            ))
        }
    }
}
