//! Checks over continuous-time trajectories, in the controller's scalar (`f64`, or `f32`:
//! `CheckConfig<f32, N>`; claims are evaluated in `f64` from the `f32` signals).
//!
//! [`check_trajectory`] runs `asmc_core::sim::run_continuous` with an observer that, at every
//! record instant, forms the [`FlowPoint`](crate::certificate::FlowPoint) (with `xdot` from the plant's vector field under the
//! evaluated command, via [`Plant::output_rate`]: any plant that implements it, with no
//! newtype; one that does not is refused with [`CheckError::OutputRate`]) and hands it to
//! the certificate. Besides the
//! certificate's claims it checks, generically:
//!
//! - `invariance`: `delta1 < x(t) < delta2`, strictly and with zero tolerance: a point on a wall
//!   fails, and so does an exit by any amount (margin: the smallest distance to a wall relative
//!   to the box's width; a run stopped by the monitor or by the map contributes its exit point);
//!   only when a box is given ([`CheckConfig::constraint`]): without one it is not reported;
//! - `horizon`: the run completed (`Outcome::stop` is `Stop::Completed`: a solution exists on
//!   the whole horizon); decided by the stop, not by comparing times;
//! - `bounded_control`: `||u(t)|| <= u_max`, only when a `u_max` is given (a claim that is not
//!   asserted is not reported, so it cannot count as held); `sup ||u||` is always *recorded*
//!   ([`TrajectoryReport::u_sup`]) but is not a claim.
//!
//! The verdict is strict: [`TrajectoryReport::holds`] is `true` only when every reported claim
//! [`holds`](crate::certificate::ClaimReport::holds), i.e. was never violated *and* was
//! evaluated as often as its [`Coverage`](crate::certificate::Coverage) demands. A claim the
//! trajectory never evaluated fails it unless its spec is conditional with
//! `min_evaluations = 0` ([`ClaimSpec::conditional`]).
//!
//! A trajectory on which the integrator **forced** a step (Dopri5 at its smallest step took a
//! step that failed its error test, `StepStats::forced`) is not known to its tolerance after
//! the first forced step (`StepStats::first_forced_at`): it is never held. A counterexample
//! that does not rest on the inexact part still counts: a claim violated at or before the
//! first forced step, or a pointwise claim ([`ClaimSpec::is_pointwise`]: an inequality at the
//! evaluated state, such as the `Vdot` inequalities) violated anywhere, makes the verdict
//! [`Verdict::Failed`]; otherwise it is [`Verdict::Inconclusive`], and the strict check
//! [`TrajectoryReport::strict`] fails on it. The fixed-step RK4 has no error control and
//! never forces a step, so a run with it (as [`crate::sampled::check_sampled`]'s default) is
//! never inconclusive: its accuracy is the user's choice of `max_step`.

use crate::certificate::{Certificate, ClaimIndexError, ClaimReport, ClaimSpec};
use crate::claim_run::ClaimRun;
use crate::plant::BoxParams;
use asmc_core::real::{c, to_f64};
use asmc_core::sim::{run_continuous, BoxMonitor, ContinuousConfig, Integrator, Sample};
use asmc_core::{FeedbackController, OutputRateError, ParamError, Plant, Real};
use serde::{Deserialize, Serialize};

/// Why a check could not be run (not a claim's failure: that is in the report).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckError {
    /// Invalid settings (the horizon, the box, the integrator, ...).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A certificate checked a claim index outside its own claims.
    #[error(transparent)]
    ClaimIndex(#[from] ClaimIndexError),
    /// The plant cannot give the rate of its output, which the certificate's `Vdot` needs
    /// ([`Plant::output_rate`]; its default is [`OutputRateError::NotProvided`]).
    #[error("plant output rate at t = {t}: {source}")]
    OutputRate {
        /// The first time it was asked for.
        t: f64,
        /// Why it is not available.
        source: OutputRateError,
    },
}

