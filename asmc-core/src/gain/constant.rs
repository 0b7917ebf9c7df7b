//! A non-adaptive per-channel gain (\[1\]'s `K1`).

use super::{GainContext, GainLaw};
use crate::error::{ControlError, ParamError};
use crate::real::Real;
use crate::switching::Gain;
use crate::validate;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A non-adaptive gain `K = diag(k)` (per channel), e.g. \[1\]'s `K1`. Usable in any
/// composition that takes a [`GainLaw`].
///
/// Serialised as its [`ConstantGainSpec`]: deserialising goes through the constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "ConstantGainSpec<T, N>", into = "ConstantGainSpec<T, N>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct ConstantGain<T: Real, const N: usize> {
    k: SVector<T, N>,
}

impl<T: Real, const N: usize> ConstantGain<T, N> {
    /// Validates `k > 0` componentwise (reported as `K[i]`).
    ///
    /// ```
    /// use asmc_core::gain::ConstantGain;
    /// use nalgebra::Vector2;
    /// assert!(ConstantGain::new(Vector2::new(0.1, 0.16)).is_ok());
    /// assert!(ConstantGain::new(Vector2::new(0.1, 0.0)).is_err());
    /// ```
    pub fn new(k: SVector<T, N>) -> Result<Self, ParamError> {
        Self::named("K", k)
    }
    pub(crate) fn named(name: &str, k: SVector<T, N>) -> Result<Self, ParamError> {
        Ok(Self {
            k: validate::positive_diag(name, &k)?,
        })
    }
    /// The diagonal `k`.
    pub fn k(&self) -> SVector<T, N> {
        self.k
    }
}

/// The serialised form of a [`ConstantGain`], its constructor's arguments: deserialising goes
/// through the same checks, so a stored value is validated like a constructed one.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct ConstantGainSpec<T: Real, const N: usize> {
    /// The diagonal `k > 0`.
    pub k: SVector<T, N>,
}

impl<T: Real, const N: usize> TryFrom<ConstantGainSpec<T, N>> for ConstantGain<T, N> {
    type Error = ParamError;
    fn try_from(s: ConstantGainSpec<T, N>) -> Result<Self, ParamError> {
        ConstantGain::new(s.k)
    }
}

impl<T: Real, const N: usize> From<ConstantGain<T, N>> for ConstantGainSpec<T, N> {
    fn from(v: ConstantGain<T, N>) -> Self {
        Self { k: v.k }
    }
}

impl<T: Real, const N: usize> GainLaw<T, N> for ConstantGain<T, N> {
    const USES_REGRESSOR_NORM: bool = false;
    const HAS_TRANSITIONS: bool = false;
    type State = ();
    type Error = ControlError;
    fn initial_state(&self) {}
    #[inline]
    fn gain(&self, _ctx: &GainContext<T, N>, _s: &()) -> Result<Gain<T, N>, ControlError> {
        Ok(Gain::PerChannel(self.k))
    }
    #[inline]
    fn state_derivative(&self, _ctx: &GainContext<T, N>, _s: &()) {}
}
