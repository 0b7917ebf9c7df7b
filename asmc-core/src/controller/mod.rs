//! The controller: one generic composition of a model, a constraint map, a sliding surface, a
//! reference, a gain law and a switching function.

use crate::error::{ControlError, ParamError};
use crate::gain::{GainContext, GainLaw};
use crate::map::ConstraintMap;
use crate::model::{check_finite, invert_regressor, Model};
use crate::real::{to_f64, Real};
use crate::reference::Reference;
use crate::signals::max_one;
use crate::state::StateSpace;
use crate::surface::SlidingSurface;
use crate::switching::Switching;
use crate::validate;
use nalgebra::SVector;

pub mod cascade;
mod external;
mod feedback;
mod params;
pub mod preflight;
mod state;

pub mod builder;
pub use builder::ControllerBuilder;
pub use cascade::{
    AnalyticRate, Cascade, CascadeState, CascadeStateOf, CascadeStep, CascadeStepOf,
    DifferenceFilter, DifferenceState, ReferenceRate,
};
pub use external::ExternalDrift;
pub use feedback::{Evaluation, FeedbackController, Signals, Step};
pub use params::{BarrierPolicy, ConstraintPolicy, ControllerParams, InputMap, InputScaling};
pub use preflight::{Preflight, PreflightConfig, PreflightError, PreflightWarning};
pub use state::{ControllerState, StateOf};

/// The composed controller:
///
/// ```text
/// zeta = Psi^{-1}(x, t),  chi = zeta - zeta0,  sigma = S(chi, .),  e = sigma - kappa
/// v = kappa_dot - Gamma e - K s(e) - drift(chi)
/// u = c Phi(x)^{-1} (J(zeta) v + partial_t x - a_k(x,t) - d),   c = 1/beta_lo or 1
/// ```
///
/// `a_k` is the model's known drift ([`Model::known_drift`], zero by default) and `d` an
/// external known drift given at evaluation ([`ExternalDrift`], zero otherwise).
///
/// With the logistic box, the PI surface (7), no reference, the leakage gain and the
/// saturation (10), this is law (9); with the identity map instead, law (19); with a time-base
/// generator reference, the barrier gain and the unit vector, law (21).
///
/// The fields are private: a controller is built by [`Controller::builder`] (parts by name,
/// a missing part a compile error), [`Controller::new`] (all parts at once) or a law function of
/// [`laws`](crate::laws), each of which checks the composition, and read through accessors. One part
/// is replaced with `with_model`, `with_map`, `with_surface`, `with_reference`, `with_gain`,
/// `with_switching` or `with_params`, which keep every check: the parts are validated types,
/// so swapping a map, surface, reference, gain or switching cannot break the composition's
/// rules and returns the new controller; a new model or new parameters are checked again as
/// [`Controller::new`] checks them **and** against the rules of the law function that built
/// the controller, which stay with it through every swap: a controller from
/// [`leakage_law`](crate::leakage_law) keeps `Gamma` positive definite and `beta_lo > 0`
/// (so `leakage_law(..)?.with_params(ControllerParams::new())` is refused: `Gamma = 0`), one
/// from [`barrier_law`](crate::barrier_law) or [`ptpb_law`](crate::ptpb_law) keeps
/// `beta_lo > 0` whatever the input scaling ([`Controller::law_rules`]).
///
/// ```
/// use asmc_constraints::IdentityMap;
/// use asmc_core::{leakage_law, FeedbackController, FnModel, LeakageGain, LeakageLawParams};
/// use nalgebra::{Matrix2, Vector2};
/// let model = FnModel::new(|_x: &Vector2<f64>| Matrix2::identity(), |x: &Vector2<f64>| x.norm(), 0.5)?;
/// let law19 = leakage_law(model, IdentityMap, &LeakageLawParams::paper())?;
/// // Law (19) with a slower adaptation: only the gain changes.
/// let slower = law19.with_gain(LeakageGain::new(0.01, 500.0, 0.01)?);
/// assert_eq!(slower.gain().eta(), 0.01);
/// assert_eq!(slower.surface(), law19.surface());
/// # Ok::<(), asmc_core::ParamError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller<Mo, Ma, S, R, G, W, P> {
    model: Mo,
    map: Ma,
    surface: S,
    reference: R,
    gain: G,
    switching: W,
    params: P,
    rules: LawRules,
}

