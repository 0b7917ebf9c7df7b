//! Certificates: how a controller exposes its Lyapunov candidate and its theorem's claims.
//!
//! A certificate sees the closed loop at one point ([`FlowPoint`]: time, state, the exact
//! `xdot` of the plant's vector field under the evaluated command, and the controller's
//! evaluation with its state derivative) and states inequalities `lhs <= rhs` there through a
//! [`ClaimSink`]. The checker ([`crate::check`]) runs the trajectory and keeps, per claim, the
//! worst margin and where it occurred. A user verifying a new controller writes only a
//! certificate; [`Theorem1`] and [`Theorem2`] are the paper's, written the same way.
//!
//! This module holds the framework every certificate uses (the [`Certificate`] trait, claims
//! in `claim.rs` and their sink in `sink.rs`: [`ClaimSpec`] with its [`Coverage`], the three-valued
//! [`ClaimOutcome`] in every [`ClaimReport`], [`ClaimSink`]; and the shared helpers [`sigma_rate`], [`lambda_min`] and
//! [`PerturbationScale`]; the paper's claims as [`PaperClaim`] in `claims.rs`); the paper's two certificates live in their own files and are
//! re-exported here (and the per-channel leakage certificate of PLASMC's optic-flow stage,
//! `per_channel.rs`: [`PerChannelLeakage`], [`PER_CHANNEL_CLAIMS`]): Theorem 1 for the leakage laws (9)/(19) (`theorem1.rs`: [`Theorem1`],
//! [`Theorem1Constants`], [`THEOREM1_CLAIMS`], [`Theorem1Memory`], [`LeakageComposition`]; the
//! stock law's type is `asmc_core::LeakageLaw<f64, ..>`)
//! and Theorem 2 for the barrier law (21) (`theorem2.rs`: [`Theorem2`], [`Theorem2Constants`],
//! [`THEOREM2_CLAIMS`], [`Theorem2Memory`], [`BarrierComposition`]; the stock law's type is
//! `asmc_core::BarrierLaw<f64, ..>`).

use asmc_core::real::to_f64;
use asmc_core::{
    validate, ConstraintMap, Controller, ControllerParams, Evaluation, InputMap, InputScaling,
    ParamError, Real, SlidingSurface,
};
use nalgebra::{DMatrix, SMatrix, SVector};

mod claim;
mod claims;
mod per_channel;
mod sink;
mod theorem1;
mod theorem2;

pub use claim::{ClaimOutcome, ClaimReport, ClaimSpec, Coverage};
pub use claims::{ClaimForm, PaperClaim};
pub use per_channel::{
    PerChannelAssumptions, PerChannelComposition, PerChannelConstants, PerChannelLeakage,
    PerChannelMemory, PerChannelState, PER_CHANNEL_CLAIMS,
};
pub use sink::{ClaimIndexError, ClaimSink};
pub use theorem1::{
    LeakageComposition, Theorem1, Theorem1Constants, Theorem1Memory, THEOREM1_CLAIMS,
};
pub use theorem2::{
    BarrierComposition, Theorem2, Theorem2Constants, Theorem2Memory, THEOREM2_CLAIMS,
};

/// The closed loop at one instant, in the controller's scalar `T` (`f64` by default; `f32`
/// for a deployed single-precision controller checked by [`crate::sampled::check_sampled`]).
#[derive(Debug)]
pub struct FlowPoint<'a, const N: usize, S, T: Real = f64> {
    /// Time.
    pub t: T,
    /// The controlled state.
    pub x: SVector<T, N>,
    /// `xdot` from the plant's vector field under the command `eval.u` (exact, not differenced:
    /// [`asmc_core::Plant::output_rate`]).
    pub xdot: SVector<T, N>,
    /// The controller's evaluation: command, signals, state in effect, state derivative.
    pub eval: &'a Evaluation<T, N, S>,
}

