//! The comparison designs of Table 1 that rely on performance constraints, as
//! **reconstructions**: the PPC of \[1\] and the adaptive PI of \[31\] (Sec. V.C of the paper;
//! `references/comparison-controllers.md`, sections \[1\] and \[31\]). Neither source's equations
//! could be read; the laws below follow the references file's reconstructions, keep the
//! paper's parameter names so Table 1's gains apply, and state every reading that is a guess.
//!
//! Both are one structure, [`FunnelPi`], over a (time-varying) constraint map whose
//! unconstrained coordinate is the transformed error `eps` (the prescribed-performance funnel
//! `FunnelMap` of `asmc-constraints`; any [`ConstraintMap`] with `origin = 0` fits):
//!
//! ```text
//! eps = Psi^{-1}(x, t),   K = gain law (constant for [1], adaptive for [31])
//! u = -Phi(x)^{-1} ( G (K eps) + K_I int_0^t eps dt ),   G = Q = d eps/dx ([1]) or I ([31])
//! ```
//!
//! ## Why not the composed [`Controller`](crate::Controller)
//!
//! The composition forms `v = kappa_dot - Gamma e - K s(e) - drift(chi)` and always cancels
//! the surface's drift, and maps `v` by `J` or `J^{-1}` as a whole. A PI on `eps` with the
//! integral *outside* the gradient (`K1 Q eps + K2 int eps`) is not of that form: with the PI
//! surface (7) the composition adds an `Omega eps` term the designs do not have, and matching
//! `K1 eps + K2 int eps` through `Gamma + Omega = K1`, `Gamma Omega = K2` needs `K1^2 >= 4 K2`
//! per channel (the paper's first channel sits exactly on that boundary, `0.1^2 = 4 * 0.0025`)
//! and would hide the parameter mapping. \[31\]'s `eps` also enters `u` without any input map,
//! which the composition cannot express. So [`FunnelPi`] implements [`FeedbackController`]
//! directly, reusing the framework's parts: the map ([`ConstraintMap`]), the gain laws
//! ([`GainLaw`]: [`ConstantGain`], [`AdaptivePiGain`]), the gain forms ([`Gain`]) with the
//! [`Linear`] switching, and the state ([`ControllerState`], the integral in its `surface`
//! slot).

use crate::controller::{ControllerState, Evaluation, FeedbackController, Signals};
use crate::error::{ControlError, ParamError};
use crate::gain::{GainContext, GainLaw};
use crate::map::ConstraintMap;
use crate::model::{check_finite, invert_regressor, Model};
use crate::real::{c, to_f64, Real};
use crate::signals::{max_one, norm};
use crate::switching::{Gain, Switching};
use crate::validate;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// A non-adaptive gain `K = diag(k)` (per channel), e.g. \[1\]'s `K1`. Usable in any
/// composition that takes a [`GainLaw`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConstantGain<T: Real, const N: usize> {
    k: SVector<T, N>,
}

impl<T: Real, const N: usize> ConstantGain<T, N> {
    /// Validates `k > 0` componentwise (reported as `K[i]`).
    ///
    /// ```
    /// use asmc_core::comparison::ConstantGain;
    /// use nalgebra::Vector2;
    /// assert!(ConstantGain::new(Vector2::new(0.1, 0.16)).is_ok());
    /// assert!(ConstantGain::new(Vector2::new(0.1, 0.0)).is_err());
    /// ```
    pub fn new(k: SVector<T, N>) -> Result<Self, ParamError> {
        Self::named("K", k)
    }
    fn named(name: &str, k: SVector<T, N>) -> Result<Self, ParamError> {
        Ok(Self {
            k: validate::positive_diag(name, &k)?,
        })
    }
    /// The diagonal `k`.
    pub fn k(&self) -> SVector<T, N> {
        self.k
    }
}

impl<T: Real, const N: usize> GainLaw<T, N> for ConstantGain<T, N> {
    type State = ();
    fn initial_state(&self) {}
    #[inline]
    fn gain(&self, _ctx: &GainContext<T, N>, _s: &()) -> Result<Gain<T, N>, ControlError> {
        Ok(Gain::PerChannel(self.k))
    }
    #[inline]
    fn state_derivative(&self, _ctx: &GainContext<T, N>, _s: &()) {}
}

