//! Switching functions `s(e)` and how a gain multiplies them: the saturation (10) of law (9),
//! the unit vector `[e]^0` of law (21), the sign of \[12\] and the linear `s(e) = e` of \[1\], \[31\].

use crate::error::ParamError;
use crate::real::Real;
use crate::signals::{norm, sat, sign, unit};
use crate::validate;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A gain as a law computes it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum Gain<T: Real, const N: usize> {
    /// One gain `K` for all channels.
    Scalar(T),
    /// A gain per channel, `K_a` (\[12\]).
    PerChannel(SVector<T, N>),
    /// `K = k ||e||`, a gain that vanishes linearly at `e = 0`. With the unit-vector switching
    /// `K [e]^0 = k e` is then formed without dividing by `||e||` (reading 8 of `docs/readings.md`, law (21)).
    NormProportional(T),
}

impl<T: Real, const N: usize> Gain<T, N> {
    /// The gain's size as one number: `K`, `max_a K_a`, or `k ||e||` at the given `e`.
    pub fn magnitude(&self, e: &SVector<T, N>) -> T {
        match *self {
            Gain::Scalar(k) => k,
            Gain::PerChannel(k) => k.max(),
            Gain::NormProportional(k) => k * norm(e),
        }
    }
}

/// A switching function `s(e)` and the product `||e|| s(e)`, each computed safely.
pub trait Switching<T: Real, const N: usize> {
    /// `s(e)`.
    fn switch(&self, e: &SVector<T, N>) -> SVector<T, N>;
    /// `||e|| s(e)`, formed without dividing by `||e||`.
    fn norm_times_switch(&self, e: &SVector<T, N>) -> SVector<T, N>;

    /// `K s(e)` split as `(y, k)` with `K s(e) = k y` ([`Switching::apply`]): for a scalar
    /// gain `K`, `y = s(e)` and `k = K`; for `K = k ||e||`, `y = ||e|| s(e)`; for a gain per
    /// channel, `y = K s(e)` and `k = 1`. `y` depends on `e` alone, so a law linear in the
    /// robust term (the composed controller's `u`) applies its linear maps to `y` while the
    /// gain is still being formed and scales by `k` last. `k y` is [`apply`](Switching::apply)
    /// bit for bit, and `|y|` is bounded as `s(e)` is (no product of the gain with `1/eps`
    /// that could overflow where `K s(e)` does not).
    #[inline(always)]
    fn apply_parts(&self, gain: &Gain<T, N>, e: &SVector<T, N>) -> (SVector<T, N>, T) {
        match gain {
            Gain::Scalar(k) => (self.switch(e), *k),
            Gain::PerChannel(k) => (self.switch(e).component_mul(k), T::one()),
            Gain::NormProportional(k) => (self.norm_times_switch(e), *k),
        }
    }

    /// `K s(e)` for any form of the gain: the robust term of a law, `k y` from
    /// [`Switching::apply_parts`] (`K s(e)`, `k ||e|| s(e)` or `K_a s_a(e)`; the product by
    /// `k = 1` of a gain per channel is exact).
    #[inline(always)]
    fn apply(&self, gain: &Gain<T, N>, e: &SVector<T, N>) -> SVector<T, N> {
        let (y, k) = self.apply_parts(gain, e);
        y * k
    }
}

/// The saturation `sat(e/eps)` of (10).
///
/// Serialised as its [`SaturationSpec`]: deserialising goes through the constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "SaturationSpec<T>", into = "SaturationSpec<T>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct Saturation<T: Real> {
    eps: T,
}

impl<T: Real> Saturation<T> {
    /// Validates the boundary-layer width `eps > 0`.
    ///
    /// ```
    /// assert!(asmc_core::Saturation::new(0.1).is_ok());
    /// assert!(asmc_core::Saturation::new(0.0).is_err());
    /// ```
    pub fn new(eps: T) -> Result<Self, ParamError> {
        Ok(Self {
            eps: validate::positive("eps", eps)?,
        })
    }
    /// The boundary-layer width.
    pub fn eps(&self) -> T {
        self.eps
    }
}

/// The serialised form of a [`Saturation`], its constructor's arguments: deserialising goes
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
pub struct SaturationSpec<T: Real> {
    /// Boundary-layer width `eps > 0`.
    pub eps: T,
}

impl<T: Real> TryFrom<SaturationSpec<T>> for Saturation<T> {
    type Error = ParamError;
    fn try_from(s: SaturationSpec<T>) -> Result<Self, ParamError> {
        Saturation::new(s.eps)
    }
}

impl<T: Real> From<Saturation<T>> for SaturationSpec<T> {
    fn from(v: Saturation<T>) -> Self {
        Self { eps: v.eps }
    }
}

