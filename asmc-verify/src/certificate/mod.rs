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
//! and their sink, and the shared helpers [`sigma_rate`], [`lambda_min`] and
//! [`PerturbationScale`]); the paper's two certificates live in their own files and are
//! re-exported here: Theorem 1 for the leakage laws (9)/(19) (`theorem1.rs`: [`Theorem1`],
//! [`Theorem1Constants`], [`THEOREM1_CLAIMS`], [`Theorem1Memory`], the law alias [`Leakage`])
//! and Theorem 2 for the barrier law (21) (`theorem2.rs`: [`Theorem2`], [`Theorem2Constants`],
//! [`THEOREM2_CLAIMS`], [`Theorem2Memory`], the law alias [`Barrier`]).

use asmc_core::{ConstraintMap, Controller, Evaluation, SlidingSurface};
use nalgebra::{DMatrix, SMatrix, SVector};
use serde::{Deserialize, Serialize};

mod theorem1;
mod theorem2;

pub use theorem1::{Leakage, Theorem1, Theorem1Constants, Theorem1Memory, THEOREM1_CLAIMS};
pub use theorem2::{Barrier, Theorem2, Theorem2Constants, Theorem2Memory, THEOREM2_CLAIMS};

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

/// A named claim.
///
/// Build one with [`ClaimSpec::new`] and the flags [`ClaimSpec::bound`], [`ClaimSpec::strict`]
/// and [`ClaimSpec::a_posteriori`] (all `const`, so a certificate's claims can be a `const` array).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClaimSpec {
    /// Short identifier.
    pub name: &'static str,
    /// The inequality in words.
    pub statement: &'static str,
    /// Whether it is a bound `0 <= lhs <= rhs` whose tightness `lhs/rhs` is meaningful.
    pub is_bound: bool,
    /// Whether the inequality is strict, `lhs < rhs`, checked with zero tolerance (a point
    /// with `lhs = rhs`, or `lhs` above `rhs` by any amount, fails). Otherwise `lhs <= rhs`
    /// within the sink's tolerances.
    pub is_strict: bool,
    /// Whether the claim's right-hand side is built from the same trajectory it is checked on
    /// (a trajectory-dependent, a posteriori bound) rather than stated before the run from the
    /// case's parameters. Such a claim is weaker than a theorem's a priori bound: it is
    /// reported as such ([`ClaimReport::a_posteriori`]).
    pub is_a_posteriori: bool,
}

impl ClaimSpec {
    /// A non-strict, a priori claim `lhs <= rhs` that is not a bound.
    pub const fn new(name: &'static str, statement: &'static str) -> Self {
        Self {
            name,
            statement,
            is_bound: false,
            is_strict: false,
            is_a_posteriori: false,
        }
    }
    /// Marks it a bound (tightness reported).
    pub const fn bound(mut self) -> Self {
        self.is_bound = true;
        self
    }
    /// Marks it strict: `lhs < rhs`, zero tolerance.
    pub const fn strict(mut self) -> Self {
        self.is_strict = true;
        self
    }
    /// Marks it trajectory-dependent (a posteriori).
    pub const fn a_posteriori(mut self) -> Self {
        self.is_a_posteriori = true;
        self
    }
}

/// Where a claim was worst on one trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimReport {
    /// Identifier.
    pub name: String,
    /// The inequality in words.
    pub statement: String,
    /// Whether the claim held at every point it applied: `lhs < rhs` exactly for a strict
    /// claim, `lhs <= rhs` within the checker's tolerance otherwise.
    pub holds: bool,
    /// Whether the claim is strict (`lhs < rhs`, zero tolerance).
    #[serde(default)]
    pub strict: bool,
    /// Whether the claim is a trajectory-dependent (a posteriori) bound: its right-hand side
    /// was built from the trajectory it was checked on ([`ClaimSpec::is_a_posteriori`]).
    #[serde(default)]
    pub a_posteriori: bool,
    /// Points at which it applied.
    pub evaluated: usize,
    /// Points at which it failed.
    pub violations: usize,
    /// The smallest `rhs - lhs` (negative: violated).
    #[serde(with = "nullable")]
    pub worst_margin: f64,
    /// Time of the worst margin.
    #[serde(with = "nullable")]
    pub worst_t: f64,
    /// State at the worst margin (every component).
    pub worst_x: Vec<f64>,
    /// `lhs` at the worst margin.
    #[serde(with = "nullable")]
    pub worst_lhs: f64,
    /// `rhs` at the worst margin.
    #[serde(with = "nullable")]
    pub worst_rhs: f64,
    /// For bounds: the largest `lhs/rhs` (observed worst over guaranteed), else `None`.
    pub tightness: Option<f64>,
}

/// Non-finite floats as JSON `null` (and back as NaN), so every report round-trips.
mod nullable {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// A check of a claim index the sink does not have (or may not be used at that point: the
/// checker's generic claims are closed to a certificate).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClaimIndexError {
    /// The index checked.
    pub index: usize,
    /// The number of claims open to the caller (valid indices are `0..claims`).
    pub claims: usize,
}

impl core::fmt::Display for ClaimIndexError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "claim index {} out of range: the certificate has {} claims (indices 0..{})",
            self.index, self.claims, self.claims
        )
    }
}

impl std::error::Error for ClaimIndexError {}

impl From<ClaimIndexError> for asmc_core::ParamError {
    fn from(e: ClaimIndexError) -> Self {
        asmc_core::ParamError::new(
            "claim index",
            e.index,
            format!("< {} (the certificate's number of claims)", e.claims),
        )
    }
}

