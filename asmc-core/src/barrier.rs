//! Barrier-function gains: law (21)'s [`BarrierGain`], the per-channel gain of Obeid et al. \[12\]
//! ([`ObeidGain`], [`obeid_law`]) and the reconstruction of the PTPB design \[13\] ([`ptpb_law`]).
//!
//! A barrier gain is finite only strictly inside its barrier. Evaluated on or beyond it (which
//! only a sampled loop, or an integrator's trial stage, can see: paper note 8) it returns
//! [`ControlError::BarrierExceeded`], never a negative or clamped gain; the controller's
//! [`BarrierPolicy`] decides what happens then (stop, or restart the reference, Remark 8).

use crate::controller::{BarrierPolicy, Controller, ControllerParams, InputScaling};
use crate::error::{ControlError, ParamError};
use crate::gain::{GainContext, GainLaw};
use crate::generator::{PForm, TimeBaseGenerator};
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::{c, is_finite, to_f64, Real};
use crate::reference::ZeroReference;
use crate::signals::norm;
use crate::state::StateSpace;
use crate::surface::PlainSurface;
use crate::switching::{Gain, Sign, UnitVector};
use crate::validate;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// The barrier gain of law (21): with `e = sigma - kappa`,
///
/// `K = varrho ||e|| / (eps_t - ||e||)`, robust term `K h ||f|| [e]^0`,
///
/// returned as [`Gain::NormProportional`]`(varrho h ||f|| / (eps_t - ||e||))`, so that with the
/// [`UnitVector`] switching the product `K h ||f|| [e]^0 = varrho h ||f|| e / (eps_t - ||e||)`
/// is formed without dividing by `||e||` (paper note 8): continuous, and zero at `e = 0`.
///
/// Without the state-dependent factor ([`BarrierGain::without_state_dependence`]) the product
/// is `varrho e / (eps_t - ||e||)`: the gain of the PTPB design \[13\] as reconstructed here.
///
/// ```
/// use asmc_core::{BarrierGain, GainContext, GainLaw, Gain};
/// use nalgebra::Vector2;
/// let g = BarrierGain::new(0.015, 1.0).unwrap();
/// let ctx = GainContext { t: 0.0, sigma: Vector2::zeros(), e: Vector2::new(0.3, 0.4), h: 1.0, f_norm: 2.0 };
/// let k = GainLaw::<f64, 2>::gain(&g, &ctx, &()).unwrap();
/// assert_eq!(k, Gain::NormProportional(0.015 * 2.0 / 0.5));
/// let far = GainContext { e: Vector2::new(0.6, 0.8), ..ctx };
/// assert!(GainLaw::<f64, 2>::gain(&g, &far, &()).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

impl<T: Real, const N: usize> GainLaw<T, N> for BarrierGain<T> {
    type State = ();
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
/// channel `a` with `s_a` the channel's sliding variable (Sec. V.C, paper note 9):
///
/// ```text
/// reaching phase:  K_a = gamma_a,   gamma_a' = gbar |s_a|,   gamma_a(0) = gamma0_a
/// barrier phase:   K_a = eps_a F_a / (eps_a - |s_a|)
/// ```
///
/// The switch is made once per channel, at the first evaluation with `|s_a| <= eps_a/2`, and
/// kept. In the barrier phase `|s_a| >= eps_a` is [`ControlError::BarrierExceeded`] with the
/// channel's index.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObeidGain<T: Real, const N: usize> {
    gbar: T,
    gamma0: SVector<T, N>,
    eps: SVector<T, N>,
    f: SVector<T, N>,
}

fn per_channel<T: Real, const N: usize>(
    name: &str,
    v: &SVector<T, N>,
    positive: bool,
) -> Result<SVector<T, N>, ParamError> {
    for i in 0..N {
        let x = v[i];
        let ok = is_finite(x)
            && if positive {
                x > T::zero()
            } else {
                x >= T::zero()
            };
        if !ok {
            return Err(ParamError::new(
                format!("{name}[{i}]"),
                to_f64(x),
                if positive { "> 0" } else { ">= 0" },
            ));
        }
    }
    Ok(*v)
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
            gamma0: per_channel("gamma(0)", &gamma0, false)?,
            eps: per_channel("eps", &eps, true)?,
            f: per_channel("F", &f, true)?,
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

impl<T: Real, const N: usize> GainLaw<T, N> for ObeidGain<T, N> {
    type State = ObeidState<T, N>;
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

/// Gains of \[12\] as the Access paper uses it (Sec. V.C).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObeidParams<T: Real, const N: usize> {
    /// Reaching-phase adaptation rate `gbar >= 0`.
    pub gbar: T,
    /// Initial reaching-phase gains `gamma_a(0) >= 0`.
    pub gamma0: SVector<T, N>,
    /// Barriers `eps_a > 0`.
    pub eps: SVector<T, N>,
    /// Barrier-phase scales `F_a > 0`.
    pub f: SVector<T, N>,
}

impl<T: Real> ObeidParams<T, 2> {
    /// Sec. V.C: `gbar = 12.2`, `gamma(0) = [15, 10]`, `eps = [0.08, 0.03]`, `F = [17, 9]`.
    ///
    /// ```
    /// let p = asmc_core::ObeidParams::<f64, 2>::paper();
    /// assert_eq!(p.eps[1], 0.03);
    /// ```
    pub fn paper() -> Self {
        Self {
            gbar: c(12.2),
            gamma0: SVector::<T, 2>::new(c(15.0), c(10.0)),
            eps: SVector::<T, 2>::new(c(0.08), c(0.03)),
            f: SVector::<T, 2>::new(c(17.0), c(9.0)),
        }
    }
}

/// The composed design \[12\].
pub type ObeidLaw<T, const N: usize, Mo, Ma> =
    Controller<Mo, Ma, PlainSurface, ZeroReference, ObeidGain<T, N>, Sign, ControllerParams<T, N>>;

/// Composes \[12\]: plain surface `s = chi`, no reference, [`ObeidGain`], componentwise sign,
/// `Gamma = 0`, no `beta_lo` normalisation:
///
/// `u = -Phi^{-1} J [K_1 sign(s_1), ..., K_N sign(s_N)]`.
///
/// The paper applies it on the unconstrained image-plane error, i.e. with the identity map
/// (`asmc_constraints::IdentityMap`, `J = I`, `s = x`): `u = -Phi^{-1}[K_u sign(s_u), K_v sign(s_v)]`.
/// The map is a parameter so that the same design can be run over any map.
pub fn obeid_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &ObeidParams<T, N>,
) -> Result<ObeidLaw<T, N, Mo, Ma>, ParamError> {
    Controller::new(
        model,
        map,
        PlainSurface,
        ZeroReference,
        ObeidGain::new(p.gbar, p.gamma0, p.eps, p.f)?,
        Sign,
        ControllerParams::new().with_scaling(InputScaling::Unit),
    )
}