// Always inlined, as are the other parts the control step calls (out of line, `e` and
// `sat(e/eps)` went through memory on the step's longest chain).
impl<T: Real, const N: usize> Switching<T, N> for Saturation<T> {
    #[inline(always)]
    fn switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        sat(e, self.eps)
    }
    #[inline]
    fn norm_times_switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        let n = norm(e);
        if n < self.eps {
            e * (n / self.eps)
        } else {
            *e
        }
    }
}

/// The unit vector `[e]^0 = e/||e||`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct UnitVector;

impl<T: Real, const N: usize> Switching<T, N> for UnitVector {
    #[inline]
    fn switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        unit(e)
    }
    #[inline]
    fn norm_times_switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        *e
    }
}

/// The componentwise sign (\[12\]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Sign;

impl<T: Real, const N: usize> Switching<T, N> for Sign {
    #[inline]
    fn switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        sign(e)
    }
    #[inline]
    fn norm_times_switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        sign(e) * norm(e)
    }
}

/// The linear "switching" `s(e) = e`: `K s(e) = K e` for every [`Gain`] form, so a gain law
/// can drive a linear (proportional) term (the proportional term of \[1\] and \[31\] in
/// [`FunnelPi`](crate::FunnelPi)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Linear;

impl<T: Real, const N: usize> Switching<T, N> for Linear {
    #[inline]
    fn switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        *e
    }
    #[inline]
    fn norm_times_switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        e * norm(e)
    }
}

/// A saturation with one boundary-layer width per channel, componentwise:
/// `s(e)_k = sat(e_k / eps_k) = min(max(e_k / eps_k, -1), 1)`.
///
/// Unlike [`Saturation`] (the vector saturation (10), `e/eps` inside the ball `||e|| < eps` and
/// `e/||e||` outside), each channel saturates on its own at its own width: the boundary layer
/// is the box `|e_k| < eps_k` (PLASMC's `sat(E^{-1} sigma)`, `E = diag(eps)`). With equal widths
/// it is still the componentwise clamp, not [`Saturation`].
///
/// Serialised as its [`PerChannelSaturationSpec`]: deserialising goes through the
/// constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        try_from = "PerChannelSaturationSpec<T, N>",
        into = "PerChannelSaturationSpec<T, N>"
    )
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct PerChannelSaturation<T: Real, const N: usize> {
    eps: SVector<T, N>,
}

impl<T: Real, const N: usize> PerChannelSaturation<T, N> {
    /// Validates every width `eps_k > 0` (the error names the component, `eps[k]`).
    ///
    /// ```
    /// use asmc_core::{PerChannelSaturation, Switching};
    /// use nalgebra::Vector3;
    /// let s = PerChannelSaturation::new(Vector3::new(0.1, 0.2, 1.0))?;
    /// assert_eq!(s.switch(&Vector3::new(0.05, -1.0, 0.5)), Vector3::new(0.5, -1.0, 0.5));
    /// assert_eq!(PerChannelSaturation::new(Vector3::new(0.1, -0.2, 1.0)).unwrap_err().name(), "eps[1]");
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn new(eps: SVector<T, N>) -> Result<Self, ParamError> {
        for k in 0..N {
            validate::positive_as(&validate::component_name("eps", k), eps[k], "> 0")?;
        }
        Ok(Self { eps })
    }
    /// The widths `eps_k`.
    pub fn eps(&self) -> SVector<T, N> {
        self.eps
    }
}

/// The serialised form of a [`PerChannelSaturation`], its constructor's argument.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct PerChannelSaturationSpec<T: Real, const N: usize> {
    /// Boundary-layer widths `eps_k > 0`.
    pub eps: SVector<T, N>,
}

impl<T: Real, const N: usize> TryFrom<PerChannelSaturationSpec<T, N>>
    for PerChannelSaturation<T, N>
{
    type Error = ParamError;
    fn try_from(s: PerChannelSaturationSpec<T, N>) -> Result<Self, ParamError> {
        PerChannelSaturation::new(s.eps)
    }
}

impl<T: Real, const N: usize> From<PerChannelSaturation<T, N>> for PerChannelSaturationSpec<T, N> {
    fn from(v: PerChannelSaturation<T, N>) -> Self {
        Self { eps: v.eps }
    }
}

impl<T: Real, const N: usize> Switching<T, N> for PerChannelSaturation<T, N> {
    #[inline]
    fn switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|k, _| {
            let y = e[k] / self.eps[k];
            if y > T::one() {
                T::one()
            } else if y < -T::one() {
                -T::one()
            } else {
                y
            }
        })
    }
    /// `||e|| s(e)`: the switch is bounded by one componentwise, so the product is formed
    /// directly (no division by `||e||`).
    #[inline]
    fn norm_times_switch(&self, e: &SVector<T, N>) -> SVector<T, N> {
        self.switch(e) * norm(e)
    }
}
