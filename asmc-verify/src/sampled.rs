//! Sampled-data properties: what survives a zero-order-hold controller at rate `fs`
//! (`asmc_core::sim::run_sampled`): invariance of the box, and a quasi-sliding band
//! `sup_{t >= t_settle} ||sigma(t_k)||` that shrinks with the sampling period.

use crate::plant::{BoxParams, RandomPlant};
use asmc_core::sim::{run_sampled, BoxMonitor, Integrator, Sample, SampledConfig};
use asmc_core::{FeedbackController, ParamError, PerfectSensor};
use serde::{Deserialize, Serialize};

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
/// `plant` from `x0` until `t_end`, monitoring the box, and measures the band after `t_settle`.
#[allow(clippy::too_many_arguments)]
pub fn sampled_band<const N: usize, C: FeedbackController<f64, N>>(
    plant: &RandomPlant<N>,
    ctrl: &C,
    bx: &BoxParams<N>,
    x0: nalgebra::SVector<f64, N>,
    fs: f64,
    t_end: f64,
    t_settle: f64,
) -> Result<BandPoint, ParamError> {
    let mut cfg = SampledConfig::new(t_end, fs)?;
    cfg.integrator = Integrator::Rk4 {
        max_step: 1.0 / (4.0 * fs),
    };
    cfg.monitor = Some(BoxMonitor::new(bx.delta1, bx.delta2)?);
    let mut band: f64 = 0.0;
    let mut margin = f64::INFINITY;
    let mut obs = |s: &Sample<'_, f64, N, _, C::State>| {
        margin = margin.min(bx.margin(&s.x));
        if s.t >= t_settle {
            band = band.max(s.eval.signals.sigma.norm());
        }
    };
    let out = run_sampled(
        plant,
        ctrl,
        &mut PerfectSensor,
        &mut obs,
        plant.state(x0),
        &cfg,
    )?;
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