/// A controller's Lyapunov candidate and its theorem's claims, for a controller in the
/// scalar `T` (`f64` unless stated).
///
/// `State` is the controller's state type. `Memory` is what a certificate keeps along one
/// trajectory (the initial `V`, a running supremum); it is created at the first point by
/// [`Certificate::start`]. Values handed to the [`ClaimSink`] are `f64` whatever `T` is: a
/// certificate of an `f32` controller evaluates its inequalities in `f64` from the `f32`
/// signals (the paper's certificates do, through [`asmc_core::real::to_f64`]).
pub trait Certificate<const N: usize, T: Real = f64> {
    /// The controller's state.
    type State;
    /// Per-trajectory memory.
    type Memory;
    /// The claims, indexed as [`ClaimSink::check`] uses them.
    fn claims(&self) -> &[ClaimSpec];
    /// The Lyapunov candidate at a point.
    fn lyapunov(&self, p: &FlowPoint<'_, N, Self::State, T>) -> f64;
    /// Its time derivative along the closed-loop vector field at that point.
    fn lyapunov_rate(&self, p: &FlowPoint<'_, N, Self::State, T>) -> f64;
    /// Memory at the first point of a trajectory.
    fn start(&self, p: &FlowPoint<'_, N, Self::State, T>) -> Self::Memory;
    /// States the claims at a point.
    fn check(
        &self,
        p: &FlowPoint<'_, N, Self::State, T>,
        memory: &mut Self::Memory,
        sink: &mut ClaimSink,
    );
}

/// `sigma_dot = chi_dot + drift(chi)` with `chi_dot = J^{-1} (xdot - partial_t x)` for a map
/// whose origin `zeta0` is constant: the exact rate of the sliding variable (7) of a composed
/// [`Controller`] from the plant's `xdot`, through the map (4)/(5) `x = Xi(zeta, t)` with
/// diagonal Jacobian `J = partial_zeta Xi`.
pub fn sigma_rate<T: Real, const N: usize, Ma, S>(
    map: &Ma,
    surface: &S,
    t: T,
    zeta: &SVector<T, N>,
    chi: &SVector<T, N>,
    xdot: &SVector<T, N>,
) -> SVector<T, N>
where
    Ma: ConstraintMap<T, N>,
    S: SlidingSurface<T, N>,
{
    let j = map.jacobian(zeta, t);
    let zdot = (xdot - map.time_derivative(zeta, t)).component_div(&j);
    zdot + surface.drift(chi)
}

/// [`sigma_rate`] of a composed [`Controller`] at a flow point: the law's map and surface at
/// the point's `t`, `zeta`, `chi` and exact `xdot` (what both theorems' `Vdot`/`Wdot` need),
/// in `f64`.
pub(crate) fn controller_sigma_rate<T: Real, const N: usize, Mo, Ma, S, R, G, W, P, St>(
    law: &Controller<Mo, Ma, S, R, G, W, P>,
    p: &FlowPoint<'_, N, St, T>,
) -> SVector<f64, N>
where
    Ma: ConstraintMap<T, N>,
    S: SlidingSurface<T, N>,
{
    let g = &p.eval.signals;
    sigma_rate(law.map(), law.surface(), p.t, &g.zeta, &g.chi, &p.xdot).map(to_f64)
}

/// The smallest eigenvalue of a symmetric matrix (`lambda_min(Gamma)` of Theorem 1's `omega1`),
/// in `f64`.
pub fn lambda_min<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> f64 {
    let m = m.map(to_f64);
    let d = DMatrix::from_column_slice(N, N, m.as_slice());
    d.symmetric_eigenvalues().min()
}

/// How a map normalises the perturbation, the scale factor `s` in `alpha* = s alpha_bar`
/// (reading 3's `q* = alpha* + beta_hi/beta_lo - 1`).
///
/// The contract it meets with the map's [`ConstraintMap::uncertainty_gain`] `g`: the `zeta`
/// dynamics carry the perturbation as `J^{-1} alpha = g (D alpha)` with `D` diagonal and
/// `||D|| <= s`, that is `1/|J_k(zeta, t) g_k(zeta, t)| <= s` for every channel, `zeta` and
/// `t`. For the logistic box `J g = Lambda`, so `s = ||Lambda^{-1}|| = 1/min lambda`; for the
/// identity `s = 1`; for a funnel `J g = a(t) + b(t) >= (c_lo + c_up) rho_inf`. A scale that
/// is too small makes `q*` too small and the certificate's claims false; it is checked by
/// [`crate::conformance::check_map`].
pub trait PerturbationScale {
    /// The scale `s` (`||Lambda^{-1}||` for the logistic box, 1 for a map without scaling).
    fn perturbation_scale(&self) -> f64;
}

impl<T: Real, const N: usize> PerturbationScale for asmc_constraints::LogisticBox<T, N> {
    fn perturbation_scale(&self) -> f64 {
        1.0 / to_f64(self.lambda().min())
    }
}

impl PerturbationScale for asmc_constraints::IdentityMap {
    fn perturbation_scale(&self) -> f64 {
        1.0
    }
}

impl<T: Real, const N: usize> PerturbationScale for asmc_constraints::FunnelMap<T, N> {
    /// `1/min_k ((c_lo_k + c_up_k) rho_inf)`: the funnel's width `a + b` never falls below it.
    fn perturbation_scale(&self) -> f64 {
        let width = (self.lower_scale() + self.upper_scale()).min() * self.rho_inf();
        1.0 / to_f64(width)
    }
}

impl<T: Real, const N: usize> PerturbationScale for asmc_constraints::ChannelFunnel<T, N> {
    /// `1/min_k (2 min(p0_k, pinf_k))`: `J_k g_k = 2 p_k(t)` and `p_k(t)` moves monotonically
    /// from `p0_k` to `pinf_k` (either [`BarrierForm`](asmc_constraints::BarrierForm)).
    fn perturbation_scale(&self) -> f64 {
        let floor = self.p0().inf(&self.p_inf()).min();
        1.0 / (2.0 * to_f64(floor))
    }
}

impl<M: PerturbationScale + ?Sized> PerturbationScale for &M {
    fn perturbation_scale(&self) -> f64 {
        (**self).perturbation_scale()
    }
}

/// What both theorems assume of a composition and of the stated [`Assumptions`], checked by
/// their constructors: the command `u = beta_lo^{-1} Phi^{-1} J v` (scaling
/// [`InputScaling::InverseBetaLo`], input map [`InputMap::Jacobian`]: the proofs' `zeta`
/// dynamics), `alpha_bar >= 0`, `0 < beta_lo <= beta_hi`, and `beta_lo` no smaller than the
/// model's (the controller divides by the model's `beta_lo`, so `beta/beta_lo_model >= 1`
/// needs every admissible `beta` above it).
///
/// [`Assumptions`]: crate::plant::Assumptions
pub(crate) fn check_composition<T: Real, const N: usize>(
    params: &ControllerParams<T, N>,
    model_beta_lo: T,
    a: &crate::plant::Assumptions,
) -> Result<(), ParamError> {
    if params.scaling != InputScaling::InverseBetaLo {
        return Err(ParamError::new(
            "scaling",
            format_args!("{:?}", params.scaling),
            "InverseBetaLo (the theorems' u = beta_lo^-1 Phi^-1 J v)",
        ));
    }
    if params.input_map != InputMap::Jacobian {
        return Err(ParamError::new(
            "input_map",
            format_args!("{:?}", params.input_map),
            "Jacobian (the theorems' J v)",
        ));
    }
    validate::non_negative("alpha_bar", a.alpha_bar)?;
    validate::positive("beta_lo", a.beta_lo)?;
    validate::finite("beta_hi", a.beta_hi)?;
    if !(a.beta_hi >= a.beta_lo) {
        return Err(ParamError::new(
            "beta_hi",
            a.beta_hi,
            format_args!(">= beta_lo = {}", a.beta_lo),
        ));
    }
    // Compared in the controller's scalar: an f32 model's 0.6 is the f32 rounding of 0.6.
    if !(asmc_core::real::c::<T>(a.beta_lo) >= model_beta_lo) {
        return Err(ParamError::new(
            "beta_lo",
            a.beta_lo,
            format_args!(">= the model's beta_lo = {}", to_f64(model_beta_lo)),
        ));
    }
    Ok(())
}