/// The adaptive proportional gain of \[31\] (reconstruction): `K = Kp_bar + Khat`,
/// `Khat' = gamma ||sigma||^2 - sigma_l Khat`, `Khat(0) = khat0 >= 0`, where `sigma` is the
/// error the law acts on (`eps` in [`FunnelPi`]) and `sigma_l` the leakage (the paper's
/// `sigma = 0.1`, renamed here to avoid the clash with the sliding variable).
///
/// With `khat0 >= 0`, `Khat` stays non-negative in continuous time (and under forward Euler
/// for `sigma_l dt < 1`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    /// use asmc_core::comparison::AdaptivePiGain;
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

impl<T: Real, const N: usize> GainLaw<T, N> for AdaptivePiGain<T> {
    type State = T;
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
}

/// The linear "switching" `s(e) = e`: `K s(e) = K e` for every [`Gain`] form, so a gain law
/// can drive a linear (proportional) term.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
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

/// How the proportional term reaches `x` coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum ProportionalForm {
    /// `Q (K eps)`, `Q = d eps/dx = J^{-1}`: the gradient form of PPC (\[1\]'s `K1 Q eps`),
    /// which pushes harder near the walls.
    #[default]
    Gradient,
    /// `K eps` as it is (\[31\]'s reconstruction): the barrier comes from `eps -> inf` alone.
    Plain,
}

/// A PI law on the transformed error of a funnel (module docs):
///
/// ```text
/// u = -Phi(x)^{-1} ( G (K eps) + K_I int_0^t eps dt ),  G = Q (Gradient) or I (Plain)
/// ```
///
/// No `beta_lo` normalisation (`InputScaling::Unit`): neither design uses one. The funnel's
/// own motion `partial x/partial t` is not fed forward (neither design does; it acts as part of
/// the perturbation).
///
/// The [`Signals`] it reports: `zeta = eps`, `chi = sigma = e = eps - origin` (`= eps` for a
/// funnel), `kappa = 0`, `gain = K`, `h = max(alpha0, 1)`, `f_norm = ||g||` (the map's
/// uncertainty gain; there is no drift), `v` = the command in `x`-rate coordinates before
/// `Phi^{-1}`, that is `-(G (K eps) + K_I int eps)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FunnelPi<T: Real, const N: usize, Mo, Ma, G> {
    /// What the controller knows of the plant (only `Phi` and `alpha0` are used).
    pub model: Mo,
    /// The funnel.
    pub map: Ma,
    /// The proportional gain law.
    pub gain: G,
    ki: SVector<T, N>,
    form: ProportionalForm,
    rcond_min: T,
}

impl<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>, G: GainLaw<T, N>>
    FunnelPi<T, N, Mo, Ma, G>
{
    /// Assembles the law; `K_I >= 0` componentwise (reported as `K_I[i]`; zero: no integral
    /// action). `rcond_min = sqrt(machine epsilon)` as for [`Controller`](crate::Controller).
    pub fn new(
        model: Mo,
        map: Ma,
        gain: G,
        ki: SVector<T, N>,
        form: ProportionalForm,
    ) -> Result<Self, ParamError> {
        Self::with_names(model, map, gain, ki, form, "K_I")
    }

    fn with_names(
        model: Mo,
        map: Ma,
        gain: G,
        ki: SVector<T, N>,
        form: ProportionalForm,
        ki_name: &str,
    ) -> Result<Self, ParamError> {
        for i in 0..N {
            validate::non_negative(&format!("{ki_name}[{i}]"), ki[i])?;
        }
        Ok(Self {
            model,
            map,
            gain,
            ki,
            form,
            rcond_min: T::default_epsilon().sqrt(),
        })
    }

    /// Sets the smallest accepted reciprocal condition number of `Phi`, in `(0, 1)`.
    pub fn with_rcond_min(mut self, rcond_min: T) -> Result<Self, ParamError> {
        let r = to_f64(rcond_min);
        if !(r > 0.0 && r < 1.0) {
            return Err(ParamError::new("rcond_min", r, "in (0, 1)"));
        }
        self.rcond_min = rcond_min;
        Ok(self)
    }

    /// The integral gain `K_I` (diagonal).
    pub fn ki(&self) -> SVector<T, N> {
        self.ki
    }

    /// The proportional form.
    pub fn form(&self) -> ProportionalForm {
        self.form
    }
}