/// The verdict on one trajectory.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Verdict {
    /// Every claim established, on a trajectory integrated within its tolerance.
    Held,
    /// Some claims not established (violated, or evaluated fewer times than their coverage
    /// demands), on a trajectory integrated within its tolerance; or, on a trajectory with
    /// forced steps, claims violated where the violation does not rest on the inexact part
    /// (at or before the first forced step, or a pointwise claim anywhere): only those are
    /// listed then.
    Failed {
        /// Their names.
        claims: Vec<String>,
    },
    /// The integrator forced `forced_steps` steps that failed its tolerance: the trajectory is
    /// not known to the stated accuracy, so neither a pass nor a failure is established (the
    /// report's claims still say what was observed on it). Tighter settings of the integrator
    /// (a smaller `max_step`, looser tolerances it can meet) give a conclusive run.
    Inconclusive {
        /// Steps taken although they failed the error test.
        forced_steps: usize,
        /// The claims not established on the inexact trajectory.
        failed: Vec<String>,
    },
}

impl core::fmt::Display for Verdict {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Verdict::Held => write!(f, "held"),
            Verdict::Failed { claims } => write!(f, "failed: {}", claims.join(", ")),
            Verdict::Inconclusive {
                forced_steps,
                failed,
            } => write!(
                f,
                "inconclusive: {forced_steps} integrator steps failed their tolerance (claims not established on it: {})",
                if failed.is_empty() { "none".to_string() } else { failed.join(", ") }
            ),
        }
    }
}

impl std::error::Error for Verdict {}

/// Settings of a trajectory check, for a controller and plant in the scalar `T` (`f64` unless
/// stated).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "T: Real + Serialize",
    deserialize = "T: Real + Deserialize<'de>"
))]
pub struct CheckConfig<T: Real, const N: usize> {
    /// Horizon.
    pub t_end: f64,
    /// Spacing of the points at which claims are checked.
    pub record_dt: f64,
    /// Integrator.
    pub integrator: Integrator<T>,
    /// The constraint box whose invariance is checked (and monitored: the run stops on exit).
    pub constraint: Option<BoxParams<N>>,
    /// A claimed bound on `||u||`.
    pub u_max: Option<f64>,
    /// Absolute tolerance of every inequality.
    pub atol: f64,
    /// Relative tolerance of every inequality.
    pub rtol: f64,
    /// Whether an exit from the box is confirmed by re-running with a tightened integrator
    /// (Dopri5, `rtol = 1e-10`, `atol = 1e-12`, `max_step = record_dt`; for `f32`, whose
    /// tolerances cannot go below the defaults `100 eps` and `10 eps`, the step is tightened
    /// instead: `max_step = record_dt/8`) before it is reported: a stiff approach to a wall can
    /// fool the step-size control at loose tolerances into an exit the exact flow does not make.
    pub confirm_exits: bool,
    /// Dopri5 with dense output ([`ContinuousConfig::dense_output`]): the claims' points are
    /// interpolated inside the integrator's steps instead of ending a step at each. `false`
    /// when absent from a file.
    #[serde(default)]
    pub dense_output: bool,
}

/// `max(v, k eps_T)`: a tolerance the scalar `T` can meet.
fn tolerance<T: Real>(v: f64, k: f64) -> T {
    c::<T>(v.max(k * to_f64(T::default_epsilon())))
}

/// Whether `T` is `f32`-like (its `eps` above `1e-10`).
fn is_single<T: Real>() -> bool {
    to_f64(T::default_epsilon()) > 1e-10
}

/// The inequality tolerances `(atol, rtol)` for claims on signals in the scalar `T`:
/// `(1e-9, 1e-6)` for `f64`, `(1e-5, 1e-4)` for `f32` (about `80 eps` and `800 eps`: the `f32`
/// signals carry about `1e-7` relative rounding, amplified by the claims' arithmetic).
pub(crate) fn claim_tolerances<T: Real>() -> (f64, f64) {
    if is_single::<T>() {
        (1e-5, 1e-4)
    } else {
        (1e-9, 1e-6)
    }
}

