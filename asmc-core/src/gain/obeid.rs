//! The per-channel barrier-function adaptive gain of Obeid et al. \[12\] and its state.

use super::{GainContext, GainLaw};
use crate::error::{ControlError, ParamError};
use crate::real::{c, is_finite, to_f64, Real};
use crate::state::StateSpace;
use crate::switching::Gain;
use crate::validate;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The state of [`ObeidGain`]: the reaching-phase gains `gamma_a` (continuous) and, per
/// channel, whether the one-shot switch to the barrier phase has been made (discrete: carried
/// unchanged by integrators, set only by [`GainLaw::update`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObeidState<T: Real, const N: usize> {
    /// `gamma_a`, adapted while channel `a` is in its reaching phase and frozen afterwards.
    pub gamma: SVector<T, N>,
    /// Whether channel `a` is in its barrier phase.
    pub switched: [bool; N],
}

impl<T: Real, const N: usize> ObeidState<T, N> {
    /// How many channels are in their barrier phase.
    pub fn switched_count(&self) -> usize {
        self.switched.iter().filter(|s| **s).count()
    }
}

impl<T: Real, const N: usize> StateSpace<T> for ObeidState<T, N> {
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        Self {
            gamma: self.gamma + d.gamma * h,
            switched: self.switched,
        }
    }
    #[inline]
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        self.gamma
            .accumulate_error(&err.gamma, &other.gamma, atol, rtol, acc);
    }
    #[inline]
    fn is_finite(&self) -> bool {
        self.gamma.iter().all(|v| is_finite(*v))
    }
}

/// The barrier-function adaptive gain of Obeid, Fridman, Laghrouche, Harmouche \[12\], per
/// channel `a` with `s_a` the channel's sliding variable (Sec. V.C, reading 9 of `docs/readings.md`):
///
/// ```text
/// reaching phase:  K_a = gamma_a,   gamma_a' = gbar |s_a|,   gamma_a(0) = gamma0_a
/// barrier phase:   K_a = eps_a F_a / (eps_a - |s_a|)
/// ```
///
/// The switch is made once per channel, at the first evaluation with `|s_a| <= eps_a/2`, and
/// kept. In the barrier phase `|s_a| >= eps_a` is [`ControlError::BarrierExceeded`] with the
/// channel's index.
///
/// Serialised as its [`ObeidGainSpec`]: deserialising goes through the constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "ObeidGainSpec<T, N>", into = "ObeidGainSpec<T, N>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct ObeidGain<T: Real, const N: usize> {
    gbar: T,
    gamma0: SVector<T, N>,
    eps: SVector<T, N>,
    f: SVector<T, N>,
}

impl<T: Real, const N: usize> ObeidGain<T, N> {
    /// Validates `gbar >= 0`, `gamma0_a >= 0`, `eps_a > 0`, `F_a > 0`.
    pub fn new(
        gbar: T,
        gamma0: SVector<T, N>,
        eps: SVector<T, N>,
        f: SVector<T, N>,
    ) -> Result<Self, ParamError> {
        Ok(Self {
            gbar: validate::non_negative("gbar", gbar)?,
            gamma0: validate::per_channel("gamma(0)", &gamma0, |n, x| {
                validate::non_negative_as(n, x, ">= 0")
            })?,
            eps: validate::per_channel("eps", &eps, |n, x| validate::positive_as(n, x, "> 0"))?,
            f: validate::per_channel("F", &f, |n, x| validate::positive_as(n, x, "> 0"))?,
        })
    }
    /// The adaptation rate `gbar`.
    pub fn gbar(&self) -> T {
        self.gbar
    }
    /// The initial reaching-phase gains `gamma_a(0)`.
    pub fn gamma0(&self) -> SVector<T, N> {
        self.gamma0
    }
    /// The barriers `eps_a`.
    pub fn eps(&self) -> SVector<T, N> {
        self.eps
    }
    /// The barrier-phase scales `F_a`.
    pub fn f(&self) -> SVector<T, N> {
        self.f
    }
}

/// The serialised form of a [`ObeidGain`], its constructor's arguments: deserialising goes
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
pub struct ObeidGainSpec<T: Real, const N: usize> {
    /// Reaching-phase adaptation rate `gbar >= 0`.
    pub gbar: T,
    /// Initial reaching-phase gains `gamma_a(0) >= 0`.
    pub gamma0: SVector<T, N>,
    /// Barriers `eps_a > 0`.
    pub eps: SVector<T, N>,
    /// Barrier-phase scales `F_a > 0`.
    pub f: SVector<T, N>,
}

impl<T: Real, const N: usize> TryFrom<ObeidGainSpec<T, N>> for ObeidGain<T, N> {
    type Error = ParamError;
    fn try_from(s: ObeidGainSpec<T, N>) -> Result<Self, ParamError> {
        ObeidGain::new(s.gbar, s.gamma0, s.eps, s.f)
    }
}

impl<T: Real, const N: usize> From<ObeidGain<T, N>> for ObeidGainSpec<T, N> {
    fn from(v: ObeidGain<T, N>) -> Self {
        Self {
            gbar: v.gbar,
            gamma0: v.gamma0,
            eps: v.eps,
            f: v.f,
        }
    }
}

impl<T: Real, const N: usize> GainLaw<T, N> for ObeidGain<T, N> {
    const USES_REGRESSOR_NORM: bool = false;
    type State = ObeidState<T, N>;
    type Error = ControlError;
    fn initial_state(&self) -> Self::State {
        ObeidState {
            gamma: self.gamma0,
            switched: [false; N],
        }
    }
    /// The one-shot switch: channel `a` enters its barrier phase when `|s_a| <= eps_a/2` first.
    #[inline]
    fn update(&self, ctx: &GainContext<T, N>, state: &Self::State) -> Self::State {
        let half = c::<T>(0.5);
        let mut st = *state;
        for a in 0..N {
            if !st.switched[a] && ctx.e[a].abs() <= half * self.eps[a] {
                st.switched[a] = true;
            }
        }
        st
    }
    #[inline]
    fn gain(
        &self,
        ctx: &GainContext<T, N>,
        state: &Self::State,
    ) -> Result<Gain<T, N>, ControlError> {
        let mut k = SVector::<T, N>::zeros();
        for a in 0..N {
            if state.switched[a] {
                let s = ctx.e[a].abs();
                if !is_finite(s) {
                    return Err(ControlError::NonFinite {
                        t: to_f64(ctx.t),
                        what: "sliding variable s",
                    });
                }
                if s >= self.eps[a] {
                    return Err(ControlError::BarrierExceeded {
                        t: to_f64(ctx.t),
                        channel: a,
                        norm_e: to_f64(s),
                        limit: to_f64(self.eps[a]),
                    });
                }
                k[a] = self.eps[a] * self.f[a] / (self.eps[a] - s);
            } else {
                k[a] = state.gamma[a];
            }
        }
        Ok(Gain::PerChannel(k))
    }
    /// `gamma_a >= 0` on every channel, as the law keeps it from `gamma_a(0) >= 0`.
    fn check_state(&self, t: T, state: &Self::State) -> Result<(), ControlError> {
        for a in 0..N {
            super::non_negative_state(t, "adaptive gain gamma_a", state.gamma[a])?;
        }
        Ok(())
    }
    #[inline]
    fn state_derivative(&self, ctx: &GainContext<T, N>, state: &Self::State) -> Self::State {
        ObeidState {
            gamma: SVector::from_fn(|a, _| {
                if state.switched[a] {
                    T::zero()
                } else {
                    self.gbar * ctx.e[a].abs()
                }
            }),
            switched: state.switched,
        }
    }
}
