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
use crate::switching::{Gain, Switching};
use crate::validate;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// The signals of one evaluation, for observers, metrics and certificates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Signals<T: Real, const N: usize> {
    /// Unconstrained state `zeta`.
    pub zeta: SVector<T, N>,
    /// Unconstrained error `chi = zeta - zeta0`.
    pub chi: SVector<T, N>,
    /// Sliding variable `sigma`.
    pub sigma: SVector<T, N>,
    /// Reference `kappa` (zero without a generator).
    pub kappa: SVector<T, N>,
    /// `e = sigma - kappa`.
    pub e: SVector<T, N>,
    /// The gain as the law formed it.
    pub gain: Gain<T, N>,
    /// `h = max(alpha0, 1)`.
    pub h: T,
    /// `||f||`.
    pub f_norm: T,
    /// The virtual input `v` (or `w`) before the input map.
    pub v: SVector<T, N>,
    /// Whether this evaluation restarted the reference (Remark 8).
    pub restarted: bool,
}

/// The result of evaluating a controller at `(t, x, state)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation<T: Real, const N: usize, S> {
    /// The control `u`.
    pub u: SVector<T, N>,
    /// The state in effect for this evaluation, after discrete transitions (phase switches,
    /// restarts). Integrate from this one.
    pub state: S,
    /// The time derivative of the controller's continuous state.
    pub derivative: S,
    /// Internal signals.
    pub signals: Signals<T, N>,
}

/// One sample of a discrete controller: the evaluation and the next state.
pub type Step<T, const N: usize, S> = (Evaluation<T, N, S>, S);

/// Anything the simulator and the verifier can run: a pure function from `(t, x, state)` to a
/// control and a state derivative. The composed [`Controller`] implements it; so can a
/// hand-written design.
pub trait FeedbackController<T: Real, const N: usize> {
    /// The controller's state (comparable, so a simulator can tell whether a discrete
    /// transition changed it).
    type State: StateSpace<T> + Copy + PartialEq;
    /// The state at `t0` for the first measurement `x0`.
    fn initial_state(&self, t0: T, x0: &SVector<T, N>) -> Result<Self::State, ControlError>;
    /// Evaluates the law. Allocates nothing.
    fn evaluate(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError>;

    /// Evaluates at an integrator stage: as [`FeedbackController::evaluate`] but without discrete
    /// transitions (phase switches, restarts), which belong to accepted points only; a barrier
    /// reached at a stage is an error whatever the policy (the integrator then shortens its
    /// step). The default is [`FeedbackController::evaluate`].
    fn evaluate_stage(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError> {
        self.evaluate(t, x, state)
    }

    /// Checks that a sampled loop with period `dt` (forward-Euler state updates) keeps the
    /// controller's states admissible. The default accepts every period.
    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        let _ = dt;
        Ok(())
    }

    /// The box the controller keeps `x` in at time `t`, if any (its constraint map's
    /// [`ConstraintMap::bounds`]). For reports and figures; `None` by default.
    fn constraint(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        let _ = t;
        None
    }

    /// One sample of a discrete controller: evaluates at `(t, x)` and advances the state by one
    /// forward-Euler step of length `dt`, as a deployed loop does. Returns the evaluation and
    /// the next state.
    fn step(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
        dt: T,
    ) -> Result<Step<T, N, Self::State>, ControlError> {
        let ev = self.evaluate(t, x, state)?;
        let next = ev.state.axpy(dt, &ev.derivative);
        if !next.is_finite() {
            return Err(ControlError::NonFinite {
                t: to_f64(t),
                what: "controller state",
            });
        }
        Ok((ev, next))
    }
}

/// How the virtual input is scaled into the command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum InputScaling {
    /// `u = beta_lo^{-1} Phi^{-1} J v` (laws (9), (19), (21)).
    #[default]
    InverseBetaLo,
    /// `u = Phi^{-1} J v` (designs that do not normalise by `beta_lo`, such as \[12\]).
    Unit,
}

/// How the virtual input `v`, defined in `zeta` coordinates, is mapped to `x` coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum InputMap {
    /// `J v` with `J = dx/dzeta`: then `zeta_dot = (beta/beta_lo) v + ...`, the exact inversion of
    /// the map used by laws (9) and (21) (`Lambda Psi_zeta v`).
    #[default]
    Jacobian,
    /// `J^{-1} v`: the gradient form of prescribed-performance designs (`Q eps` in \[1\]), which
    /// pushes harder near the walls.
    InverseJacobian,
}