/// The requirements a law function adds to those of [`Controller::new`], kept by the
/// controller through every `with_*` swap and checked again whenever the model or the
/// structural parameters change. [`Controller::new`] and the builder impose none; read them
/// with [`Controller::law_rules`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LawRules {
    gamma_definite: bool,
    beta_lo_positive: bool,
}

impl LawRules {
    /// Whether `Gamma` must be positive definite (not only semi-definite): law (9)/(19).
    pub fn gamma_definite(&self) -> bool {
        self.gamma_definite
    }
    /// Whether the model's `beta_lo` must be positive whatever the input scaling: laws (9),
    /// (19), (21) and \[13\].
    pub fn beta_lo_positive(&self) -> bool {
        self.beta_lo_positive
    }
    /// Law (9)/(19)'s rules: `Gamma` positive definite, `beta_lo > 0`.
    pub(crate) const LEAKAGE: Self = Self {
        gamma_definite: true,
        beta_lo_positive: true,
    };
    /// Laws (21) and \[13\]: `beta_lo > 0`.
    pub(crate) const BETA_LO: Self = Self {
        gamma_definite: false,
        beta_lo_positive: true,
    };
}

impl<Mo, Ma, S, R, G, W, P> Controller<Mo, Ma, S, R, G, W, P> {
    /// What the controller knows of the plant.
    pub fn model(&self) -> &Mo {
        &self.model
    }
    /// The constraint map.
    pub fn map(&self) -> &Ma {
        &self.map
    }
    /// The sliding surface.
    pub fn surface(&self) -> &S {
        &self.surface
    }
    /// The reference for `sigma`.
    pub fn reference(&self) -> &R {
        &self.reference
    }
    /// The gain law.
    pub fn gain(&self) -> &G {
        &self.gain
    }
    /// The switching function.
    pub fn switching(&self) -> &W {
        &self.switching
    }
    /// The structural parameters.
    pub fn params(&self) -> &P {
        &self.params
    }
    /// The rules the law function that built this controller added to [`Controller::new`]'s
    /// (none for [`Controller::new`] and the builder).
    ///
    /// ```
    /// use asmc_constraints::IdentityMap;
    /// use asmc_core::{leakage_law, ControllerParams, FnModel, LeakageLawParams};
    /// use nalgebra::{Matrix2, Vector2};
    /// let model = FnModel::new(|_x: &Vector2<f64>| Matrix2::identity(), |x: &Vector2<f64>| x.norm(), 0.5)?;
    /// let law19 = leakage_law(model, IdentityMap, &LeakageLawParams::paper())?;
    /// assert!(law19.law_rules().gamma_definite());
    /// // Law (19) needs Gamma > 0: new parameters without one are refused.
    /// assert_eq!(law19.with_params(ControllerParams::new()).unwrap_err().name(), "Gamma");
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn law_rules(&self) -> LawRules {
        self.rules
    }
}

impl<T: Real, const N: usize, Mo, Ma, S, R, G, W>
    Controller<Mo, Ma, S, R, G, W, ControllerParams<T, N>>
