//! Checks over continuous-time trajectories.
//!
//! [`check_trajectory`] runs `asmc_core::sim::run_continuous` with an observer that, at every
//! record instant, forms the [`FlowPoint`] (with `xdot` from the plant's vector field under the
//! evaluated command, via [`OutputRate`]) and hands it to the certificate. Besides the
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

use crate::certificate::{Certificate, ClaimReport, ClaimSink, ClaimSpec, FlowPoint};
use crate::plant::{BoxParams, OutputRate};
use asmc_core::sim::{run_continuous, BoxMonitor, ContinuousConfig, Integrator, Sample, Stop};
use asmc_core::{ControlError, FeedbackController, ParamError};
use serde::{Deserialize, Serialize};

/// Settings of a trajectory check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CheckConfig<const N: usize> {
    /// Horizon.
    pub t_end: f64,
    /// Spacing of the points at which claims are checked.
    pub record_dt: f64,
    /// Integrator.
    pub integrator: Integrator<f64>,
    /// The constraint box whose invariance is checked (and monitored: the run stops on exit).
    pub constraint: Option<BoxParams<N>>,
    /// A claimed bound on `||u||`.
    pub u_max: Option<f64>,
    /// Absolute tolerance of every inequality.
    pub atol: f64,
    /// Relative tolerance of every inequality.
    pub rtol: f64,
    /// Whether an exit from the box is confirmed by re-running with a tightened integrator
    /// (Dopri5, `rtol = 1e-10`, `atol = 1e-12`) before it is reported: a stiff approach to a
    /// wall can fool the step-size control at loose tolerances into an exit the exact flow does
    /// not make.
    pub confirm_exits: bool,
}