impl<T: Real, const N: usize> CheckConfig<T, N> {
    /// `t_end`, claims every `record_dt`, Dopri5 (`rtol = 1e-7`, `atol = 1e-9`; for `f32`
    /// `100 eps` and `10 eps`; `max_step = record_dt`) with dense output
    /// ([`dense_output`](Self::dense_output)), inequality tolerances by scalar: `atol = 1e-9`,
    /// `rtol = 1e-6` for `f64`, `1e-5` and `1e-4` for `f32`.
    ///
    /// ```
    /// use asmc_verify::check::CheckConfig;
    /// let cfg: CheckConfig<f64, 2> = CheckConfig::new(20.0, 0.02); // f64
    /// let cfg32 = CheckConfig::<f32, 2>::new(20.0, 0.02);
    /// assert!(cfg.confirm_exits && cfg32.confirm_exits);
    /// assert_eq!((cfg.atol, cfg.rtol, cfg32.atol, cfg32.rtol), (1e-9, 1e-6, 1e-5, 1e-4));
    /// ```
    pub fn new(t_end: f64, record_dt: f64) -> Self {
        let (atol, rtol) = claim_tolerances::<T>();
        Self {
            t_end,
            record_dt,
            integrator: Integrator::Dopri5 {
                rtol: tolerance(1e-7, 100.0),
                atol: tolerance(1e-9, 10.0),
                max_step: c::<T>(record_dt),
            },
            constraint: None,
            u_max: None,
            atol,
            rtol,
            confirm_exits: true,
            dense_output: true,
        }
    }
    /// Checks (and monitors) invariance of `b`.
    pub fn with_constraint(mut self, b: BoxParams<N>) -> Self {
        self.constraint = Some(b);
        self
    }
    /// Sets the integrator.
    pub fn with_integrator(mut self, i: Integrator<T>) -> Self {
        self.integrator = i;
        self
    }
    /// Sets [`dense_output`](Self::dense_output).
    pub fn with_dense_output(mut self, dense: bool) -> Self {
        self.dense_output = dense;
        self
    }
    /// Claims `||u|| <= u_max`.
    pub fn with_u_max(mut self, u_max: f64) -> Self {
        self.u_max = Some(u_max);
        self
    }
}

/// The generic claims the checker adds after the certificate's (`invariance` only when a box
/// is given, `bounded_control` only when a `u_max` is given).
pub const GENERIC_CLAIMS: [ClaimSpec; 3] = [
    ClaimSpec::new(
        "invariance",
        "delta1 < x(t) < delta2, strictly, zero tolerance (margin: distance to the nearest wall / box width; a point on a wall fails)",
    )
    .strict(),
    ClaimSpec::new(
        "horizon",
        "the run completed (stop = completed; margin: stop time - t_end)",
    ),
    ClaimSpec::new("bounded_control", "||u(t)|| <= u_max").bound(),
];

/// What one trajectory showed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryReport {
    /// Every claim, certificate's first, then [`GENERIC_CLAIMS`] in their order (`invariance`
    /// only when a box was given, `bounded_control` only when a `u_max` was given).
    pub claims: Vec<ClaimReport>,
    /// How the run ended (`Stop::name`).
    pub stop: String,
    /// The stop in words.
    pub stop_detail: String,
    /// The last time reached.
    pub t_reached: f64,
    /// Points checked.
    pub points: usize,
    /// Accepted integrator steps.
    pub steps: usize,
    /// `sup ||u||` along the run (recorded only: not a claim).
    pub u_sup: f64,
    /// Whether this is the re-run with a tightened integrator that confirmed (or refuted) an exit.
    pub refined: bool,
    /// Integrator steps taken although they failed the error test (`StepStats::forced`):
    /// non-zero makes the verdict [`Verdict::Inconclusive`] unless a counterexample does not
    /// rest on them (then [`Verdict::Failed`]).
    #[serde(default)]
    pub forced_steps: usize,
    /// The time at which the first forced step started (`StepStats::first_forced_at`).
    #[serde(default)]
    pub first_forced_at: Option<f64>,
}

