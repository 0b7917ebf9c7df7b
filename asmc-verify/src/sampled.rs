//! Sampled-data verification: the loop as deployed, a zero-order-hold controller at rate `fs`
//! whose states advance by one forward-Euler step per sample (`asmc_core::sim::run_sampled`
//! with `ControllerUpdate::ForwardEuler`), in the controller's own scalar (`f32` or `f64`), on
//! any plant.
//!
//! - [`check_sampled`]: what is evaluated, and where:
//!   - at every sample `t_k` (with `xdot` from the plant's vector field under the command just
//!     latched, [`Plant::output_rate`]): the certificate's pointwise claims (for [`Theorem1`],
//!     the `Vdot` inequalities (17)), the box (`invariance`) and the control bound;
//!     the envelope claims at every sample after the first (at `t0` they are identities), and
//!     the conditional claims only at the samples where their condition holds (the ultimate
//!     bounds from their ultimate time on, `T1.17.outside_layer` outside the layer): a run may
//!     evaluate them at few samples or none, which their coverage allows;
//!   - between samples, **only the box**: at the end of every integrator sub-step of each hold
//!     (RK4, 8 per hold by default), not continuously: an exit and return within one sub-step
//!     is not seen. An exit stops the run there and fails `invariance`;
//!   - at the end, the horizon (the run completed).
//!
//!   Nothing of the certificate is evaluated between samples, so a pass says the claims held
//!   at the samples, not along the continuous plant between them (the deployed controller
//!   computes nothing there; its command and state are held).
//!
//! [`Theorem1`]: crate::Theorem1
//! - [`sampled_band`]: the quasi-sliding band `sup_{t >= t_settle} ||sigma(t_k)||` of a run,
//!   which shrinks with the sampling period, and [`fit_power`] for its log-log slope.

use crate::certificate::Certificate;
use crate::check::{CheckError, TrajectoryReport};
use crate::claim_run::ClaimRun;
use crate::plant::BoxParams;
use asmc_core::real::{c, to_f64};
use asmc_core::sim::{
    run_sampled, BoxMonitor, ControllerUpdate, Integrator, Sample, SampledConfig,
};
use asmc_core::{FeedbackController, ParamError, PerfectSensor, Plant, Real};
use serde::{Deserialize, Serialize};

/// Settings of a sampled-data check ([`check_sampled`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledCheckConfig<T: Real, const N: usize> {
    /// Horizon (s).
    pub t_end: f64,
    /// Sampling rate `fs` (Hz).
    pub fs: f64,
    /// The plant's integrator over each hold (RK4 with 8 steps per hold by default); the box
    /// is monitored after each of its steps.
    pub integrator: Integrator<T>,
    /// How the controller's states advance: forward Euler per sample (the deployed update,
    /// the default) or integrated with the plant over each hold.
    pub update: ControllerUpdate,
    /// The box whose invariance is checked at samples and between them.
    pub constraint: Option<BoxParams<N>>,
    /// A claimed bound on `||u||`.
    pub u_max: Option<f64>,
    /// Absolute tolerance of every inequality.
    pub atol: f64,
    /// Relative tolerance of every inequality.
    pub rtol: f64,
}

impl<T: Real, const N: usize> SampledCheckConfig<T, N> {
    /// `t_end` at `fs` Hz, forward-Euler controller states, RK4 with 8 steps per hold, no box,
    /// inequality tolerances by scalar: `atol = 1e-9`, `rtol = 1e-6` for `f64`, `1e-5` and
    /// `1e-4` for `f32` (its signals carry about `1e-7` relative rounding).
    ///
    /// ```
    /// use asmc_verify::sampled::SampledCheckConfig;
    /// let cfg = SampledCheckConfig::<f32, 3>::new(20.0, 100.0);
    /// assert_eq!((cfg.fs, cfg.atol, cfg.rtol), (100.0, 1e-5, 1e-4));
    /// ```
    pub fn new(t_end: f64, fs: f64) -> Self {
        let (atol, rtol) = crate::check::claim_tolerances::<T>();
        Self {
            t_end,
            fs,
            integrator: Integrator::Rk4 {
                max_step: c::<T>(1.0 / (8.0 * fs)),
            },
            update: ControllerUpdate::ForwardEuler,
            constraint: None,
            u_max: None,
            atol,
            rtol,
        }
    }
    /// Checks invariance of `b` at every sample and between samples.
    pub fn with_constraint(mut self, b: BoxParams<N>) -> Self {
        self.constraint = Some(b);
        self
    }
    /// Claims `||u|| <= u_max`.
    pub fn with_u_max(mut self, u_max: f64) -> Self {
        self.u_max = Some(u_max);
        self
    }
    /// Sets the inequality tolerances.
    pub fn with_tolerances(mut self, atol: f64, rtol: f64) -> Self {
        self.atol = atol;
        self.rtol = rtol;
        self
    }
}

fn monitor<T: Real, const N: usize>(b: &BoxParams<N>) -> Result<BoxMonitor<T, N>, ParamError> {
    BoxMonitor::new(b.delta1.map(c::<T>), b.delta2.map(c::<T>))
}