impl<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>, G: GainLaw<T, N>>
    FeedbackController<T, N> for FunnelPi<T, N, Mo, Ma, G>
{
    /// `surface` = `int_0^t eps dt`, `reference` = nothing, `gain` = the gain law's state.
    type State = ControllerState<SVector<T, N>, (), G::State>;

    fn constraint(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        self.map.bounds(t)
    }

    fn initial_state(&self, t0: T, x0: &SVector<T, N>) -> Result<Self::State, ControlError> {
        check_finite(t0, x0, "measurement x")?;
        // The law is defined only inside the funnel: reject an initial state outside it.
        self.map.to_unconstrained(x0, t0)?;
        Ok(ControllerState {
            surface: SVector::zeros(),
            reference: (),
            gain: self.gain.initial_state(),
        })
    }

    fn evaluate(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError> {
        check_finite(t, x, "measurement x")?;
        let zeta = self.map.to_unconstrained(x, t)?;
        let chi = zeta - self.map.origin(t);
        let g = self.map.uncertainty_gain(&zeta, t);
        let f_norm = norm(&g);
        let h = max_one(self.model.alpha0(x));
        let ctx = GainContext {
            t,
            sigma: chi,
            e: chi,
            h,
            f_norm,
        };
        let mut st = *state;
        st.gain = self.gain.update(&ctx, &st.gain);
        let gain = self.gain.gain(&ctx, &st.gain)?;
        let p = Linear.apply(&gain, &chi);
        let p_x = match self.form {
            ProportionalForm::Gradient => p.component_div(&self.map.jacobian(&zeta, t)),
            ProportionalForm::Plain => p,
        };
        let v = -(p_x + self.ki.component_mul(&st.surface));
        let phi = self.model.regressor(x);
        let u = invert_regressor(t, &phi, self.rcond_min)? * v;
        check_finite(t, &u, "control u")?;
        let derivative = ControllerState {
            surface: chi,
            reference: (),
            gain: self.gain.state_derivative(&ctx, &st.gain),
        };
        Ok(Evaluation {
            u,
            state: st,
            derivative,
            signals: Signals {
                zeta,
                chi,
                sigma: chi,
                kappa: SVector::zeros(),
                e: chi,
                gain,
                h,
                f_norm,
                v,
                restarted: false,
            },
        })
    }
}

fn check_funnel<T: Real>(
    rho0: (&str, T),
    rho_inf: (&str, T),
    rate: (&str, T),
) -> Result<(), ParamError> {
    validate::positive(rho_inf.0, rho_inf.1)?;
    validate::non_negative(rate.0, rate.1)?;
    validate::positive(rho0.0, rho0.1)?;
    if rho0.1 >= rho_inf.1 {
        Ok(())
    } else {
        Err(ParamError::new(
            rho0.0,
            to_f64(rho0.1),
            format!(">= {} = {}", rho_inf.0, to_f64(rho_inf.1)),
        ))
    }
}

/// Gains of the PPC of \[1\] (reconstruction; Sec. V.C prints `K1 = diag[0.1, 0.16]`,
/// `K2 = diag[0.0025, 0.001]`, `rho_inf = 0.1`, `l = 0.2`).
///
/// **Reading of `K2`** (not confirmed by the source): an integral-of-`eps` gain outside the
/// gradient, `u = -Phi^{-1} (K1 Q eps + K2 int_0^t eps dt)`, the most plausible reading per the
/// references file. Keeping `Q` off the integral makes `K2 int eps` an estimate of a slowly
/// varying input-space disturbance (`K2 int eps -> alpha/beta` at rest) and avoids amplifying
/// wind-up by `Q` near the walls.
///
/// The funnel fields are for building the map, e.g. with `asmc-constraints`:
/// `FunnelMap::from_box(delta1, delta2, p.rho0, p.rho_inf, p.l)` (the box at `t = 0`,
/// shrinking to `rho_inf/rho0` of it). `rho(0)` is not printed; `rho0 = 1` (a normalised
/// performance function, so the funnel starts as the field-of-view box) is this
/// reconstruction's choice. [`ppc_law`] validates these fields but cannot check that the map
/// it is given was built from them.
///
/// **Sampled-time caveat** (found in `tests/comparison.rs`): near the centre the gradient form's
/// loop gain is `beta K1 Q(0)^2`, `Q(0) = 1/rho_h`, `rho_h = 2ab/(a+b)`; as the funnel shrinks
/// tenfold it grows a hundredfold. On the paper's box the v channel (upper wall 0.11) ends at
/// `K1 Q(0)^2 ~ 500 1/s`, beyond forward Euler's limit `2 fs = 60 1/s` at 30 Hz, so a sampled
/// loop with these gains loses the funnel once it has shrunk, while the continuous-time loop
/// keeps it. A reproduction of Table 1 should report this next to the paper's numbers rather
/// than tune it away.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PpcParams<T: Real, const N: usize> {
    /// `K1` (diagonal, `> 0`): the proportional gain on `Q eps`.
    pub k1: SVector<T, N>,
    /// `K2` (diagonal, `>= 0`): the integral gain on `int eps` (reading above).
    pub k2: SVector<T, N>,
    /// `rho(0) >= rho_inf` (not printed; `1`).
    pub rho0: T,
    /// `rho_inf > 0`.
    pub rho_inf: T,
    /// Decay rate `l >= 0`.
    pub l: T,
}