impl TrajectoryReport {
    /// Whether the verdict is [`Verdict::Held`]: every claim established (none violated, none
    /// evaluated fewer times than its coverage demands, [`ClaimReport::holds`]) on a trajectory
    /// without forced integrator steps. A claim that was never evaluated fails this unless its
    /// spec allows it; an inconclusive trajectory is never held.
    pub fn holds(&self) -> bool {
        self.verdict() == Verdict::Held
    }
    /// Held, failed (with the claims), or inconclusive (forced integrator steps: a pass or a
    /// failure observed after the first forced step establishes nothing, but a violation at
    /// or before it, or of a pointwise claim, is a counterexample all the same: failed).
    pub fn verdict(&self) -> Verdict {
        let failed: Vec<String> = self.failed().into_iter().map(String::from).collect();
        if self.forced_steps > 0 {
            let exact_until = self.first_forced_at.unwrap_or(f64::NEG_INFINITY);
            let established: Vec<String> = self
                .claims
                .iter()
                .filter(|c| {
                    c.first_violation_t
                        .is_some_and(|t| c.pointwise || t <= exact_until)
                })
                .map(|c| c.name.clone())
                .collect();
            if established.is_empty() {
                Verdict::Inconclusive {
                    forced_steps: self.forced_steps,
                    failed,
                }
            } else {
                Verdict::Failed {
                    claims: established,
                }
            }
        } else if failed.is_empty() {
            Verdict::Held
        } else {
            Verdict::Failed { claims: failed }
        }
    }
    /// The strict check: `Ok` only when the verdict is [`Verdict::Held`]; otherwise the
    /// verdict (failed or inconclusive) as the error.
    pub fn strict(&self) -> Result<(), Verdict> {
        match self.verdict() {
            Verdict::Held => Ok(()),
            v => Err(v),
        }
    }
    /// The report of claim `name`.
    pub fn claim(&self, name: &str) -> Option<&ClaimReport> {
        self.claims.iter().find(|c| c.name == name)
    }
    /// The names of the claims that are not established ([`ClaimReport::holds`] is `false`):
    /// violated, or evaluated fewer times than their coverage demands (never, for an
    /// unconditional claim).
    pub fn failed(&self) -> Vec<&str> {
        self.claims
            .iter()
            .filter(|c| !c.holds())
            .map(|c| c.name.as_str())
            .collect()
    }
}

/// Runs the closed loop `plant` + `ctrl` from plant state `x0` in continuous time and checks
/// the certificate's claims and the generic ones. Any [`Plant`] that implements
/// [`Plant::output_rate`] is accepted as it is. `Err` only for invalid settings, a certificate
/// that checks a claim index outside its own claims ([`ClaimSink::check`](crate::certificate::ClaimSink::check)), or a plant without
/// an output rate ([`CheckError::OutputRate`]).
pub fn check_trajectory<const N: usize, T, P, C, K>(
    plant: &P,
    ctrl: &C,
    cert: &K,
    x0: P::State,
    cfg: &CheckConfig<T, N>,
) -> Result<TrajectoryReport, CheckError>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    K: Certificate<N, T, State = C::State>,
{
    let r = check_once(plant, ctrl, cert, x0.clone(), cfg)?;
    let exited = matches!(
        r.stop.as_str(),
        "constraint_violated" | "outside_constraint"
    );
    if exited && cfg.confirm_exits {
        let mut tight = *cfg;
        // In f32 the tolerances are at their floor already (the re-run would repeat the first
        // run): the step is tightened instead.
        let max_step = if is_single::<T>() {
            cfg.record_dt / 8.0
        } else {
            cfg.record_dt
        };
        tight.integrator = Integrator::Dopri5 {
            rtol: tolerance(1e-10, 100.0),
            atol: tolerance(1e-12, 10.0),
            max_step: c::<T>(max_step),
        };
        let mut r2 = check_once(plant, ctrl, cert, x0, &tight)?;
        r2.refined = true;
        return Ok(r2);
    }
    Ok(r)
}

fn check_once<const N: usize, T, P, C, K>(
    plant: &P,
    ctrl: &C,
    cert: &K,
    x0: P::State,
    cfg: &CheckConfig<T, N>,
) -> Result<TrajectoryReport, CheckError>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    K: Certificate<N, T, State = C::State>,
{
    let mut run = ClaimRun::new(cert, cfg.constraint.as_ref(), cfg.u_max, cfg.atol, cfg.rtol);
    let monitor = match &cfg.constraint {
        Some(b) => Some(BoxMonitor::new(b.delta1.map(c::<T>), b.delta2.map(c::<T>))?),
        None => None,
    };
    let ccfg = ContinuousConfig {
        t0: T::zero(),
        t_end: c::<T>(cfg.t_end),
        record_dt: c::<T>(cfg.record_dt),
        integrator: cfg.integrator,
        monitor,
        budget: asmc_core::sim::WorkBudget::default(),
        event_tolerance: c::<T>(asmc_core::sim::DEFAULT_EVENT_TOLERANCE),
        dense_output: cfg.dense_output,
    };
    let mut obs = |s: &Sample<'_, T, N, P::State, C::State>| run.observe(plant, cert, s);
    let out = run_continuous(plant, ctrl, &mut obs, x0, &ccfg)?;
    run.finish(&out, cfg.t_end)
}
