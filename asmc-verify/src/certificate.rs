//! Certificates: how a controller exposes its Lyapunov candidate and its theorem's claims.
//!
//! A certificate sees the closed loop at one point ([`FlowPoint`]: time, state, the exact
//! `xdot` of the plant's vector field under the evaluated command, and the controller's
//! evaluation with its state derivative) and states inequalities `lhs <= rhs` there through a
//! [`ClaimSink`]. The checker ([`crate::check`]) runs the trajectory and keeps, per claim, the
//! worst margin and where it occurred. A user verifying a new controller writes only a
//! certificate; [`Theorem1`] and [`Theorem2`] are the paper's, written the same way.

use asmc_core::{
    gain::LeakageGain,
    generator::{GeneratorState, TimeBaseGenerator},
    ConstraintMap, Controller, ControllerParams, ControllerState, Evaluation, Model, PiSurface,
    Saturation, SlidingSurface, UnitVector, ZeroReference,
};
use asmc_core::{BarrierGain, Reference};
use nalgebra::{DMatrix, SMatrix, SVector};
use serde::{Deserialize, Serialize};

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
        if i >= self.open {
            let e = ClaimIndexError {
                index: i,
                claims: self.open,
            };
            self.error.get_or_insert(e);
            return Err(e);
        }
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
        if i >= self.open {
            let e = ClaimIndexError {
                index: i,
                claims: self.open,
            };
            self.error.get_or_insert(e);
            return Err(e);
        }
        self.record(i, holds, lhs, rhs);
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
/// whose origin `zeta0` is constant: the exact rate of the sliding variable of a composed
/// [`Controller`] from the plant's `xdot`.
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

/// The smallest eigenvalue of a symmetric matrix.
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

/// The constants of Theorem 1 (with note 3's `q*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Theorem1Constants {
    /// `q* = alpha* + beta_hi/beta_lo - 1`.
    pub q_star: f64,
    /// `omega1 = min(lambda_min(Gamma), rho/2) / max(1/2, 1/(2 eta))`.
    pub omega1: f64,
    /// The chosen `0 < omega2 < omega1`.
    pub omega2: f64,
    /// `lambda_min(Gamma)`.
    pub lambda_min_gamma: f64,
    /// `eta`.
    pub eta: f64,
    /// `rho`.
    pub rho: f64,
    /// Boundary layer `eps`.
    pub eps: f64,
    /// `Theta = rho q*^2 / (2 (omega1 - omega2))`.
    pub theta: f64,
    /// The printed ultimate bound `varpi = sqrt(rho q*^2 / (omega1 - omega2))`.
    pub varpi: f64,
}

impl Theorem1Constants {
    /// From the gains and `q*`, with `omega2 = omega2_fraction * omega1`.
    pub fn new(
        lambda_min_gamma: f64,
        eta: f64,
        rho: f64,
        eps: f64,
        q_star: f64,
        omega2_fraction: f64,
    ) -> Self {
        let omega1 = lambda_min_gamma.min(rho / 2.0) / (0.5f64).max(1.0 / (2.0 * eta));
        let omega2 = omega2_fraction * omega1;
        let theta = rho * q_star * q_star / (2.0 * (omega1 - omega2));
        Self {
            q_star,
            omega1,
            omega2,
            lambda_min_gamma,
            eta,
            rho,
            eps,
            theta,
            varpi: (2.0 * theta).sqrt(),
        }
    }
}

/// The leakage law (9)/(19) as composed by `asmc_core::leakage_law`.
pub type Leakage<const N: usize, Mo, Ma> = Controller<
    Mo,
    Ma,
    PiSurface<f64, N>,
    ZeroReference,
    LeakageGain<f64>,
    Saturation<f64>,
    ControllerParams<f64, N>,
>;