impl<const N: usize> CheckConfig<N> {
    /// `t_end`, claims every `record_dt`, Dopri5 (`rtol = 1e-7`, `atol = 1e-9`), inequality
    /// tolerances `atol = 1e-9`, `rtol = 1e-6`.
    pub fn new(t_end: f64, record_dt: f64) -> Self {
        Self {
            t_end,
            record_dt,
            integrator: Integrator::Dopri5 {
                rtol: 1e-7,
                atol: 1e-9,
                max_step: record_dt,
            },
            constraint: None,
            u_max: None,
            atol: 1e-9,
            rtol: 1e-6,
            confirm_exits: true,
        }
    }
    /// Checks (and monitors) invariance of `b`.
    pub fn with_constraint(mut self, b: BoxParams<N>) -> Self {
        self.constraint = Some(b);
        self
    }
    /// Sets the integrator.
    pub fn with_integrator(mut self, i: Integrator<f64>) -> Self {
        self.integrator = i;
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
}

impl TrajectoryReport {
    /// Whether every claim is established: none violated, none evaluated fewer times than its
    /// coverage demands ([`ClaimReport::holds`]); a claim that was never evaluated fails this
    /// unless its spec allows it.
    pub fn holds(&self) -> bool {
        self.claims.iter().all(|c| c.holds())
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
/// the certificate's claims and the generic ones. `Err` only for invalid settings, including a
/// certificate that checks a claim index outside its own claims ([`ClaimSink::check`]).
pub fn check_trajectory<const N: usize, P, C, K>(
    plant: &P,
    ctrl: &C,
    cert: &K,
    x0: P::State,
    cfg: &CheckConfig<N>,
) -> Result<TrajectoryReport, ParamError>
where
    P: OutputRate<N>,
    C: FeedbackController<f64, N>,
    K: Certificate<N, State = C::State>,
{
    let r = check_once(plant, ctrl, cert, x0.clone(), cfg)?;
    let exited = matches!(
        r.stop.as_str(),
        "constraint_violated" | "outside_constraint"
    );
    if exited && cfg.confirm_exits {
        let mut tight = *cfg;
        tight.integrator = Integrator::Dopri5 {
            rtol: 1e-10,
            atol: 1e-12,
            max_step: cfg.record_dt,
        };
        let mut r2 = check_once(plant, ctrl, cert, x0, &tight)?;
        r2.refined = true;
        return Ok(r2);
    }
    Ok(r)
}

fn check_once<const N: usize, P, C, K>(
    plant: &P,
    ctrl: &C,
    cert: &K,
    x0: P::State,
    cfg: &CheckConfig<N>,
) -> Result<TrajectoryReport, ParamError>
where
    P: OutputRate<N>,
    C: FeedbackController<f64, N>,
    K: Certificate<N, State = C::State>,
{
    let n_cert = cert.claims().len();
    let mut specs: Vec<ClaimSpec> = cert.claims().to_vec();
    // The index of each generic claim that is asserted; one that is not is not reported.
    let mut push = |spec: ClaimSpec| {
        specs.push(spec);
        specs.len() - 1
    };
    let i_invariance = cfg.constraint.is_some().then(|| push(GENERIC_CLAIMS[0]));
    let i_horizon = push(GENERIC_CLAIMS[1]);
    let i_control = cfg.u_max.is_some().then(|| push(GENERIC_CLAIMS[2]));
    let mut sink = ClaimSink::new(&specs, cfg.atol, cfg.rtol);
    let monitor = match &cfg.constraint {
        Some(b) => Some(BoxMonitor::new(b.delta1, b.delta2)?),
        None => None,
    };
    let ccfg = ContinuousConfig {
        t0: 0.0,
        t_end: cfg.t_end,
        record_dt: cfg.record_dt,
        integrator: cfg.integrator,
        monitor,
        budget: asmc_core::sim::WorkBudget::default(),
        event_tolerance: asmc_core::sim::DEFAULT_EVENT_TOLERANCE,
    };
    let mut memory: Option<K::Memory> = None;
    let mut u_sup: f64 = 0.0;
    let mut last_x = nalgebra::SVector::<f64, N>::zeros();
    let mut obs = |s: &Sample<'_, f64, N, P::State, C::State>| {
        let latched = plant.apply_command(s.t, s.plant, &s.eval.u);
        let xdot = plant.output_rate(s.t, &latched);
        let p = FlowPoint {
            t: s.t,
            x: s.x,
            xdot,
            eval: s.eval,
        };
        sink.at(s.t, &s.x);
        let mem = memory.get_or_insert_with(|| cert.start(&p));
        // The generic claims are closed to the certificate.
        sink.open_claims(n_cert);
        cert.check(&p, mem, &mut sink);
        sink.open_claims(usize::MAX);
        if let (Some(b), Some(i)) = (&cfg.constraint, i_invariance) {
            sink.check(i, 0.0, b.margin(&s.x));
        }
        let un = s.eval.u.norm();
        u_sup = u_sup.max(un);
        if let (Some(um), Some(i)) = (cfg.u_max, i_control) {
            sink.check(i, un, um);
        }
        last_x = s.x;
    };
    let out = run_continuous(plant, ctrl, &mut obs, x0, &ccfg)?;
    // An exit from the box stops the run: record the exit point's (negative) margin.
    if let (Some(b), Some(i)) = (&cfg.constraint, i_invariance) {
        let exit = match out.stop {
            Stop::ConstraintViolated {
                t,
                component,
                value,
                ..
            }
            | Stop::Controller(ControlError::OutsideConstraint {
                t,
                component,
                value,
                ..
            }) => Some((t, component, value)),
            _ => None,
        };
        if let Some((t, k, value)) = exit {
            let lam = b.delta2[k] - b.delta1[k];
            let m = (value - b.delta1[k]).min(b.delta2[k] - value) / lam;
            let mut x = last_x;
            x[k] = value;
            sink.at(t, &x);
            sink.check(i, 0.0, m.min(0.0));
        }
    }
    // Existence on the horizon is what the stop says, not a comparison of times.
    let completed = matches!(out.stop, Stop::Completed);
    let t_stop = if completed {
        cfg.t_end
    } else {
        out.stop.time().unwrap_or(out.t_end)
    };
    sink.at(t_stop, &last_x);
    sink.check_verdict(i_horizon, completed, cfg.t_end, t_stop)?;
    Ok(TrajectoryReport {
        claims: sink.finish()?,
        stop: out.stop.name().to_string(),
        stop_detail: out.stop.to_string(),
        t_reached: out.t_end,
        points: out.samples,
        steps: out.steps.accepted,
        u_sup,
        refined: false,
    })
}