where
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N>,
    S: SlidingSurface<T, N>,
    R: Reference<T, N>,
    G: GainLaw<T, N>,
    W: Switching<T, N>,
{
    /// The law, with or without discrete transitions (see
    /// [`FeedbackController::evaluate_stage`]).
    #[inline]
    #[allow(clippy::type_complexity)] // the composed state's type, spelled once here
    fn evaluate_with(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &StateOf<S, R, G, T, N>,
        external: &SVector<T, N>,
        transitions: bool,
        dt: T,
    ) -> Result<Evaluation<T, N, StateOf<S, R, G, T, N>>, ControlError> {
        check_finite(t, x, "measurement x")?;
        check_finite(t, external, "external known drift")?;
        self.check_state(t, state)?;
        // zeta with the map's Jacobian (used for `u` below) and `g`, in one call: they share
        // their work.
        let ((zeta, jac, g), clamped) = self.under_policy(x, t, |x| {
            self.map.to_unconstrained_with_jacobian_and_gain(x, t)
        })?;
        let chi = zeta - self.map.origin(t);
        let sigma = self.surface.sigma(&chi, &state.surface);
        // [chi]^mu once for the drift, the integral's rate and the drift's squared norm.
        let (drift, surface_rate, drift_sq) = self
            .surface
            .drift_rate_and_norm_squared(&chi, &state.surface);
        // ||f|| for f = [g, -drift]: Frobenius norm (reading 6), no n x (n+1) matrix needed.
        let f_norm = (g.norm_squared() + drift_sq).sqrt();
        let h = max_one(crate::model::finite_alpha0(t, self.model.alpha0(x))?);
        // The known drift, the model's and the external one, cancelled in x coordinates.
        let known = self.model.known_drift(x, t) + external;
        check_finite(t, &known, "model known drift a_k(x,t)")?;
        // A static map's `partial_t x` is zero: not formed, and not added below.
        let moving = !self.map.is_static();
        let map_rate = if moving {
            self.map.time_derivative(&zeta, t)
        } else {
            SVector::zeros()
        };
        // The factor by which v enters x (below): J, or 1/J with the inverse input map. The
        // gain context carries this one, so that a law scaled by it sees the loop it acts on.
        let j_in = match self.params.input_map {
            InputMap::Jacobian => jac,
            InputMap::InverseJacobian => reciprocal(&jac),
        };
        // ||Theta||_F, Theta = [w, I_N], w = a_k + d - partial_t x + j_in drift (GainContext).
        // Formed only for a gain law that reads it (GainLaw::USES_REGRESSOR_NORM).
        let regressor_norm = if G::USES_REGRESSOR_NORM {
            let w = known - map_rate + j_in.component_mul(&drift);
            (w.norm_squared() + crate::real::c::<T>(N as f64)).sqrt()
        } else {
            crate::real::c::<T>(f64::NAN)
        };

        let mut st = *state;
        let mut restarted = false;
        let mut kappa = self.reference.value(t, &st.reference);
        let mut ctx = GainContext {
            t,
            dt,
            x: *x,
            chi,
            sigma,
            e: sigma - kappa,
            h,
            f_norm,
            jacobian: j_in,
            regressor_norm,
        };
        if transitions {
            st.gain = self.gain.update(&ctx, &st.gain);
        }
        let gain = match self.gain.gain(&ctx, &st.gain).map_err(Into::into) {
            Ok(k) => k,
            Err(ControlError::BarrierExceeded { .. })
                if transitions && self.params.barrier == BarrierPolicy::RestartReference =>
            {
                st.reference = self.reference.restart(t, &sigma);
                restarted = true;
                kappa = self.reference.value(t, &st.reference);
                ctx.e = sigma - kappa;
                self.gain.gain(&ctx, &st.gain).map_err(Into::into)?
            }
            Err(err) => return Err(err),
        };
        crate::gain::check_gain(t, &gain)?;
        let e = ctx.e;
        // K s(e) = k y (Switching::apply_parts): `u` is affine in the scalar gain `k`.
        let (y, k) = self.switching.apply_parts(&gain, &e);
        let robust = y * k;
        let linear = self.reference.rate(t, &st.reference) - self.params.gamma * e;
        let v = linear - robust - drift;

        let phi = self.model.regressor(x);
        let phi_inv = invert_regressor(t, &phi, self.params.rcond_min)?;
        let scale = match self.params.scaling {
            InputScaling::InverseBetaLo => T::one() / self.model.beta_lo(),
            InputScaling::Unit => T::one(),
        };
        // For a time-varying map, zeta_dot = J^{-1} (xdot - dx/dt|zeta): feed the map's own
        // motion forward so that v acts on zeta as it does for a static map (zero otherwise).
        // A known drift is cancelled where it enters, in x coordinates (zero: unchanged).
        // `j_in` is J, or 1/J with the inverse input map: one product either way.
        // u = c Phi^{-1} (j_in v + partial_t x - a_k - d), split as u = u_rest - k b with the
        // robust term's b = c Phi^{-1} (j_in y): both are formed while the gain (its `||f||`)
        // is, and only `k b` and a subtraction wait for it. The rounding differs from the
        // unsplit product by a few ulps of the terms' magnitudes (asmc-core/tests/fast_paths.rs).
        let mut v_x = j_in.component_mul(&(linear - drift));
        if moving {
            v_x += map_rate;
        }
        let v_x = v_x - known;
        let u_rest = phi_inv * v_x * scale;
        let b = phi_inv * j_in.component_mul(&y) * scale;
        let u = u_rest - b * k;
        check_finite(t, &u, "control u")?;

        let derivative = ControllerState {
            surface: surface_rate,
            reference: self.reference.state_derivative(t, &st.reference),
            gain: self.gain.state_derivative(&ctx, &st.gain),
        };
        if !derivative.is_finite() {
            return Err(ControlError::NonFinite {
                t: to_f64(t),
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
                sigma,
                kappa,
                e,
                gain,
                h,
                f_norm,
                v,
                restarted,
                clamped,
            },
        })
    }

    /// `map_at(x)`, a map call that starts from `zeta = Psi^{-1}(x, t)`, under the constraint
    /// policy: the map's error with [`ConstraintPolicy::Stop`], or the call at the measurement
    /// clamped into the map's bounds with [`ConstraintPolicy::Clamp`] (`true`: clamped).
    ///
    /// `map_at` has one call site (a loop of at most two passes), so that it is inlined into
    /// the control step; the clamping itself is out of line.
    #[inline]
    fn under_policy<A>(
        &self,
        x: &SVector<T, N>,
        t: T,
        map_at: impl Fn(&SVector<T, N>) -> Result<A, ControlError>,
    ) -> Result<(A, bool), ControlError> {
        let mut point = *x;
        let mut clamped = false;
        loop {
            match map_at(&point) {
                Ok(at) => return Ok((at, clamped)),
                // One clamp at most: a refusal of the clamped point is the map's own (its
                // bounds wider than the set it accepts), returned, not hidden by more clamping.
                Err(err @ ControlError::OutsideConstraint { .. }) if !clamped => {
                    match self.params.constraint {
                        ConstraintPolicy::Stop => return Err(err),
                        ConstraintPolicy::Clamp { margin } => {
                            point = self.clamped(x, t, margin).ok_or(err)?;
                            clamped = true;
                        }
                    }
                }
                Err(err) => return Err(err),
            }
        }
    }

    /// The measurement clamped into the map's bounds a relative `margin` of the half-width
    /// inside each wall ([`ConstraintPolicy::Clamp`]); `None` for a map without bounds.
    #[inline(never)]
    fn clamped(&self, x: &SVector<T, N>, t: T, margin: T) -> Option<SVector<T, N>> {
        let (lo, hi) = self.map.bounds(t)?;
        Some(SVector::from_fn(|k, _| {
            let (lo, hi) = (lo[k], hi[k]);
            let half = (hi - lo) * crate::real::c::<T>(0.5);
            // A margin below the walls' float spacing rounds `lo + w` onto the wall, which the
            // map refuses: widen this channel's margin by doubling until both ends are strictly
            // inside in floating point (at most to 1, the middle; bounded: 1 / f64::MIN_POSITIVE
            // is 2^1074).
            let mut m = margin;
            for _ in 0..1100 {
                let w = half * m;
                if (lo + w > lo && hi - w < hi) || m >= T::one() {
                    break;
                }
                m = (m + m).min(T::one());
            }
            let w = half * m;
            let (a, b) = (lo + w, hi - w);
            if x[k] < a {
                a
            } else if x[k] > b {
                b
            } else {
                x[k]
            }
        }))
    }

    /// Assembles a controller from validated parts, checking `Gamma` (symmetric positive
    /// semi-definite), `rcond_min` (in `(0, 1)`) and, with [`InputScaling::InverseBetaLo`],
    /// the model's `beta_lo > 0`.
    pub fn new(
        model: Mo,
        map: Ma,
        surface: S,
        reference: R,
        gain: G,
        switching: W,
        params: ControllerParams<T, N>,
    ) -> Result<Self, ParamError> {
        Self::checked(
            model,
            map,
            surface,
            reference,
            gain,
            switching,
            params,
            LawRules::default(),
        )
    }

    /// [`Controller::new`]'s checks and those of `rules`.
    #[allow(clippy::too_many_arguments)] // the parts of `new` and the rules, checked together
    fn checked(
        model: Mo,
        map: Ma,
        surface: S,
        reference: R,
        gain: G,
        switching: W,
        params: ControllerParams<T, N>,
        rules: LawRules,
    ) -> Result<Self, ParamError> {
        if rules.gamma_definite {
            validate::spd("Gamma", &params.gamma)?;
        } else {
            validate::spsd("Gamma", &params.gamma)?;
        }
        validate::in_open("rcond_min", params.rcond_min, 0.0, 1.0)?;
        if let ConstraintPolicy::Clamp { margin } = params.constraint {
            validate::in_open("constraint margin", margin, 0.0, 1.0)?;
        }
        if rules.beta_lo_positive || params.scaling == InputScaling::InverseBetaLo {
            validate::positive("beta_lo", model.beta_lo())?;
        }
        Ok(Self {
            model,
            map,
            surface,
            reference,
            gain,
            switching,
            params,
            rules,
        })
    }

    /// The same controller under a law function's rules, checked against them.
    pub(crate) fn with_law_rules(self, rules: LawRules) -> Result<Self, ParamError> {
        Self::checked(
            self.model,
            self.map,
            self.surface,
            self.reference,
            self.gain,
            self.switching,
            self.params,
            rules,
        )
    }

    /// The same controller over another model, checked as [`Controller::new`] checks one and
    /// against the controller's [`law_rules`](Controller::law_rules).
    #[allow(clippy::type_complexity)] // the composed type with one part replaced, spelled once
    pub fn with_model<Mo2: Model<T, N>>(
        self,
        model: Mo2,
    ) -> Result<Controller<Mo2, Ma, S, R, G, W, ControllerParams<T, N>>, ParamError> {
        Controller::checked(
            model,
            self.map,
            self.surface,
            self.reference,
            self.gain,
            self.switching,
            self.params,
            self.rules,
        )
    }
    /// The same controller with other structural parameters, checked as [`Controller::new`]
    /// checks them and against the controller's [`law_rules`](Controller::law_rules).
    pub fn with_params(self, params: ControllerParams<T, N>) -> Result<Self, ParamError> {
        Controller::checked(
            self.model,
            self.map,
            self.surface,
            self.reference,
            self.gain,
            self.switching,
            params,
            self.rules,
        )
    }
    /// The same controller over another constraint map.
    pub fn with_map<Ma2: ConstraintMap<T, N>>(
        self,
        map: Ma2,
    ) -> Controller<Mo, Ma2, S, R, G, W, ControllerParams<T, N>> {
        Controller {
            model: self.model,
            map,
            surface: self.surface,
            reference: self.reference,
            gain: self.gain,
            switching: self.switching,
            params: self.params,
            rules: self.rules,
        }
    }
    /// The same controller with another sliding surface.
    pub fn with_surface<S2: SlidingSurface<T, N>>(
        self,
        surface: S2,
    ) -> Controller<Mo, Ma, S2, R, G, W, ControllerParams<T, N>> {
        Controller {
            model: self.model,
            map: self.map,
            surface,
            reference: self.reference,
            gain: self.gain,
            switching: self.switching,
            params: self.params,
            rules: self.rules,
        }
    }
    /// The same controller with another reference.
    pub fn with_reference<R2: Reference<T, N>>(
        self,
        reference: R2,
    ) -> Controller<Mo, Ma, S, R2, G, W, ControllerParams<T, N>> {
        Controller {
            model: self.model,
            map: self.map,
            surface: self.surface,
            reference,
            gain: self.gain,
            switching: self.switching,
            params: self.params,
            rules: self.rules,
        }
    }
    /// The same controller with another gain law.
    pub fn with_gain<G2: GainLaw<T, N>>(
        self,
        gain: G2,
    ) -> Controller<Mo, Ma, S, R, G2, W, ControllerParams<T, N>> {
        Controller {
            model: self.model,
            map: self.map,
            surface: self.surface,
            reference: self.reference,
            gain,
            switching: self.switching,
            params: self.params,
            rules: self.rules,
        }
    }
    /// The same controller with another switching function.
    pub fn with_switching<W2: Switching<T, N>>(
        self,
        switching: W2,
    ) -> Controller<Mo, Ma, S, R, G, W2, ControllerParams<T, N>> {
        Controller {
            model: self.model,
            map: self.map,
            surface: self.surface,
            reference: self.reference,
            gain: self.gain,
            switching,
            params: self.params,
            rules: self.rules,
        }
    }
}