/// Theorem 1's certificate for the leakage law (9) (logistic box) or (19) (identity):
/// `V = 0.5 sigma^T sigma + (Kbar - q*)^2/(2 eta)`,
/// `Vdot = sigma^T sigma_dot + (Kbar - q*) Kbar_dot / eta` evaluated exactly.
///
/// Claims (index: name):
/// 0 `T1.17.printed`: `Vdot <= -omega1 V + rho q*^2/2` everywhere, as printed;
/// 1 `T1.17.outside_layer`: the same where `||sigma|| >= eps` (what the proof shows, note 4);
/// 2 `T1.17.layer_exact`: `Vdot <= -omega1 V + rho q*^2/2 + Kbar h ||f|| max(0, ||sigma|| - ||sigma||^2/eps)` everywhere;
/// 3 `T1.17.layer_quarter`: the same with `Kbar h ||f|| eps/4` inside the layer;
/// 4 `T1.envelope.printed`: `V(t) <= V0 e^{-omega1 t} + rho q*^2 (1 - e^{-omega1 t})/(2 omega1)` (the comparison lemma on (17));
/// 5 `T1.ultimate.printed`: `||sigma|| <= varpi` for `t >= T = ln(V0/Theta)/omega2`;
/// 6 `T1.envelope.a_posteriori`: claim 4 with `c(t) = rho q*^2/2 + eps M(t)/4` in place
///   of `rho q*^2/2`, `M(t)` the largest `Kbar h ||f||` at this run's checked points `s <= t`
///   inside the layer;
/// 7 `T1.ultimate.a_posteriori`: `||sigma(t)|| <= sqrt(2 c(t)/(omega1 - omega2))` for
///   `t >= ln(V0 (omega1-omega2)/c(t))/omega2`.
///
/// Claims 6 and 7 are **trajectory-dependent (a posteriori) bounds**, flagged
/// [`ClaimSpec::is_a_posteriori`] and reported with [`ClaimReport::a_posteriori`]: their
/// constant is read off the trajectory they are checked on, so they are not Theorem 1's kind
/// of statement (a bound known before the run) and a pass is weaker evidence than a pass of
/// an a priori bound. They are what the comparison lemma gives on (17) with the layer term,
/// `Vdot <= -omega1 V + rho q*^2/2 + [||sigma|| < eps] Kbar h ||f|| eps/4` (claim 3), once the
/// forcing is bounded by its running maximum on `[0, t]`. No a priori replacement exists from
/// the case's parameters: inside the open box `h ||f||` is unbounded (`g = Psi_zeta^{-1}`
/// grows without bound at the walls, `Omega [chi]^mu` with `chi`, `h = max(alpha0, 1)` with
/// `alpha0`), and (11) only gives `Kbar(t) <= max(Kbar(0), sup_{s<=t} h ||f|| ||sigma|| / rho)`
/// (`Kbar' = eta (h ||f|| ||sigma|| - rho Kbar)` decreases whenever `Kbar` exceeds the
/// running sup over `rho`), which is itself trajectory-dependent through `h ||f||`. The
/// running maximum is taken over the checked (record) points, so between records it can
/// under-estimate the continuous-time sup: a failure of claim 6 or 7 may come from that
/// sampling, a pass cannot come from it being too large.
#[derive(Debug, Clone, Copy)]
pub struct Theorem1<'a, const N: usize, Mo, Ma> {
    law: &'a Leakage<N, Mo, Ma>,
    /// The constants.
    pub k: Theorem1Constants,
}

/// Theorem 1's claims.
pub const THEOREM1_CLAIMS: [ClaimSpec; 8] = [
    ClaimSpec::new(
        "T1.17.printed",
        "Vdot <= -omega1 V + rho q*^2/2 (eq. 17, everywhere)",
    ),
    ClaimSpec::new(
        "T1.17.outside_layer",
        "Vdot <= -omega1 V + rho q*^2/2 where ||sigma|| >= eps",
    ),
    ClaimSpec::new(
        "T1.17.layer_exact",
        "Vdot <= -omega1 V + rho q*^2/2 + Kbar h||f|| max(0, ||sigma|| - ||sigma||^2/eps)",
    ),
    ClaimSpec::new(
        "T1.17.layer_quarter",
        "Vdot <= -omega1 V + rho q*^2/2 + [||sigma|| < eps] Kbar h||f|| eps/4",
    ),
    ClaimSpec::new(
        "T1.envelope.printed",
        "V(t) <= V0 exp(-omega1 t) + rho q*^2 (1 - exp(-omega1 t))/(2 omega1)",
    )
    .bound(),
    ClaimSpec::new(
        "T1.ultimate.printed",
        "||sigma|| <= varpi = sqrt(rho q*^2/(omega1 - omega2)) for t >= ln(V0/Theta)/omega2",
    )
    .bound(),
    ClaimSpec::new(
        "T1.envelope.a_posteriori",
        "A POSTERIORI (trajectory-dependent): V(t) <= V0 exp(-omega1 t) + c(t) (1 - exp(-omega1 t))/omega1, \
         c(t) = rho q*^2/2 + eps M(t)/4, M(t) = max of Kbar h||f|| over this run's checked points s <= t with ||sigma(s)|| < eps",
    )
    .bound()
    .a_posteriori(),
    ClaimSpec::new(
        "T1.ultimate.a_posteriori",
        "A POSTERIORI (trajectory-dependent): ||sigma(t)|| <= sqrt(2 c(t)/(omega1 - omega2)) for t >= ln(V0 (omega1 - omega2)/c(t))/omega2, \
         c(t) as in T1.envelope.a_posteriori",
    )
    .bound()
    .a_posteriori(),
];

