//! The adaptive PI with performance constraints of \[31\] as a [`FunnelPi`] (reconstruction).

use super::funnel_pi::{FunnelPi, ProportionalForm};
use crate::error::ParamError;
use crate::gain::AdaptivePiGain;
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::{c, Real};
use crate::validate;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Gains of the adaptive PI with performance constraints of \[31\] (reconstruction; Sec. V.C
/// prints `Kp_bar = 0.05`, `beta = 0.1`, `iota = 0.5`, `sigma = 0.1`, `gamma = 0.05`,
/// and the funnel's `eta_0 = 0.5`, `eta_inf = 0.25`, `a_0 = 0.5`). The law:
///
/// ```text
/// eta(t) = (eta_0 - eta_inf) e^{-a_0 t} + eta_inf,   eps = funnel-transformed error (as [1])
/// u = -Phi^{-1} ((Kp_bar + Khat) eps + beta int_0^t eps dt),   Khat' = gamma ||eps||^2 - sigma Khat
/// ```
///
/// Parameter mapping: `Kp_bar` nominal proportional gain; `Khat` the adaptive increment
/// (`gamma` rate, `sigma` leakage), `Khat(0) = khat0` (not printed; `0`); `beta` the integral
/// gain; `eta_0`, `eta_inf`, `a_0` the funnel's shape. As for \[1\] ([`PpcParams`](super::PpcParams))
/// the funnel is the map's: [`adaptive_pi_law`] never reads it, so it is built and checked once,
/// with the map, e.g. in `asmc-constraints`
/// `FunnelMap::over_box(delta1, delta2, &PerformanceFunction::adaptive_pi_paper())` (the
/// field-of-view box at `t = 0`, shrinking to `eta_inf/eta_0 = 1/2` of it: `eta_0 = 0.5`
/// exceeds every wall of the paper's box, so `eta` cannot be an absolute bound there).
///
/// **`iota` is unused.** The references file names it as the alternative integral gain
/// (`beta = 0.1` or `iota = 0.5`); the reconstruction takes `beta`, and no other role
/// (an initial gain, an integral exponent) is supported by anything that could be read. It is
/// kept, and validated as finite and `>= 0`, so that Table 1's gain set is recorded whole.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct AdaptivePiParams<T: Real> {
    /// Nominal proportional gain `Kp_bar > 0`.
    pub kp_bar: T,
    /// Integral gain `beta >= 0`.
    pub beta: T,
    /// `iota`: recorded, unused (see above).
    pub iota: T,
    /// Leakage `sigma > 0`.
    pub sigma: T,
    /// Adaptation rate `gamma > 0`.
    pub gamma: T,
    /// `Khat(0) >= 0` (not printed; `0`).
    pub khat0: T,
}

impl<T: Real> AdaptivePiParams<T> {
    /// The gains of Sec. V.C, with `Khat(0) = 0`.
    ///
    /// ```
    /// let p = asmc_core::laws::AdaptivePiParams::<f64>::paper();
    /// assert_eq!(p.kp_bar, 0.05);
    /// assert_eq!(p.khat0, 0.0);
    /// ```
    pub fn paper() -> Self {
        Self {
            kp_bar: c(0.05),
            beta: c(0.1),
            iota: c(0.5),
            sigma: c(0.1),
            gamma: c(0.05),
            khat0: T::zero(),
        }
    }
}

/// The adaptive PI law of \[31\] as a [`FunnelPi`]: adaptive scalar gain, plain form,
/// `K_I = beta I`.
pub type AdaptivePiLaw<T, const N: usize, Mo, Ma> = FunnelPi<T, N, Mo, Ma, AdaptivePiGain<T>>;

/// Composes the adaptive PI reconstruction of \[31\] over the given funnel map
/// ([`AdaptivePiParams`] for the law and the readings). Checks `Kp_bar > 0`, `gamma > 0`,
/// `sigma > 0`, `Khat(0) >= 0`, `beta >= 0` and `iota >= 0` (all finite), in that order.
pub fn adaptive_pi_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &AdaptivePiParams<T>,
) -> Result<AdaptivePiLaw<T, N, Mo, Ma>, ParamError> {
    let gain = AdaptivePiGain::new(p.kp_bar, p.gamma, p.sigma, p.khat0)?;
    validate::non_negative("beta", p.beta)?;
    validate::non_negative("iota", p.iota)?;
    FunnelPi::with_names(
        model,
        map,
        gain,
        SVector::repeat(p.beta),
        ProportionalForm::Plain,
        "beta",
    )
}
