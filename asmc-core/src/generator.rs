//! The time-base generator (20), (22) of law (21), after \[35\]:
//!
//! ```text
//! kappa' = -p(t) kappa,   kappa(t0) = sigma(t0),
//! p(t)   = theta_dot(t) / (1 - theta(t) + iota)           (reading 1 of `docs/readings.md`)
//! theta(t) = 10 s^6 - 24 s^5 + 15 s^4,  s = (t - t0)/Tc,   theta = 1 for t - t0 > Tc   (22)
//! ```
//!
//! With the `theta_dot` form the solution is, exactly,
//! `kappa(t) = kappa(t0) (1 - theta(t) + iota)/(1 + iota)`, so `kappa(t0 + Tc) = iota/(1+iota)
//! kappa(t0)` (Lemma 2) and `p = 0` after `Tc` (property (iii)). The form printed in (20),
//! `p = theta/(1 - theta + iota)`, is kept as [`PForm::Printed`] to show the difference: with it
//! `p -> 1/iota` after `Tc` and `kappa` decays to zero instead of settling.
//!
//! The generator's state is `kappa` (continuous, integrated with the controller) and the start
//! time `t0` (discrete, carried by integrators unchanged), so that
//! [`Reference::restart`] restarts the generator at any time (Remark 8).

use crate::error::ParamError;
use crate::real::{c, is_finite, to_f64, Real};
use crate::reference::Reference;
use crate::state::StateSpace;
use crate::validate;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Which rate `p(t)` the generator uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum PForm {
    /// `p = theta_dot/(1 - theta + iota)`: the form for which Lemma 2 holds (reading 1 of `docs/readings.md`).
    #[default]
    ThetaDot,
    /// `p = theta/(1 - theta + iota)` as printed in (20); `p -> 1/iota` after `Tc`.
    Printed,
}

/// The generator's state: `kappa` and the (discrete) start time of the current run of the
/// generator.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct GeneratorState<T: Real, const N: usize> {
    /// `kappa(t)` (continuous).
    pub kappa: SVector<T, N>,
    /// The time `t0` at which the generator was (re)started (discrete: integrators carry it).
    pub t_start: T,
}

impl<T: Real, const N: usize> StateSpace<T> for GeneratorState<T, N> {
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        Self {
            kappa: self.kappa + d.kappa * h,
            t_start: self.t_start,
        }
    }
    #[inline]
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        self.kappa
            .accumulate_error(&err.kappa, &other.kappa, atol, rtol, acc);
    }
    #[inline]
    fn is_finite(&self) -> bool {
        self.kappa.iter().all(|v| is_finite(*v)) && is_finite(self.t_start)
    }
}

/// The time-base generator (20) with the profile (22): a [`Reference`] for law (21) and \[13\].
///
/// ```
/// use asmc_core::{PForm, Reference, TimeBaseGenerator};
/// use nalgebra::Vector2;
/// let g = TimeBaseGenerator::new(10.0, 0.1, PForm::ThetaDot).unwrap();
/// let s0 = g.initial_state(0.0, &Vector2::new(1.0, -2.0));
/// assert_eq!(g.p(12.0), 0.0);
/// let k = g.closed_form(&s0.kappa, 10.0);
/// assert!((k - Vector2::new(1.0, -2.0) * (0.1 / 1.1)).norm() < 1e-15);
/// assert!(TimeBaseGenerator::new(10.0, 0.0, PForm::ThetaDot).is_err());
/// ```
///
/// Serialised as its [`TimeBaseGeneratorSpec`]: deserialising goes through the constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        try_from = "TimeBaseGeneratorSpec<T>",
        into = "TimeBaseGeneratorSpec<T>"
    )
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct TimeBaseGenerator<T: Real> {
    tc: T,
    iota: T,
    form: PForm,
}

impl<T: Real> TimeBaseGenerator<T> {
    /// Validates the prescribed time `Tc > 0` and the offset `iota > 0` (both finite).
    pub fn new(tc: T, iota: T, form: PForm) -> Result<Self, ParamError> {
        Ok(Self {
            tc: validate::positive("Tc", tc)?,
            iota: validate::positive("iota", iota)?,
            form,
        })
    }
    /// The prescribed time `Tc`.
    pub fn tc(&self) -> T {
        self.tc
    }
    /// The offset `iota`.
    pub fn iota(&self) -> T {
        self.iota
    }
    /// The form of `p`.
    pub fn form(&self) -> PForm {
        self.form
    }

    /// `s = tau/Tc` clamped to `[0, 1]`.
    #[inline]
    fn s(&self, tau: T) -> T {
        let s = tau / self.tc;
        if s <= T::zero() {
            T::zero()
        } else if s >= T::one() {
            T::one()
        } else {
            s
        }
    }