impl<'a, const N: usize, Mo, Ma> Theorem1<'a, N, Mo, Ma>
where
    Mo: Model<f64, N>,
    Ma: ConstraintMap<f64, N> + PerturbationScale,
{
    /// The certificate for `law` under the stated assumptions, with `omega2 = omega1/2`.
    pub fn new(law: &'a Leakage<N, Mo, Ma>, a: &crate::plant::Assumptions) -> Self {
        Self::with_omega2(law, a, 0.5)
    }
    /// The same with `omega2 = fraction * omega1`, `0 < fraction < 1`.
    pub fn with_omega2(
        law: &'a Leakage<N, Mo, Ma>,
        a: &crate::plant::Assumptions,
        fraction: f64,
    ) -> Self {
        let q = a.q_star(law.map().lambda_inv_norm());
        let k = Theorem1Constants::new(
            lambda_min(&law.params().gamma),
            law.gain().eta(),
            law.gain().rho(),
            law.switching().eps(),
            q,
            fraction,
        );
        Self { law, k }
    }
}

/// Theorem 1's per-trajectory memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Theorem1Memory {
    /// `V(0)`.
    pub v0: f64,
    /// `t0`.
    pub t0: f64,
    /// The largest `Kbar h ||f||` at the checked points so far inside the layer (the
    /// trajectory-dependent constant of claims 6 and 7).
    pub layer_gain_sup: f64,
}

type LeakState<const N: usize> = ControllerState<SVector<f64, N>, (), f64>;

impl<const N: usize, Mo, Ma> Certificate<N> for Theorem1<'_, N, Mo, Ma>
where
    Mo: Model<f64, N>,
    Ma: ConstraintMap<f64, N> + PerturbationScale,
{
    type State = LeakState<N>;
    type Memory = Theorem1Memory;

    fn claims(&self) -> &[ClaimSpec] {
        &THEOREM1_CLAIMS
    }

    fn lyapunov(&self, p: &FlowPoint<'_, N, Self::State>) -> f64 {
        let s = &p.eval.signals.sigma;
        let dk = p.eval.state.gain - self.k.q_star;
        0.5 * s.norm_squared() + dk * dk / (2.0 * self.k.eta)
    }

    fn lyapunov_rate(&self, p: &FlowPoint<'_, N, Self::State>) -> f64 {
        let g = &p.eval.signals;
        let sdot = sigma_rate(
            self.law.map(),
            self.law.surface(),
            p.t,
            &g.zeta,
            &g.chi,
            &p.xdot,
        );
        g.sigma.dot(&sdot)
            + (p.eval.state.gain - self.k.q_star) * p.eval.derivative.gain / self.k.eta
    }

    fn start(&self, p: &FlowPoint<'_, N, Self::State>) -> Theorem1Memory {
        Theorem1Memory {
            v0: self.lyapunov(p),
            t0: p.t,
            layer_gain_sup: 0.0,
        }
    }

    fn check(
        &self,
        p: &FlowPoint<'_, N, Self::State>,
        m: &mut Theorem1Memory,
        sink: &mut ClaimSink,
    ) {
        let k = &self.k;
        let g = &p.eval.signals;
        let v = self.lyapunov(p);
        let vdot = self.lyapunov_rate(p);
        let sn = g.sigma.norm();
        let kbar = p.eval.state.gain;
        let c0 = 0.5 * k.rho * k.q_star * k.q_star;
        let rhs = -k.omega1 * v + c0;
        let kh = kbar * g.h * g.f_norm;
        let inside = sn < k.eps;
        sink.check(0, vdot, rhs);
        if !inside {
            sink.check(1, vdot, rhs);
        }
        let exact = if inside {
            kh * (sn - sn * sn / k.eps)
        } else {
            0.0
        };
        sink.check(2, vdot, rhs + exact.max(0.0));
        let quarter = if inside { kh * k.eps / 4.0 } else { 0.0 };
        sink.check(3, vdot, rhs + quarter.max(0.0));

        let tau = p.t - m.t0;
        let decay = (-k.omega1 * tau).exp();
        // At tau = 0 the envelopes are equalities: not checked there.
        if tau > 0.0 {
            sink.check(4, v, m.v0 * decay + c0 * (1.0 - decay) / k.omega1);
        }
        let t_ult = if m.v0 > k.theta {
            (m.v0 / k.theta).ln() / k.omega2
        } else {
            0.0
        };
        if tau >= t_ult {
            sink.check(5, sn, k.varpi);
        }
        if inside {
            m.layer_gain_sup = m.layer_gain_sup.max(kh);
        }
        let c = c0 + k.eps * m.layer_gain_sup / 4.0;
        if tau > 0.0 {
            sink.check(6, v, m.v0 * decay + c * (1.0 - decay) / k.omega1);
        }
        let theta_c = c / (k.omega1 - k.omega2);
        let t_c = if m.v0 > theta_c {
            (m.v0 / theta_c).ln() / k.omega2
        } else {
            0.0
        };
        if tau >= t_c {
            sink.check(7, sn, (2.0 * theta_c).sqrt());
        }
    }
}