/// Accumulates claims along a trajectory.
///
/// The state of the current point is kept whole (a `Vec`, reused: it allocates only when the
/// first point is set), so a report's `worst_x` replays for any `N`.
#[derive(Debug, Clone)]
pub struct ClaimSink {
    reports: Vec<ClaimReport>,
    bound: Vec<bool>,
    strict: Vec<bool>,
    atol: f64,
    rtol: f64,
    t: f64,
    x: Vec<f64>,
    open: usize,
    error: Option<ClaimIndexError>,
}

impl ClaimSink {
    /// A sink for the given claims; a point fails a non-strict claim when
    /// `rhs - lhs < -(atol + rtol max(|lhs|, |rhs|))`, a strict claim when `rhs - lhs <= 0`
    /// (or NaN).
    pub fn new(specs: &[ClaimSpec], atol: f64, rtol: f64) -> Self {
        Self {
            reports: specs
                .iter()
                .map(|s| ClaimReport {
                    name: s.name.to_string(),
                    statement: s.statement.to_string(),
                    holds: true,
                    strict: s.is_strict,
                    a_posteriori: s.is_a_posteriori,
                    evaluated: 0,
                    violations: 0,
                    worst_margin: f64::INFINITY,
                    worst_t: f64::NAN,
                    worst_x: Vec::new(),
                    worst_lhs: f64::NAN,
                    worst_rhs: f64::NAN,
                    tightness: None,
                })
                .collect(),
            bound: specs.iter().map(|s| s.is_bound).collect(),
            strict: specs.iter().map(|s| s.is_strict).collect(),
            atol,
            rtol,
            t: 0.0,
            x: Vec::new(),
            open: specs.len(),
            error: None,
        }
    }
    /// Sets the point the next checks refer to.
    pub fn at<const N: usize>(&mut self, t: f64, x: &SVector<f64, N>) {
        self.t = t;
        self.x.clear();
        self.x.extend_from_slice(x.as_slice());
    }
    /// Restricts checks to the claims `0..n` (the checker closes its generic claims to a
    /// certificate this way); `n` is capped at the number of claims.
    pub fn open_claims(&mut self, n: usize) {
        self.open = n.min(self.reports.len());
    }
    /// Checks claim `i` at the current point: `lhs <= rhs` (within tolerance), or `lhs < rhs`
    /// exactly for a strict claim. An index outside the open claims is not checked: it is
    /// recorded (the first one is kept, [`ClaimSink::error`]) and [`ClaimSink::finish`]
    /// returns it as an error; [`ClaimSink::try_check`] returns it at once.
    pub fn check(&mut self, i: usize, lhs: f64, rhs: f64) {
        // The error is recorded by `try_check`.
        let _ = self.try_check(i, lhs, rhs);
    }
    /// [`ClaimSink::check`], returning the error for an index outside the open claims (which is
    /// also recorded).
    pub fn try_check(&mut self, i: usize, lhs: f64, rhs: f64) -> Result<(), ClaimIndexError> {
        self.open_index(i)?;
        let margin = rhs - lhs;
        let ok = if self.strict[i] {
            margin > 0.0
        } else {
            let tol = self.atol + self.rtol * lhs.abs().max(rhs.abs());
            margin >= -tol
        };
        self.record(i, ok, lhs, rhs);
        Ok(())
    }
    /// Records claim `i` with the verdict decided by the caller (for claims such as
    /// `horizon`, whose truth is not the sign of `rhs - lhs`); `lhs`, `rhs` and the margin
    /// `rhs - lhs` are reported as for [`ClaimSink::check`].
    pub fn check_verdict(
        &mut self,
        i: usize,
        holds: bool,
        lhs: f64,
        rhs: f64,
    ) -> Result<(), ClaimIndexError> {
        self.open_index(i)?;
        self.record(i, holds, lhs, rhs);
        Ok(())
    }
    /// `Ok` if claim `i` is open; otherwise records (the first) and returns the error.
    fn open_index(&mut self, i: usize) -> Result<(), ClaimIndexError> {
        if i >= self.open {
            let e = ClaimIndexError {
                index: i,
                claims: self.open,
            };
            self.error.get_or_insert(e);
            return Err(e);
        }
        Ok(())
    }
    fn record(&mut self, i: usize, ok: bool, lhs: f64, rhs: f64) {
        let r = &mut self.reports[i];
        r.evaluated += 1;
        let margin = rhs - lhs;
        if !ok {
            r.holds = false;
            r.violations += 1;
        }
        if self.bound[i] && rhs > 0.0 && lhs >= 0.0 {
            let q = lhs / rhs;
            r.tightness = Some(r.tightness.map_or(q, |o: f64| o.max(q)));
        }
        // NaN margins count as the worst.
        if !(margin >= r.worst_margin) {
            r.worst_margin = if margin.is_nan() {
                f64::NEG_INFINITY
            } else {
                margin
            };
            r.worst_t = self.t;
            r.worst_x.clear();
            r.worst_x.extend_from_slice(&self.x);
            r.worst_lhs = lhs;
            r.worst_rhs = rhs;
        }
    }
    /// The first out-of-range check, if any.
    pub fn error(&self) -> Option<ClaimIndexError> {
        self.error
    }
    /// The reports, or the first out-of-range check.
    pub fn finish(self) -> Result<Vec<ClaimReport>, ClaimIndexError> {
        match self.error {
            Some(e) => Err(e),
            None => Ok(self.reports),
        }
    }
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