/// What the controller does when the gain law reports its barrier exceeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum BarrierPolicy {
    /// Return [`ControlError::BarrierExceeded`]: the run stops there, visibly.
    #[default]
    Reject,
    /// Restart the reference from the current `sigma` (Remark 8), which resets `e` to zero,
    /// and report `restarted = true` in the signals.
    RestartReference,
}

/// Structural parameters of the composition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControllerParams<T: Real, const N: usize> {
    /// Linear feedback `Gamma` on `e` (symmetric positive semi-definite; zero for none).
    pub gamma: SMatrix<T, N, N>,
    /// Whether the command is normalised by `beta_lo`.
    pub scaling: InputScaling,
    /// Policy at a barrier.
    pub barrier: BarrierPolicy,
    /// How `v` is mapped to `x` coordinates.
    pub input_map: InputMap,
    /// Smallest accepted reciprocal condition number of `Phi`.
    pub rcond_min: T,
}

impl<T: Real, const N: usize> ControllerParams<T, N> {
    /// No linear feedback, `beta_lo` normalisation, reject at a barrier, `rcond_min = sqrt(eps)`.
    pub fn new() -> Self {
        Self {
            gamma: SMatrix::zeros(),
            scaling: InputScaling::InverseBetaLo,
            barrier: BarrierPolicy::Reject,
            input_map: InputMap::Jacobian,
            rcond_min: T::default_epsilon().sqrt(),
        }
    }
    /// Sets `Gamma` (checked at [`Controller::new`]).
    pub fn with_gamma(mut self, gamma: SMatrix<T, N, N>) -> Self {
        self.gamma = gamma;
        self
    }
    /// Sets the input scaling.
    pub fn with_scaling(mut self, scaling: InputScaling) -> Self {
        self.scaling = scaling;
        self
    }
    /// Sets the input map.
    pub fn with_input_map(mut self, input_map: InputMap) -> Self {
        self.input_map = input_map;
        self
    }
    /// Sets the barrier policy.
    pub fn with_barrier(mut self, barrier: BarrierPolicy) -> Self {
        self.barrier = barrier;
        self
    }
}

impl<T: Real, const N: usize> Default for ControllerParams<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// The controller's state: the surface's integral, the reference's state and the gain's state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControllerState<SS, RS, GS> {
    /// The sliding surface's state.
    pub surface: SS,
    /// The reference's state.
    pub reference: RS,
    /// The gain law's state.
    pub gain: GS,
}

impl<T: Real, SS: StateSpace<T>, RS: StateSpace<T>, GS: StateSpace<T>> StateSpace<T>
    for ControllerState<SS, RS, GS>
{
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        Self {
            surface: self.surface.axpy(h, &d.surface),
            reference: self.reference.axpy(h, &d.reference),
            gain: self.gain.axpy(h, &d.gain),
        }
    }
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        self.surface
            .accumulate_error(&err.surface, &other.surface, atol, rtol, acc);
        self.reference
            .accumulate_error(&err.reference, &other.reference, atol, rtol, acc);
        self.gain
            .accumulate_error(&err.gain, &other.gain, atol, rtol, acc);
    }
    fn is_finite(&self) -> bool {
        self.surface.is_finite() && self.reference.is_finite() && self.gain.is_finite()
    }
}

/// The state of a composed controller with surface `S`, reference `R` and gain law `G`.
pub type StateOf<S, R, G, T, const N: usize> = ControllerState<
    <S as SlidingSurface<T, N>>::State,
    <R as Reference<T, N>>::State,
    <G as GainLaw<T, N>>::State,
>;