impl<T: Real> PpcParams<T, 2> {
    /// The gains of Sec. V.C: `K1 = diag[0.1, 0.16]`, `K2 = diag[0.0025, 0.001]`,
    /// `rho_inf = 0.1`, `l = 0.2`, and `rho(0) = 1` (not printed).
    ///
    /// ```
    /// let p = asmc_core::comparison::PpcParams::<f64, 2>::paper();
    /// assert_eq!(p.k1[1], 0.16);
    /// assert!(p.validate().is_ok());
    /// ```
    pub fn paper() -> Self {
        Self {
            k1: SVector::from([c(0.1), c(0.16)]),
            k2: SVector::from([c(0.0025), c(0.001)]),
            rho0: T::one(),
            rho_inf: c(0.1),
            l: c(0.2),
        }
    }
}

impl<T: Real, const N: usize> PpcParams<T, N> {
    /// Checks `K1 > 0`, `K2 >= 0`, `rho_inf > 0`, `l >= 0`, `rho(0) >= rho_inf`.
    pub fn validate(&self) -> Result<(), ParamError> {
        validate::positive_diag("K1", &self.k1)?;
        for i in 0..N {
            validate::non_negative(&format!("K2[{i}]"), self.k2[i])?;
        }
        check_funnel(
            ("rho(0)", self.rho0),
            ("rho_inf", self.rho_inf),
            ("l", self.l),
        )
    }
}

/// The PPC law of \[1\] as a [`FunnelPi`]: constant gain `K1`, gradient form, `K_I = K2`.
pub type PpcLaw<T, const N: usize, Mo, Ma> = FunnelPi<T, N, Mo, Ma, ConstantGain<T, N>>;

/// Composes the PPC reconstruction of \[1\] over the given funnel map:
/// `u = -Phi^{-1} (K1 Q eps + K2 int_0^t eps dt)`, `Q = d eps/dx` ([`PpcParams`] for the
/// readings).
pub fn ppc_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &PpcParams<T, N>,
) -> Result<PpcLaw<T, N, Mo, Ma>, ParamError> {
    p.validate()?;
    FunnelPi::with_names(
        model,
        map,
        ConstantGain::named("K1", p.k1)?,
        p.k2,
        ProportionalForm::Gradient,
        "K2",
    )
}