/// The barrier law (21) as composed in asmc-core: PI surface, time-base generator, barrier
/// gain, unit vector.
pub type Barrier<const N: usize, Mo, Ma> = Controller<
    Mo,
    Ma,
    PiSurface<f64, N>,
    TimeBaseGenerator<f64>,
    BarrierGain<f64>,
    UnitVector,
    ControllerParams<f64, N>,
>;

/// The constants of Theorem 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Theorem2Constants {
    /// The barrier `eps_t`.
    pub eps_t: f64,
    /// `varrho`.
    pub varrho: f64,
    /// `iota`.
    pub iota: f64,
    /// `Tc`.
    pub tc: f64,
    /// `q*` (note 3).
    pub q_star: f64,
}

/// Theorem 2's certificate for law (21): `W = 0.5 e^T e`, `Wdot = e^T (sigma_dot - kappa_dot)`.
///
/// Claims: 0 `T2.barrier`: `||e|| < eps_t` always (strict: a point with `||e|| = eps_t`
/// fails, no tolerance); 1 `T2.proof_bound`:
/// `||e|| <= eps_t q~/(varrho + q~)`, `q~ = max(p*, q*)`, `p* = sup p ||kappa||` (computed from
/// the generator along the run's own `kappa(0) = sigma(0)`); 2 `T2.27.note2`:
/// `||sigma|| <= eps_t + iota/(1+iota) ||sigma(0)||` for `t >= Tc` (note 2); 3 `T2.27.printed`:
/// the same with `varrho/(1+varrho)` as printed; 4 `T2.26`: `Wdot <= 0` where
/// `||e|| >= eps_t q~/(varrho + q~)`.
#[derive(Debug, Clone, Copy)]
pub struct Theorem2<'a, const N: usize, Mo, Ma> {
    law: &'a Barrier<N, Mo, Ma>,
    /// The constants.
    pub k: Theorem2Constants,
}

/// Theorem 2's claims.
pub const THEOREM2_CLAIMS: [ClaimSpec; 5] = [
    ClaimSpec::new(
        "T2.barrier",
        "||e|| < eps_t for all t (strict, zero tolerance)",
    )
    .bound()
    .strict(),
    ClaimSpec::new(
        "T2.proof_bound",
        "||e|| <= eps_t q~/(varrho + q~), q~ = max(p*, q*)",
    )
    .bound(),
    ClaimSpec::new(
        "T2.27.note2",
        "||sigma|| <= eps_t + iota/(1+iota) ||sigma(0)|| for t >= Tc",
    )
    .bound(),
    ClaimSpec::new(
        "T2.27.printed",
        "||sigma|| <= eps_t + varrho/(1+varrho) ||sigma(0)|| for t >= Tc (as printed)",
    )
    .bound(),
    ClaimSpec::new("T2.26", "Wdot <= 0 where ||e|| >= eps_t q~/(varrho + q~)"),
];

