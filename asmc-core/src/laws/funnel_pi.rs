//! [`FunnelPi`], the one structure of the comparison designs of Table 1 that rely on
//! performance constraints, as **reconstructions**: the PPC of \[1\] (`ppc1.rs`) and the
//! adaptive PI of \[31\] (`api31.rs`) (Sec. V.C of the paper;
//! `docs/reconstructions.md`, sections \[1\] and \[31\]). Neither source's equations
//! could be read; the laws follow the references file's reconstructions, keep the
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
//! ([`GainLaw`]: [`ConstantGain`](crate::ConstantGain), [`AdaptivePiGain`](crate::AdaptivePiGain)), the gain
//! forms ([`Gain`](crate::Gain)) with the
//! [`Linear`] switching, and the state ([`ControllerState`], the integral in its `surface`
//! slot).

use crate::controller::{ControllerState, Evaluation, FeedbackController, Signals};
use crate::error::{ControlError, ParamError};
use crate::gain::{GainContext, GainLaw};
use crate::map::ConstraintMap;
use crate::model::{check_finite, invert_regressor, Model};
use crate::real::Real;
use crate::signals::{max_one, norm};
use crate::state::StateSpace;
use crate::switching::{Linear, Switching};
use crate::validate;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// How the proportional term reaches `x` coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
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
/// the perturbation). Nor is a model's known drift ([`Model::known_drift`](crate::Model::known_drift),
/// [`WithKnownDrift`](crate::WithKnownDrift)) cancelled, and there is no
/// [`ConstraintPolicy`](crate::ConstraintPolicy): these laws are printed without them, so a
/// known drift acts as perturbation here and a state outside the funnel stops the run; compose a
/// [`Controller`](crate::Controller) for either.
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

    pub(super) fn with_names(
        model: Mo,
        map: Ma,
        gain: G,
        ki: SVector<T, N>,
        form: ProportionalForm,
        ki_name: &str,
    ) -> Result<Self, ParamError> {
        validate::per_channel(ki_name, &ki, validate::non_negative)?;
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
        self.rcond_min = validate::in_open("rcond_min", rcond_min, 0.0, 1.0)?;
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

    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        self.gain.check_step(dt)
    }

    fn check_state(&self, t: T, state: &Self::State) -> Result<(), ControlError> {
        if !state.is_finite() {
            return Err(ControlError::NonFinite {
                t: crate::real::to_f64(t),
                what: "controller state",
            });
        }
        self.gain.check_state(t, &state.gain)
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
        self.evaluate_sampled(t, x, state, T::zero())
    }

    /// The law with the step `dt` in its gain's context (zero from
    /// [`evaluate`](FeedbackController::evaluate): continuous time).
    fn evaluate_sampled(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
        dt: T,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError> {
        check_finite(t, x, "measurement x")?;
        self.check_state(t, state)?;
        let (zeta, jac, g) = self.map.to_unconstrained_with_jacobian_and_gain(x, t)?;
        let chi = zeta - self.map.origin(t);
        let f_norm = norm(&g);
        let h = max_one(crate::model::finite_alpha0(t, self.model.alpha0(x))?);
        // This law cancels no known term: w = -partial_t x in ||Theta||_F (GainContext).
        let map_rate = self.map.time_derivative(&zeta, t);
        let regressor_norm = if G::USES_REGRESSOR_NORM {
            (map_rate.norm_squared() + crate::real::c::<T>(N as f64)).sqrt()
        } else {
            crate::real::c::<T>(f64::NAN)
        };
        let ctx = GainContext {
            t,
            dt,
            x: *x,
            chi,
            sigma: chi,
            e: chi,
            h,
            f_norm,
            jacobian: jac,
            regressor_norm,
        };
        let mut st = *state;
        st.gain = self.gain.update(&ctx, &st.gain);
        let gain = self.gain.gain(&ctx, &st.gain).map_err(Into::into)?;
        crate::gain::check_gain(t, &gain)?;
        let p = Linear.apply(&gain, &chi);
        let p_x = match self.form {
            ProportionalForm::Gradient => p.component_div(&jac),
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
        if !derivative.is_finite() {
            return Err(ControlError::NonFinite {
                t: crate::real::to_f64(t),
                what: "controller state derivative",
            });
        }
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
                clamped: false,
            },
        })
    }
}