/// Gains of the adaptive PI with performance constraints of \[31\] (reconstruction; Sec. V.C
/// prints `Kp_bar = 0.05`, `beta = 0.1`, `iota = 0.5`, `sigma = 0.1`, `gamma = 0.05`,
/// `eta_0 = 0.5`, `eta_inf = 0.25`, `a_0 = 0.5`). The law:
///
/// ```text
/// eta(t) = (eta_0 - eta_inf) e^{-a_0 t} + eta_inf,   eps = funnel-transformed error (as [1])
/// u = -Phi^{-1} ((Kp_bar + Khat) eps + beta int_0^t eps dt),   Khat' = gamma ||eps||^2 - sigma Khat
/// ```
///
/// Parameter mapping: `Kp_bar` nominal proportional gain; `Khat` the adaptive increment
/// (`gamma` rate, `sigma` leakage), `Khat(0) = khat0` (not printed; `0`); `beta` the integral
/// gain; `eta_0`, `eta_inf`, `a_0` the funnel's shape, to be built e.g. as
/// `FunnelMap::from_box(delta1, delta2, p.eta0, p.eta_inf, p.a0)` (the field-of-view box at
/// `t = 0`, shrinking to `eta_inf/eta_0 = 1/2` of it: `eta_0 = 0.5` exceeds every wall of the
/// paper's box, so `eta` cannot be an absolute bound there).
///
/// **`iota` is unused.** The references file names it as the alternative integral gain
/// (`beta = 0.1` or `iota = 0.5`); the reconstruction takes `beta`, and no other role
/// (an initial gain, an integral exponent) is supported by anything that could be read. It is
/// kept, and validated as finite and `>= 0`, so that Table 1's gain set is recorded whole.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    /// Funnel start `eta_0 >= eta_inf`.
    pub eta0: T,
    /// Funnel end `eta_inf > 0`.
    pub eta_inf: T,
    /// Funnel rate `a_0 >= 0`.
    pub a0: T,
    /// `Khat(0) >= 0` (not printed; `0`).
    pub khat0: T,
}

impl<T: Real> AdaptivePiParams<T> {
    /// The gains of Sec. V.C, with `Khat(0) = 0`.
    ///
    /// ```
    /// let p = asmc_core::comparison::AdaptivePiParams::<f64>::paper();
    /// assert_eq!(p.eta_inf, 0.25);
    /// assert!(p.validate().is_ok());
    /// ```
    pub fn paper() -> Self {
        Self {
            kp_bar: c(0.05),
            beta: c(0.1),
            iota: c(0.5),
            sigma: c(0.1),
            gamma: c(0.05),
            eta0: c(0.5),
            eta_inf: c(0.25),
            a0: c(0.5),
            khat0: T::zero(),
        }
    }

    /// Checks `Kp_bar > 0`, `beta >= 0`, `iota >= 0`, `sigma > 0`, `gamma > 0`,
    /// `eta_inf > 0`, `a_0 >= 0`, `eta_0 >= eta_inf`, `Khat(0) >= 0`.
    pub fn validate(&self) -> Result<(), ParamError> {
        AdaptivePiGain::new(self.kp_bar, self.gamma, self.sigma, self.khat0)?;
        validate::non_negative("beta", self.beta)?;
        validate::non_negative("iota", self.iota)?;
        check_funnel(
            ("eta_0", self.eta0),
            ("eta_inf", self.eta_inf),
            ("a_0", self.a0),
        )
    }
}

/// The adaptive PI law of \[31\] as a [`FunnelPi`]: adaptive scalar gain, plain form,
/// `K_I = beta I`.
pub type AdaptivePiLaw<T, const N: usize, Mo, Ma> = FunnelPi<T, N, Mo, Ma, AdaptivePiGain<T>>;

/// Composes the adaptive PI reconstruction of \[31\] over the given funnel map
/// ([`AdaptivePiParams`] for the law and the readings).
pub fn adaptive_pi_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &AdaptivePiParams<T>,
) -> Result<AdaptivePiLaw<T, N, Mo, Ma>, ParamError> {
    p.validate()?;
    FunnelPi::with_names(
        model,
        map,
        AdaptivePiGain::new(p.kp_bar, p.gamma, p.sigma, p.khat0)?,
        SVector::repeat(p.beta),
        ProportionalForm::Plain,
        "beta",
    )
}