/// Gains of the PTPB design \[13\] as reconstructed here (confidence low: the source was not
/// found; see `references/comparison-controllers.md`).
///
/// The mapping of Sec. V.C's parameter names onto law (21)'s structure is a **guess**:
/// `Tc = 1` is the generator's prescribed time, `eps = 0.18` the barrier, `alpha = 0.06` the
/// barrier gain (law (21)'s `varrho`), `kappa = 0.1` the generator's offset `iota`, and
/// `Theta = 1` a dimensionless scale of the robust gain, `K = Theta alpha ||e||/(eps - ||e||)`
/// (idle at the paper's value).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PtpbParams<T: Real> {
    /// Prescribed time `Tc > 0`.
    pub tc: T,
    /// Barrier `eps > 0`.
    pub eps: T,
    /// Barrier gain `alpha > 0`.
    pub alpha: T,
    /// Generator offset `iota > 0` (the paper's "kappa = 0.1").
    pub iota: T,
    /// Scale `Theta > 0` of the robust gain.
    pub theta: T,
    /// Form of the generator's rate.
    pub p_form: PForm,
    /// What the controller does at the barrier.
    pub policy: BarrierPolicy,
}

impl<T: Real> PtpbParams<T> {
    /// Sec. V.C: `Tc = 1`, `eps = 0.18`, `alpha = 0.06`, `iota = kappa = 0.1`, `Theta = 1`;
    /// `theta_dot` form, and [`BarrierPolicy::RestartReference`] because Remark 8 credits \[13\]
    /// with the time-resetting scheme.
    pub fn paper() -> Self {
        Self {
            tc: T::one(),
            eps: c(0.18),
            alpha: c(0.06),
            iota: c(0.1),
            theta: T::one(),
            p_form: PForm::ThetaDot,
            policy: BarrierPolicy::RestartReference,
        }
    }
    /// The same with another barrier policy.
    pub fn with_policy(mut self, policy: BarrierPolicy) -> Self {
        self.policy = policy;
        self
    }
}

/// The composed reconstruction of \[13\].
pub type PtpbLaw<T, const N: usize, Mo, Ma> = Controller<
    Mo,
    Ma,
    PlainSurface,
    TimeBaseGenerator<T>,
    BarrierGain<T>,
    UnitVector,
    ControllerParams<T, N>,
>;

/// Composes the PTPB reconstruction of \[13\]: `sigma = chi` (plain surface), the time-base
/// generator (20), [`BarrierGain::without_state_dependence`], unit vector, `Gamma = 0`,
/// `beta_lo` normalisation:
///
/// `u = beta_lo^{-1} Phi^{-1} J (-p kappa - K e/||e||)`, `K = Theta alpha ||e||/(eps - ||e||)`.
///
/// \[13\] has no constraint map: use the identity map (`asmc_constraints::IdentityMap`, `J = I`,
/// `sigma = x`) for the design as reconstructed. Validates `Tc, eps, alpha, iota, Theta > 0`.
pub fn ptpb_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &PtpbParams<T>,
) -> Result<PtpbLaw<T, N, Mo, Ma>, ParamError> {
    let eps = validate::positive("eps", p.eps)?;
    let alpha = validate::positive("alpha", p.alpha)?;
    let theta = validate::positive("Theta", p.theta)?;
    validate::positive("beta_lo", model.beta_lo())?;
    Controller::new(
        model,
        map,
        PlainSurface,
        TimeBaseGenerator::new(p.tc, p.iota, p.p_form)?,
        BarrierGain::without_state_dependence(theta * alpha, eps)?,
        UnitVector,
        ControllerParams::new().with_barrier(p.policy),
    )
}
