//! The barrier gain of law (21) (and, without its state-dependent factor, of \[13\]).

use super::{GainContext, GainLaw};
use crate::error::{ControlError, ParamError};
use crate::real::{is_finite, to_f64, Real};
use crate::signals::norm;
use crate::switching::Gain;
use crate::validate;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The barrier gain of law (21): with `e = sigma - kappa`,
///
/// `K = varrho ||e|| / (eps_t - ||e||)`, robust term `K h ||f|| [e]^0`,
///
/// returned as [`Gain::NormProportional`]`(varrho h ||f|| / (eps_t - ||e||))`, so that with the
/// [`UnitVector`](crate::UnitVector) switching the product `K h ||f|| [e]^0 = varrho h ||f|| e / (eps_t - ||e||)`
/// is formed without dividing by `||e||` (reading 8 of `docs/readings.md`): continuous, and zero at `e = 0`.
///
/// Without the state-dependent factor ([`BarrierGain::without_state_dependence`]) the product
/// is `varrho e / (eps_t - ||e||)`: the gain of the PTPB design \[13\] as reconstructed here.
///
/// ```
/// use asmc_core::{BarrierGain, GainContext, GainLaw, Gain};
/// use nalgebra::Vector2;
/// let g = BarrierGain::new(0.015, 1.0).unwrap();
/// let ctx = GainContext::new(0.0, Vector2::zeros())
///     .with_e(Vector2::new(0.3, 0.4))
///     .with_f_norm(2.0);
/// let k = GainLaw::<f64, 2>::gain(&g, &ctx, &()).unwrap();
/// assert_eq!(k, Gain::NormProportional(0.015 * 2.0 / 0.5));
/// let far = ctx.with_e(Vector2::new(0.6, 0.8));
/// assert!(GainLaw::<f64, 2>::gain(&g, &far, &()).is_err());
/// ```
///
/// Serialised as its [`BarrierGainSpec`]: deserialising goes through the constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "BarrierGainSpec<T>", into = "BarrierGainSpec<T>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct BarrierGain<T: Real> {
    varrho: T,
    eps_t: T,
    state_dependent: bool,
}

impl<T: Real> BarrierGain<T> {
    /// Law (21)'s gain, scaled by `h ||f||`. Validates `varrho > 0`, `eps_t > 0`.
    pub fn new(varrho: T, eps_t: T) -> Result<Self, ParamError> {
        Ok(Self {
            varrho: validate::positive("varrho", varrho)?,
            eps_t: validate::positive("eps_t", eps_t)?,
            state_dependent: true,
        })
    }
    /// The same barrier without the `h ||f||` factor (for \[13\]).
    pub fn without_state_dependence(varrho: T, eps_t: T) -> Result<Self, ParamError> {
        Ok(Self {
            state_dependent: false,
            ..Self::new(varrho, eps_t)?
        })
    }
    /// `varrho`.
    pub fn varrho(&self) -> T {
        self.varrho
    }
    /// The barrier `eps_t`.
    pub fn eps_t(&self) -> T {
        self.eps_t
    }
    /// Whether the gain is scaled by `h ||f||` (law (21)) or not (\[13\]).
    pub fn is_state_dependent(&self) -> bool {
        self.state_dependent
    }

    /// The coefficient `k` of `K h ||f|| [e]^0 = k e`: `varrho h ||f|| / (eps_t - ||e||)` for
    /// `||e|| < eps_t`, else [`ControlError::BarrierExceeded`].
    #[inline]
    pub fn coefficient(&self, t: T, e_norm: T, h: T, f_norm: T) -> Result<T, ControlError> {
        if !is_finite(e_norm) {
            return Err(ControlError::NonFinite {
                t: to_f64(t),
                what: "barrier error e",
            });
        }
        // On the barrier the gain is infinite, beyond it negative: both are refused (`e_norm` is
        // finite here, so `>=` is the exact complement of `<`).
        if e_norm >= self.eps_t {
            return Err(ControlError::BarrierExceeded {
                t: to_f64(t),
                channel: 0,
                norm_e: to_f64(e_norm),
                limit: to_f64(self.eps_t),
            });
        }
        let scale = if self.state_dependent {
            h * f_norm
        } else {
            T::one()
        };
        Ok(self.varrho * scale / (self.eps_t - e_norm))
    }
}

/// The serialised form of a [`BarrierGain`], its constructor's arguments: deserialising goes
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
pub struct BarrierGainSpec<T: Real> {
    /// `varrho > 0`.
    pub varrho: T,
    /// The barrier `eps_t > 0`.
    pub eps_t: T,
    /// Whether the gain is scaled by `h ||f||` (law (21)) or not (\[13\]).
    pub state_dependent: bool,
}

impl<T: Real> TryFrom<BarrierGainSpec<T>> for BarrierGain<T> {
    type Error = ParamError;
    fn try_from(s: BarrierGainSpec<T>) -> Result<Self, ParamError> {
        if s.state_dependent {
            BarrierGain::new(s.varrho, s.eps_t)
        } else {
            BarrierGain::without_state_dependence(s.varrho, s.eps_t)
        }
    }
}

impl<T: Real> From<BarrierGain<T>> for BarrierGainSpec<T> {
    fn from(v: BarrierGain<T>) -> Self {
        Self {
            varrho: v.varrho,
            eps_t: v.eps_t,
            state_dependent: v.state_dependent,
        }
    }
}

impl<T: Real, const N: usize> GainLaw<T, N> for BarrierGain<T> {
    const USES_REGRESSOR_NORM: bool = false;
    const HAS_TRANSITIONS: bool = false;
    type State = ();
    type Error = ControlError;
    fn initial_state(&self) {}
    #[inline]
    fn gain(&self, ctx: &GainContext<T, N>, _state: &()) -> Result<Gain<T, N>, ControlError> {
        // Checked per component: a norm built on `amax` can hide a NaN next to a zero.
        if !ctx.e.iter().all(|v| is_finite(*v)) {
            return Err(ControlError::NonFinite {
                t: to_f64(ctx.t),
                what: "barrier error e",
            });
        }
        self.coefficient(ctx.t, norm(&ctx.e), ctx.h, ctx.f_norm)
            .map(Gain::NormProportional)
    }
    #[inline]
    fn state_derivative(&self, _ctx: &GainContext<T, N>, _state: &()) {}
}