    /// `theta` of (22) at `tau = t - t0` since the start: `0` before the start, `1` after `Tc`.
    #[inline]
    pub fn theta(&self, tau: T) -> T {
        let s = self.s(tau);
        let s2 = s * s;
        s2 * s2 * (c::<T>(15.0) + s * (c::<T>(-24.0) + c::<T>(10.0) * s))
    }

    /// `theta_dot = 60 s^3 (1 - s)^2 / Tc` (zero outside `(0, Tc)`).
    #[inline]
    pub fn theta_dot(&self, tau: T) -> T {
        let s = self.s(tau);
        let one_m = T::one() - s;
        c::<T>(60.0) * s * s * s * one_m * one_m / self.tc
    }

    /// The rate `p` of (20) at `tau = t - t0`, in the configured [`PForm`].
    #[inline]
    pub fn p(&self, tau: T) -> T {
        let den = T::one() - self.theta(tau) + self.iota;
        match self.form {
            PForm::ThetaDot => self.theta_dot(tau) / den,
            PForm::Printed => self.theta(tau) / den,
        }
    }

    /// `(1 - theta(tau) + iota)/(1 + iota)`: the factor by which the `theta_dot` form scales
    /// `kappa(t0)` (Lemma 2). Equal to `iota/(1+iota)` for `tau >= Tc`.
    #[inline]
    pub fn closed_form_factor(&self, tau: T) -> T {
        (T::one() - self.theta(tau) + self.iota) / (T::one() + self.iota)
    }

    /// The exact solution `kappa(t0 + tau) = kappa0 (1 - theta(tau) + iota)/(1 + iota)` of the
    /// generator in its [`PForm::ThetaDot`] form: the test oracle for every integrator. (It is
    /// not the solution of the printed form.)
    #[inline]
    pub fn closed_form<const N: usize>(&self, kappa0: &SVector<T, N>, tau: T) -> SVector<T, N> {
        kappa0 * self.closed_form_factor(tau)
    }

    /// The same at absolute time `t` for a state started at `t_start` from `kappa0`.
    pub fn closed_form_at<const N: usize>(
        &self,
        kappa0: &SVector<T, N>,
        t_start: T,
        t: T,
    ) -> SVector<T, N> {
        self.closed_form(kappa0, t - t_start)
    }
}

/// The serialised form of a [`TimeBaseGenerator`], its constructor's arguments: deserialising goes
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
pub struct TimeBaseGeneratorSpec<T: Real> {
    /// Prescribed time `Tc > 0`.
    pub tc: T,
    /// Offset `iota > 0`.
    pub iota: T,
    /// The form of `p`.
    pub form: PForm,
}

impl<T: Real> TryFrom<TimeBaseGeneratorSpec<T>> for TimeBaseGenerator<T> {
    type Error = ParamError;
    fn try_from(s: TimeBaseGeneratorSpec<T>) -> Result<Self, ParamError> {
        TimeBaseGenerator::new(s.tc, s.iota, s.form)
    }
}

impl<T: Real> From<TimeBaseGenerator<T>> for TimeBaseGeneratorSpec<T> {
    fn from(v: TimeBaseGenerator<T>) -> Self {
        Self {
            tc: v.tc,
            iota: v.iota,
            form: v.form,
        }
    }
}

impl<T: Real, const N: usize> Reference<T, N> for TimeBaseGenerator<T> {
    type State = GeneratorState<T, N>;

    /// `kappa(t0) = sigma(t0)` (after (21)), so `e(t0) = 0`.
    fn initial_state(&self, t0: T, sigma0: &SVector<T, N>) -> Self::State {
        GeneratorState {
            kappa: *sigma0,
            t_start: t0,
        }
    }
    #[inline]
    fn value(&self, _t: T, state: &Self::State) -> SVector<T, N> {
        state.kappa
    }
    /// `kappa_dot = -p(t - t0) kappa`: the feed-forward `-p kappa` of (21).
    #[inline]
    fn rate(&self, t: T, state: &Self::State) -> SVector<T, N> {
        state.kappa * (-self.p(t - state.t_start))
    }
    #[inline]
    fn state_derivative(&self, t: T, state: &Self::State) -> Self::State {
        GeneratorState {
            kappa: self.rate(t, state),
            t_start: T::zero(),
        }
    }
    /// Remark 8's time reset: `kappa(t) = sigma(t)` and a new start time `t`.
    fn restart(&self, t: T, sigma: &SVector<T, N>) -> Self::State {
        self.initial_state(t, sigma)
    }
}

/// `Tc` and `iota` as `f64`, for reports.
impl<T: Real> core::fmt::Display for TimeBaseGenerator<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "time-base generator (Tc = {}, iota = {}, p = {})",
            to_f64(self.tc),
            to_f64(self.iota),
            match self.form {
                PForm::ThetaDot => "theta_dot/(1 - theta + iota)",
                PForm::Printed => "theta/(1 - theta + iota)",
            }
        )
    }
}
