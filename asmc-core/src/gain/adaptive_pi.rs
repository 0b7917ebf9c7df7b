//! The adaptive proportional gain of \[31\] (reconstruction).

use super::{GainContext, GainLaw};
use crate::error::{ControlError, ParamError};
use crate::real::Real;
use crate::signals::norm;
use crate::switching::Gain;
use crate::validate;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// `Khat' = gamma ||sigma||^2 - sigma_l Khat`, `Khat(0) = khat0 >= 0`, where `sigma` is the
/// error the law acts on (`eps` in [`FunnelPi`](crate::FunnelPi)) and `sigma_l` the leakage (the paper's
/// `sigma = 0.1`, renamed here to avoid the clash with the sliding variable).
///
/// With `khat0 >= 0`, `Khat` stays non-negative in continuous time (and under forward Euler
/// for `sigma_l dt < 1`).
///
/// Serialised as its [`AdaptivePiGainSpec`]: deserialising goes through the constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "AdaptivePiGainSpec<T>", into = "AdaptivePiGainSpec<T>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct AdaptivePiGain<T: Real> {
    kp_bar: T,
    gamma: T,
    leakage: T,
    khat0: T,
}

impl<T: Real> AdaptivePiGain<T> {
    /// Validates `Kp_bar > 0`, `gamma > 0`, `sigma > 0` (leakage), `Khat(0) >= 0`.
    ///
    /// ```
    /// use asmc_core::gain::AdaptivePiGain;
    /// assert!(AdaptivePiGain::new(0.05, 0.05, 0.1, 0.0).is_ok());
    /// assert_eq!(AdaptivePiGain::new(0.05, 0.05, 0.0, 0.0).unwrap_err().name, "sigma");
    /// ```
    pub fn new(kp_bar: T, gamma: T, leakage: T, khat0: T) -> Result<Self, ParamError> {
        Ok(Self {
            kp_bar: validate::positive("Kp_bar", kp_bar)?,
            gamma: validate::positive("gamma", gamma)?,
            leakage: validate::positive("sigma", leakage)?,
            khat0: validate::non_negative("Khat(0)", khat0)?,
        })
    }
    /// Nominal gain `Kp_bar`.
    pub fn kp_bar(&self) -> T {
        self.kp_bar
    }
    /// Adaptation rate `gamma`.
    pub fn gamma(&self) -> T {
        self.gamma
    }
    /// Leakage (the paper's `sigma` for \[31\]).
    pub fn leakage(&self) -> T {
        self.leakage
    }
    /// `Khat(0)`.
    pub fn khat0(&self) -> T {
        self.khat0
    }
}

/// The serialised form of a [`AdaptivePiGain`], its constructor's arguments: deserialising goes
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
pub struct AdaptivePiGainSpec<T: Real> {
    /// Nominal gain `Kp_bar > 0`.
    pub kp_bar: T,
    /// Adaptation rate `gamma > 0`.
    pub gamma: T,
    /// Leakage (the paper's `sigma` for \[31\]) `> 0`.
    pub leakage: T,
    /// `Khat(0) >= 0`.
    pub khat0: T,
}

impl<T: Real> TryFrom<AdaptivePiGainSpec<T>> for AdaptivePiGain<T> {
    type Error = ParamError;
    fn try_from(s: AdaptivePiGainSpec<T>) -> Result<Self, ParamError> {
        AdaptivePiGain::new(s.kp_bar, s.gamma, s.leakage, s.khat0)
    }
}

impl<T: Real> From<AdaptivePiGain<T>> for AdaptivePiGainSpec<T> {
    fn from(v: AdaptivePiGain<T>) -> Self {
        Self {
            kp_bar: v.kp_bar,
            gamma: v.gamma,
            leakage: v.leakage,
            khat0: v.khat0,
        }
    }
}

impl<T: Real, const N: usize> GainLaw<T, N> for AdaptivePiGain<T> {
    const USES_REGRESSOR_NORM: bool = false;
    const HAS_TRANSITIONS: bool = false;
    type State = T;
    type Error = ControlError;
    fn initial_state(&self) -> T {
        self.khat0
    }
    #[inline]
    fn gain(&self, _ctx: &GainContext<T, N>, khat: &T) -> Result<Gain<T, N>, ControlError> {
        Ok(Gain::Scalar(self.kp_bar + *khat))
    }
    #[inline]
    fn state_derivative(&self, ctx: &GainContext<T, N>, khat: &T) -> T {
        let n = norm(&ctx.sigma);
        self.gamma * n * n - self.leakage * *khat
    }
    /// `Khat >= 0`, as the law keeps it from `Khat(0) >= 0`.
    fn check_state(&self, t: T, khat: &T) -> Result<(), ControlError> {
        super::non_negative_state(t, "adaptive gain Khat", *khat)
    }
    /// One Euler step gives `Khat+ = (1 - sigma_l dt) Khat + gamma dt ||sigma||^2`, which keeps
    /// `Khat >= 0` only if `sigma_l dt < 1`.
    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        if self.leakage * dt < T::one() {
            Ok(())
        } else {
            Err(ParamError::new(
                "fs",
                crate::real::to_f64(T::one() / dt),
                format_args!(
                    "> sigma = {} so that a forward-Euler step keeps Khat >= 0 (sigma / fs < 1)",
                    crate::real::to_f64(self.leakage)
                ),
            ))
        }
    }
}