/// Runs the deployed sampled loop (`plant` from state `x0`, `ctrl` at `cfg.fs` with a perfect
/// sensor) and checks `cert`'s claims at the samples (each where it applies), the generic
/// claims at every sample, and the box alone at the integrator's sub-steps between samples;
/// see the [module docs](self). Any scalar, any plant that
/// implements [`Plant::output_rate`]. The report's `points` are the samples taken.
pub fn check_sampled<T, const N: usize, P, C, K>(
    plant: &P,
    ctrl: &C,
    cert: &K,
    x0: P::State,
    cfg: &SampledCheckConfig<T, N>,
) -> Result<TrajectoryReport, CheckError>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
    K: Certificate<N, T, State = C::State>,
{
    let mut run = ClaimRun::new(cert, cfg.constraint.as_ref(), cfg.u_max, cfg.atol, cfg.rtol);
    let mut scfg = SampledConfig::new(c::<T>(cfg.t_end), c::<T>(cfg.fs))?;
    scfg.integrator = cfg.integrator;
    scfg.update = cfg.update;
    scfg.monitor = cfg.constraint.as_ref().map(monitor).transpose()?;
    let mut obs = |s: &Sample<'_, T, N, P::State, C::State>| run.observe(plant, cert, s);
    let out = run_sampled(plant, ctrl, &mut PerfectSensor, &mut obs, x0, &scfg)?;
    run.finish(&out, cfg.t_end)
}

/// The band of one sampled run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandPoint {
    /// Sampling rate (Hz).
    pub fs: f64,
    /// `sup ||sigma(t_k)||` over samples with `t_k >= t_settle`.
    pub band: f64,
    /// The smallest relative distance of `x(t_k)` to a wall over the run.
    pub min_box_margin: f64,
    /// Whether the run completed (no exit from the box, no controller error).
    pub completed: bool,
    /// How it ended.
    pub stop: String,
}

/// Runs `ctrl` at `fs` Hz (forward-Euler controller states, RK4 with 4 steps per hold) over
/// any `plant` from its state `x0` until `t_end`, monitoring the box, and measures the band
/// after `t_settle`; in the controller's scalar `T`.
#[allow(clippy::too_many_arguments)]
pub fn sampled_band<T, const N: usize, P, C>(
    plant: &P,
    ctrl: &C,
    bx: &BoxParams<N>,
    x0: P::State,
    fs: f64,
    t_end: f64,
    t_settle: f64,
) -> Result<BandPoint, ParamError>
where
    T: Real,
    P: Plant<T, N>,
    C: FeedbackController<T, N>,
{
    let mut cfg = SampledConfig::new(c::<T>(t_end), c::<T>(fs))?;
    cfg.integrator = Integrator::Rk4 {
        max_step: c::<T>(1.0 / (4.0 * fs)),
    };
    cfg.monitor = Some(monitor(bx)?);
    let mut band: f64 = 0.0;
    let mut margin = f64::INFINITY;
    let mut obs = |s: &Sample<'_, T, N, P::State, C::State>| {
        margin = margin.min(bx.margin(&s.x.map(to_f64)));
        if to_f64(s.t) >= t_settle {
            band = band.max(to_f64(s.eval.signals.sigma.norm()));
        }
    };
    let out = run_sampled(plant, ctrl, &mut PerfectSensor, &mut obs, x0, &cfg)?;
    Ok(BandPoint {
        fs,
        band,
        min_box_margin: margin,
        completed: matches!(out.stop, asmc_core::sim::Stop::Completed),
        stop: out.stop.to_string(),
    })
}

/// A least-squares line `ln y = intercept + slope ln x`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PowerFit {
    /// Exponent.
    pub slope: f64,
    /// Log of the constant.
    pub intercept: f64,
    /// Coefficient of determination of the log-log fit.
    pub r2: f64,
    /// Standard error of the slope.
    pub slope_se: f64,
}

/// Fits `y = C x^slope` on a log-log scale (all values must be positive; at least 3 points).
pub fn fit_power(xs: &[f64], ys: &[f64]) -> Option<PowerFit> {
    let n = xs.len();
    if n < 3 || ys.len() != n || xs.iter().chain(ys).any(|v| !(*v > 0.0)) {
        return None;
    }
    let lx: Vec<f64> = xs.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = ys.iter().map(|v| v.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n as f64;
    let my = ly.iter().sum::<f64>() / n as f64;
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let syy: f64 = ly.iter().map(|y| (y - my) * (y - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse: f64 = lx
        .iter()
        .zip(&ly)
        .map(|(x, y)| {
            let r = y - intercept - slope * x;
            r * r
        })
        .sum();
    let r2 = if syy > 0.0 { 1.0 - sse / syy } else { 1.0 };
    let slope_se = (sse / (n as f64 - 2.0) / sxx).sqrt();
    Some(PowerFit {
        slope,
        intercept,
        r2,
        slope_se,
    })
}