impl<'a, const N: usize, Mo, Ma> Theorem2<'a, N, Mo, Ma>
where
    Mo: Model<f64, N>,
    Ma: ConstraintMap<f64, N> + PerturbationScale,
{
    /// The certificate for `law` under the stated assumptions.
    pub fn new(law: &'a Barrier<N, Mo, Ma>, a: &crate::plant::Assumptions) -> Self {
        let k = Theorem2Constants {
            eps_t: law.gain().eps_t(),
            varrho: law.gain().varrho(),
            iota: law.reference().iota(),
            tc: law.reference().tc(),
            q_star: a.q_star(law.map().lambda_inv_norm()),
        };
        Self { law, k }
    }

    /// `p* = sup_t p(t) ||kappa(t)||` for `kappa(0) = kappa0`, by integrating the scalar
    /// generator `phi' = -p phi` (RK4, 4000 steps over `[0, horizon]`): valid for either form of `p`.
    pub fn p_star(&self, kappa0: f64, horizon: f64) -> f64 {
        let g = self.law.reference();
        let n = 4000;
        let h = horizon / n as f64;
        let mut phi = kappa0;
        let mut sup: f64 = 0.0;
        for i in 0..n {
            let t = i as f64 * h;
            sup = sup.max(g.p(t) * phi);
            let k1 = -g.p(t) * phi;
            let k2 = -g.p(t + h / 2.0) * (phi + h / 2.0 * k1);
            let k3 = -g.p(t + h / 2.0) * (phi + h / 2.0 * k2);
            let k4 = -g.p(t + h) * (phi + h * k3);
            phi += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        sup.max(g.p(horizon) * phi)
    }
}

/// Theorem 2's per-trajectory memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Theorem2Memory {
    /// `t0`.
    pub t0: f64,
    /// `||sigma(0)||`.
    pub sigma0: f64,
    /// `q~ = max(p*, q*)`.
    pub q_tilde: f64,
}

type BarState<const N: usize> = ControllerState<SVector<f64, N>, GeneratorState<f64, N>, ()>;

impl<const N: usize, Mo, Ma> Certificate<N> for Theorem2<'_, N, Mo, Ma>
where
    Mo: Model<f64, N>,
    Ma: ConstraintMap<f64, N> + PerturbationScale,
{
    type State = BarState<N>;
    type Memory = Theorem2Memory;

    fn claims(&self) -> &[ClaimSpec] {
        &THEOREM2_CLAIMS
    }
    fn lyapunov(&self, p: &FlowPoint<'_, N, Self::State>) -> f64 {
        0.5 * p.eval.signals.e.norm_squared()
    }
    fn lyapunov_rate(&self, p: &FlowPoint<'_, N, Self::State>) -> f64 {
        let g = &p.eval.signals;
        let sdot = sigma_rate(
            self.law.map(),
            self.law.surface(),
            p.t,
            &g.zeta,
            &g.chi,
            &p.xdot,
        );
        let kdot = self.law.reference().rate(p.t, &p.eval.state.reference);
        g.e.dot(&(sdot - kdot))
    }
    fn start(&self, p: &FlowPoint<'_, N, Self::State>) -> Theorem2Memory {
        let s0 = p.eval.signals.sigma.norm();
        let horizon = 2.0 * self.k.tc;
        let p_star = self.p_star(s0, horizon);
        Theorem2Memory {
            t0: p.t,
            sigma0: s0,
            q_tilde: p_star.max(self.k.q_star),
        }
    }
    fn check(
        &self,
        p: &FlowPoint<'_, N, Self::State>,
        m: &mut Theorem2Memory,
        sink: &mut ClaimSink,
    ) {
        let k = &self.k;
        let g = &p.eval.signals;
        let en = g.e.norm();
        sink.check(0, en, k.eps_t);
        let thr = k.eps_t * m.q_tilde / (k.varrho + m.q_tilde);
        sink.check(1, en, thr);
        if p.t - m.t0 >= k.tc {
            let sn = g.sigma.norm();
            sink.check(2, sn, k.eps_t + k.iota / (1.0 + k.iota) * m.sigma0);
            sink.check(3, sn, k.eps_t + k.varrho / (1.0 + k.varrho) * m.sigma0);
        }
        if en >= thr {
            sink.check(4, self.lyapunov_rate(p), 0.0);
        }
    }
}
