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
//! [`PerturbationScale`]); the paper's two certificates live in their own files and are
//! re-exported here: Theorem 1 for the leakage laws (9)/(19) (`theorem1.rs`: [`Theorem1`],
//! [`Theorem1Constants`], [`THEOREM1_CLAIMS`], [`Theorem1Memory`]; the law's type is
//! `asmc_core::LeakageLaw<f64, ..>`)
//! and Theorem 2 for the barrier law (21) (`theorem2.rs`: [`Theorem2`], [`Theorem2Constants`],
//! [`THEOREM2_CLAIMS`], [`Theorem2Memory`]; the law's type is `asmc_core::BarrierLaw<f64, ..>`).

use asmc_core::{ConstraintMap, Controller, Evaluation, SlidingSurface};
use nalgebra::{DMatrix, SMatrix, SVector};

mod claim;
mod sink;
mod theorem1;
mod theorem2;

pub use claim::{ClaimOutcome, ClaimReport, ClaimSpec, Coverage};
pub use sink::{ClaimIndexError, ClaimSink};
pub use theorem1::{Theorem1, Theorem1Constants, Theorem1Memory, THEOREM1_CLAIMS};
pub use theorem2::{Theorem2, Theorem2Constants, Theorem2Memory, THEOREM2_CLAIMS};

/// The closed loop at one instant.
#[derive(Debug)]
pub struct FlowPoint<'a, const N: usize, S> {
    /// Time.
    pub t: f64,
    /// The controlled state.
    pub x: SVector<f64, N>,
    /// `xdot` from the plant's vector field under the command `eval.u` (exact, not differenced).
    pub xdot: SVector<f64, N>,
    /// The controller's evaluation: command, signals, state in effect, state derivative.
    pub eval: &'a Evaluation<f64, N, S>,
}

/// A controller's Lyapunov candidate and its theorem's claims.
///
/// `State` is the controller's state type. `Memory` is what a certificate keeps along one
/// trajectory (the initial `V`, a running supremum); it is created at the first point by
/// [`Certificate::start`].
pub trait Certificate<const N: usize> {
    /// The controller's state.
    type State;
    /// Per-trajectory memory.
    type Memory;
    /// The claims, indexed as [`ClaimSink::check`] uses them.
    fn claims(&self) -> &[ClaimSpec];
    /// The Lyapunov candidate at a point.
    fn lyapunov(&self, p: &FlowPoint<'_, N, Self::State>) -> f64;
    /// Its time derivative along the closed-loop vector field at that point.
    fn lyapunov_rate(&self, p: &FlowPoint<'_, N, Self::State>) -> f64;
    /// Memory at the first point of a trajectory.
    fn start(&self, p: &FlowPoint<'_, N, Self::State>) -> Self::Memory;
    /// States the claims at a point.
    fn check(
        &self,
        p: &FlowPoint<'_, N, Self::State>,
        memory: &mut Self::Memory,
        sink: &mut ClaimSink,
    );
}

/// `sigma_dot = chi_dot + drift(chi)` with `chi_dot = J^{-1} (xdot - partial_t x)` for a map
/// whose origin `zeta0` is constant: the exact rate of the sliding variable (7) of a composed
/// [`Controller`] from the plant's `xdot`, through the map (4)/(5) `x = Xi(zeta, t)` with
/// diagonal Jacobian `J = partial_zeta Xi`.
pub fn sigma_rate<const N: usize, Ma, S>(
    map: &Ma,
    surface: &S,
    t: f64,
    zeta: &SVector<f64, N>,
    chi: &SVector<f64, N>,
    xdot: &SVector<f64, N>,
) -> SVector<f64, N>
where
    Ma: ConstraintMap<f64, N>,
    S: SlidingSurface<f64, N>,
{
    let j = map.jacobian(zeta, t);
    let zdot = (xdot - map.time_derivative(zeta, t)).component_div(&j);
    zdot + surface.drift(chi)
}

/// [`sigma_rate`] of a composed [`Controller`] at a flow point: the law's map and surface at
/// the point's `t`, `zeta`, `chi` and exact `xdot` (what both theorems' `Vdot`/`Wdot` need).
pub(crate) fn controller_sigma_rate<const N: usize, Mo, Ma, S, R, G, W, P, St>(
    law: &Controller<Mo, Ma, S, R, G, W, P>,
    p: &FlowPoint<'_, N, St>,
) -> SVector<f64, N>
where
    Ma: ConstraintMap<f64, N>,
    S: SlidingSurface<f64, N>,
{
    let g = &p.eval.signals;
    sigma_rate(law.map(), law.surface(), p.t, &g.zeta, &g.chi, &p.xdot)
}

/// The smallest eigenvalue of a symmetric matrix (`lambda_min(Gamma)` of Theorem 1's `omega1`).
pub fn lambda_min<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    let d = DMatrix::from_column_slice(N, N, m.as_slice());
    d.symmetric_eigenvalues().min()
}

/// How a map normalises the perturbation: `alpha* = ||Lambda^{-1}|| alpha_bar` for the
/// logistic box, `alpha_bar` for the identity (law (19)).
pub trait PerturbationScale {
    /// `||Lambda^{-1}||` (1 for a map without scaling).
    fn lambda_inv_norm(&self) -> f64;
}

impl<const N: usize> PerturbationScale for asmc_constraints::LogisticBox<f64, N> {
    fn lambda_inv_norm(&self) -> f64 {
        1.0 / self.lambda().min()
    }
}

impl PerturbationScale for asmc_constraints::IdentityMap {
    fn lambda_inv_norm(&self) -> f64 {
        1.0
    }
}