impl<T: Real, const N: usize, Mo, Ma, S, R, G, W> FeedbackController<T, N>
    for Controller<Mo, Ma, S, R, G, W, ControllerParams<T, N>>
where
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N>,
    S: SlidingSurface<T, N>,
    R: Reference<T, N>,
    G: GainLaw<T, N>,
    W: Switching<T, N>,
{
    type State = ControllerState<S::State, R::State, G::State>;

    fn initial_state(&self, t0: T, x0: &SVector<T, N>) -> Result<Self::State, ControlError> {
        check_finite(t0, x0, "measurement x")?;
        let (zeta, _) = self.under_policy(x0, t0, |x| self.map.to_unconstrained(x, t0))?;
        let chi = zeta - self.map.origin(t0);
        let surface = self.surface.initial_state();
        let sigma = self.surface.sigma(&chi, &surface);
        Ok(ControllerState {
            surface,
            reference: self.reference.initial_state(t0, &sigma),
            gain: self.gain.initial_state(),
        })
    }

    fn evaluate(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError> {
        self.evaluate_with(t, x, state, &SVector::zeros(), true, T::zero())
    }

    fn evaluate_sampled(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
        dt: T,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError> {
        self.evaluate_with(t, x, state, &SVector::zeros(), true, dt)
    }

    fn evaluate_stage(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError> {
        self.evaluate_with(t, x, state, &SVector::zeros(), false, T::zero())
    }

    fn has_discrete_transitions(&self) -> bool {
        G::HAS_TRANSITIONS || self.params.barrier == BarrierPolicy::RestartReference
    }

    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        self.gain.check_step(dt)?;
        self.reference.check_step(dt)
    }

    fn check_state(&self, t: T, state: &Self::State) -> Result<(), ControlError> {
        if !state.is_finite() {
            return Err(ControlError::NonFinite {
                t: to_f64(t),
                what: "controller state",
            });
        }
        self.gain.check_state(t, &state.gain)
    }

    fn constraint(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        self.map.bounds(t)
    }
}

/// `1/J` componentwise, for [`InputMap::InverseJacobian`]. Out of line so that the step over the
/// default input map does not form it: inlined, LLVM computed both factors and selected one.
#[inline(never)]
fn reciprocal<T: Real, const N: usize>(jac: &SVector<T, N>) -> SVector<T, N> {
    jac.map(|j| T::one() / j)
}
