//! The leakage (sigma-modification) adaptive gain of law (9).

use super::{GainContext, GainLaw};
use crate::error::{ControlError, ParamError};
use crate::real::Real;
use crate::signals::norm;
use crate::switching::Gain;
use crate::validate;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The leakage (sigma-modification) adaptive gain of law (9):
/// `K = Kbar h ||f||`, `Kbar' = eta h ||sigma|| ||f|| - rho eta Kbar`, `Kbar(0) > 0`.
///
/// This is the single-term case of the state-dependent gains of \[30\]/\[3\]
/// (`theta_i' = eta_i ||s|| ||xi||^i - alpha_i eta_i theta_i` with `||xi|| <-> h ||f||`).
///
/// Serialised as its [`LeakageGainSpec`]: deserialising goes through the constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "LeakageGainSpec<T>", into = "LeakageGainSpec<T>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct LeakageGain<T: Real> {
    eta: T,
    rho: T,
    kbar0: T,
}

impl<T: Real> LeakageGain<T> {
    /// Validates `eta > 0`, `rho > 0`, `Kbar(0) > 0`.
    ///
    /// ```
    /// use asmc_core::LeakageGain;
    /// assert!(LeakageGain::new(0.025, 500.0, 0.01).is_ok());
    /// assert!(LeakageGain::new(0.025, 500.0, 0.0).is_err());
    /// ```
    pub fn new(eta: T, rho: T, kbar0: T) -> Result<Self, ParamError> {
        Ok(Self {
            eta: validate::positive("eta", eta)?,
            rho: validate::positive("rho", rho)?,
            kbar0: validate::positive("Kbar(0)", kbar0)?,
        })
    }
    /// Adaptation rate `eta`.
    pub fn eta(&self) -> T {
        self.eta
    }
    /// Leakage `rho`.
    pub fn rho(&self) -> T {
        self.rho
    }
    /// Initial gain `Kbar(0)`.
    pub fn kbar0(&self) -> T {
        self.kbar0
    }
}

/// The serialised form of a [`LeakageGain`], its constructor's arguments: deserialising goes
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
pub struct LeakageGainSpec<T: Real> {
    /// Adaptation rate `eta > 0`.
    pub eta: T,
    /// Leakage `rho > 0`.
    pub rho: T,
    /// Initial gain `Kbar(0) > 0`.
    pub kbar0: T,
}

impl<T: Real> TryFrom<LeakageGainSpec<T>> for LeakageGain<T> {
    type Error = ParamError;
    fn try_from(s: LeakageGainSpec<T>) -> Result<Self, ParamError> {
        LeakageGain::new(s.eta, s.rho, s.kbar0)
    }
}

impl<T: Real> From<LeakageGain<T>> for LeakageGainSpec<T> {
    fn from(v: LeakageGain<T>) -> Self {
        Self {
            eta: v.eta,
            rho: v.rho,
            kbar0: v.kbar0,
        }
    }
}

impl<T: Real, const N: usize> GainLaw<T, N> for LeakageGain<T> {
    const USES_REGRESSOR_NORM: bool = false;
    const HAS_TRANSITIONS: bool = false;
    type State = T;
    type Error = ControlError;
    fn initial_state(&self) -> T {
        self.kbar0
    }
    #[inline]
    fn gain(&self, ctx: &GainContext<T, N>, kbar: &T) -> Result<Gain<T, N>, ControlError> {
        Ok(Gain::Scalar(*kbar * ctx.h * ctx.f_norm))
    }
    #[inline(always)]
    fn state_derivative(&self, ctx: &GainContext<T, N>, kbar: &T) -> T {
        self.eta * ctx.h * norm(&ctx.sigma) * ctx.f_norm - self.rho * self.eta * *kbar
    }
    /// `Kbar >= 0`: law (9) keeps it positive from `Kbar(0) > 0` (11).
    fn check_state(&self, t: T, kbar: &T) -> Result<(), ControlError> {
        super::non_negative_state(t, "adaptive gain Kbar", *kbar)
    }
    /// One Euler step gives `Kbar+ = (1 - rho eta dt) Kbar + eta dt h ||sigma|| ||f||`, which
    /// keeps `Kbar > 0` (as (11) does in continuous time) only if `rho eta dt < 1`.
    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        let r = self.rho * self.eta * dt;
        if r < T::one() {
            Ok(())
        } else {
            Err(ParamError::new(
                "fs",
                crate::real::to_f64(T::one() / dt),
                format_args!(
                    "> rho * eta = {} so that a forward-Euler step keeps Kbar > 0 (rho eta / fs < 1)",
                    crate::real::to_f64(self.rho * self.eta)
                ),
            ))
        }
    }
}