/// The composed controller:
///
/// ```text
/// zeta = Psi^{-1}(x, t),  chi = zeta - zeta0,  sigma = S(chi, .),  e = sigma - kappa
/// v = kappa_dot - Gamma e - K s(e) - drift(chi)
/// u = c Phi(x)^{-1} J(zeta) v,   c = 1/beta_lo or 1
/// ```
///
/// With the logistic box, the PI surface (7), no reference, the leakage gain and the
/// saturation (10), this is law (9); with the identity map instead, law (19); with a time-base
/// generator reference, the barrier gain and the unit vector, law (21).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller<Mo, Ma, S, R, G, W, P> {
    /// What the controller knows of the plant.
    pub model: Mo,
    /// The constraint map.
    pub map: Ma,
    /// The sliding surface.
    pub surface: S,
    /// The reference for `sigma`.
    pub reference: R,
    /// The gain law.
    pub gain: G,
    /// The switching function.
    pub switching: W,
    /// Structural parameters.
    pub params: P,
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
        transitions: bool,
    ) -> Result<Evaluation<T, N, StateOf<S, R, G, T, N>>, ControlError> {
        check_finite(t, x, "measurement x")?;
        let zeta = self.map.to_unconstrained(x, t)?;
        let chi = zeta - self.map.origin(t);
        let sigma = self.surface.sigma(&chi, &state.surface);
        // [chi]^mu once for both the drift and the integral's rate.
        let (drift, surface_rate) = self.surface.drift_and_rate(&chi, &state.surface);
        let g = self.map.uncertainty_gain(&zeta, t);
        // ||f|| for f = [g, -drift]: Frobenius norm (note 6), no n x (n+1) matrix needed.
        let f_norm = (g.norm_squared() + drift.norm_squared()).sqrt();
        let h = max_one(self.model.alpha0(x));

        let mut st = *state;
        let mut restarted = false;
        let mut kappa = self.reference.value(t, &st.reference);
        let mut ctx = GainContext {
            t,
            sigma,
            e: sigma - kappa,
            h,
            f_norm,
        };
        if transitions {
            st.gain = self.gain.update(&ctx, &st.gain);
        }
        let gain = match self.gain.gain(&ctx, &st.gain) {
            Ok(k) => k,
            Err(ControlError::BarrierExceeded { .. })
                if transitions && self.params.barrier == BarrierPolicy::RestartReference =>
            {
                st.reference = self.reference.restart(t, &sigma);
                restarted = true;
                kappa = self.reference.value(t, &st.reference);
                ctx.e = sigma - kappa;
                self.gain.gain(&ctx, &st.gain)?
            }
            Err(err) => return Err(err),
        };
        let e = ctx.e;
        let robust = self.switching.apply(&gain, &e);
        let v = self.reference.rate(t, &st.reference) - self.params.gamma * e - robust - drift;

        let phi = self.model.regressor(x);
        let phi_inv = invert_regressor(t, &phi, self.params.rcond_min)?;
        let jac = self.map.jacobian(&zeta, t);
        let scale = match self.params.scaling {
            InputScaling::InverseBetaLo => T::one() / self.model.beta_lo(),
            InputScaling::Unit => T::one(),
        };
        // For a time-varying map, zeta_dot = J^{-1} (xdot - dx/dt|zeta): feed the map's own
        // motion forward so that v acts on zeta as it does for a static map (zero otherwise).
        let v_x = match self.params.input_map {
            InputMap::Jacobian => jac.component_mul(&v),
            InputMap::InverseJacobian => v.component_div(&jac),
        } + self.map.time_derivative(&zeta, t);
        let u = phi_inv * v_x * scale;
        check_finite(t, &u, "control u")?;

        let derivative = ControllerState {
            surface: surface_rate,
            reference: self.reference.state_derivative(t, &st.reference),
            gain: self.gain.state_derivative(&ctx, &st.gain),
        };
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
            },
        })
    }

    /// Assembles a controller from validated parts, checking `Gamma` (symmetric positive
    /// semi-definite) and `rcond_min` (in `(0, 1)`).
    pub fn new(
        model: Mo,
        map: Ma,
        surface: S,
        reference: R,
        gain: G,
        switching: W,
        params: ControllerParams<T, N>,
    ) -> Result<Self, ParamError> {
        validate::spsd("Gamma", &params.gamma)?;
        let r = to_f64(params.rcond_min);
        if !(r > 0.0 && r < 1.0) {
            return Err(ParamError::new("rcond_min", r, "in (0, 1)"));
        }
        let _ = model.beta_lo();
        Ok(Self {
            model,
            map,
            surface,
            reference,
            gain,
            switching,
            params,
        })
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
        let zeta = self.map.to_unconstrained(x0, t0)?;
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
        self.evaluate_with(t, x, state, true)
    }

    fn evaluate_stage(
        &self,
        t: T,
        x: &SVector<T, N>,
        state: &Self::State,
    ) -> Result<Evaluation<T, N, Self::State>, ControlError> {
        self.evaluate_with(t, x, state, false)
    }

    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        self.gain.check_step(dt)?;
        self.reference.check_step(dt)
    }

    fn constraint(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        self.map.bounds(t)
    }
}
