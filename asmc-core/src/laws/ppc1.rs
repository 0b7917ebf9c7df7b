//! The prescribed-performance control of \[1\] as a [`FunnelPi`] (reconstruction).

use super::funnel_pi::{FunnelPi, ProportionalForm};
use crate::error::ParamError;
use crate::gain::ConstantGain;
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::{c, Real};
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Gains of the PPC of \[1\] (reconstruction; Sec. V.C prints `K1 = diag[0.1, 0.16]`,
/// `K2 = diag[0.0025, 0.001]`, and the funnel's `rho_inf = 0.1`, `l = 0.2`).
///
/// **Reading of `K2`** (not confirmed by the source): an integral-of-`eps` gain outside the
/// gradient, `u = -Phi^{-1} (K1 Q eps + K2 int_0^t eps dt)`, the most plausible reading per the
/// references file. Keeping `Q` off the integral makes `K2 int eps` an estimate of a slowly
/// varying input-space disturbance (`K2 int eps -> alpha/beta` at rest) and avoids amplifying
/// wind-up by `Q` near the walls.
///
/// **The funnel is the map's, not the law's.** [`ppc_law`] takes the funnel as its constraint
/// map and never reads its shape, so the shape (`rho(0)`, `rho_inf`, `l`) is not here: it is
/// built and checked once, with the map, e.g. in `asmc-constraints`
/// `FunnelMap::over_box(delta1, delta2, &PerformanceFunction::ppc_paper())` (the box at
/// `t = 0`, shrinking to `rho_inf/rho(0)` of it; `rho(0)` is not printed, `rho(0) = 1`, a
/// normalised performance function so that the funnel starts as the field-of-view box, is this
/// reconstruction's choice).
///
/// **Sampled-time caveat** (found in `tests/comparison.rs`): near the centre the gradient form's
/// loop gain is `beta K1 Q(0)^2`, `Q(0) = 1/rho_h`, `rho_h = 2ab/(a+b)`; as the funnel shrinks
/// tenfold it grows a hundredfold. On the paper's box the v channel (upper wall 0.11) ends at
/// `K1 Q(0)^2 ~ 500 1/s`, beyond forward Euler's limit `2 fs = 60 1/s` at 30 Hz, so a sampled
/// loop with these gains loses the funnel once it has shrunk, while the continuous-time loop
/// keeps it. A reproduction of Table 1 should report this next to the paper's numbers rather
/// than tune it away.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct PpcParams<T: Real, const N: usize> {
    /// `K1` (diagonal, `> 0`): the proportional gain on `Q eps`.
    pub k1: SVector<T, N>,
    /// `K2` (diagonal, `>= 0`): the integral gain on `int eps` (reading above).
    pub k2: SVector<T, N>,
}

impl<T: Real> PpcParams<T, 2> {
    /// The gains of Sec. V.C: `K1 = diag[0.1, 0.16]`, `K2 = diag[0.0025, 0.001]`.
    ///
    /// ```
    /// let p = asmc_core::laws::PpcParams::<f64, 2>::paper();
    /// assert_eq!(p.k1[1], 0.16);
    /// assert_eq!(p.k2[0], 0.0025);
    /// ```
    pub fn paper() -> Self {
        Self {
            k1: SVector::from([c(0.1), c(0.16)]),
            k2: SVector::from([c(0.0025), c(0.001)]),
        }
    }
}

/// The PPC law of \[1\] as a [`FunnelPi`]: constant gain `K1`, gradient form, `K_I = K2`.
pub type PpcLaw<T, const N: usize, Mo, Ma> = FunnelPi<T, N, Mo, Ma, ConstantGain<T, N>>;

/// Composes the PPC reconstruction of \[1\] over the given funnel map:
/// `u = -Phi^{-1} (K1 Q eps + K2 int_0^t eps dt)`, `Q = d eps/dx` ([`PpcParams`] for the
/// readings). Checks `K1 > 0` (reported as `K1[i]`) and `K2 >= 0` (`K2[i]`).
pub fn ppc_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &PpcParams<T, N>,
) -> Result<PpcLaw<T, N, Mo, Ma>, ParamError> {
    FunnelPi::with_names(
        model,
        map,
        ConstantGain::named("K1", p.k1)?,
        p.k2,
        ProportionalForm::Gradient,
        "K2",
    )
}
