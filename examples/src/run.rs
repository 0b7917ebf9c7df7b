//! One formation run of any controller, with its trace and the Table 1 metrics.

use asmc_core::metrics::{self, Window};
use asmc_core::real::{c, to_f64};
use asmc_core::sim::{run_sampled, BoxMonitor, Integrator, Sample, SampledConfig, Stop};
use asmc_core::{ControlError, FeedbackController, ParamError, PerfectSensor, Real, Sensor};
use asmc_plants::formation::{
    ActuatorMode, FormationParams, FormationPlant, FormationState, Scenario, NOISE_STD,
};
use asmc_plants::GaussianSensor;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// What to run: scenario, actuator, noise, seed and timing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// Leader profile (with a [`plant`](Self::plant) override: the paper scenario whose
    /// leader profile has the same form, a label only).
    pub scenario: Scenario,
    /// Actuator model (also replaces the `actuator.mode` of a [`plant`](Self::plant) override).
    pub actuator: ActuatorMode,
    /// Measurement noise on or off.
    pub noise: bool,
    /// Noise seed.
    pub seed: u64,
    /// Run length (s).
    pub t_end: f64,
    /// Controller rate (Hz).
    pub fs: f64,
    /// Metrics window at the end of the run (s).
    pub window: f64,
    /// Standard deviation of the measurement noise on each normalised image coordinate.
    pub noise_std: f64,
    /// The plant, when it is not the paper's for `scenario` (e.g. read from a scenario file,
    /// [`crate::scenario`]); `None`: [`FormationParams::paper`].
    pub plant: Option<FormationParams<f64>>,
    /// RK4 steps per hold interval, `1..=`[`MAX_STEPS_PER_HOLD`]; `None`: the default
    /// [`DEFAULT_STEPS_PER_HOLD`]. A step chosen by the accuracy a comparison needs (the
    /// `--steps-per-hold` option); not written to a report when `None`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps_per_hold: Option<u32>,
    /// How each hold interval is integrated: RK4 with [`steps_per_hold`](Self::steps_per_hold)
    /// steps (the default, not written to a report) or the plant's exact flow (the `gain`
    /// actuator only; the `--integrator exact` option).
    #[serde(default, skip_serializing_if = "HoldIntegrator::is_rk4")]
    pub integrator: HoldIntegrator,
}

/// How a run integrates its hold intervals ([`RunSpec::integrator`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HoldIntegrator {
    /// Fixed-step RK4, [`RunSpec::rk4_steps_per_hold`] steps per hold.
    #[default]
    Rk4,
    /// The plant's closed-form flow ([`Integrator::ExactFlow`]): exact up to round-off, for
    /// the `gain` actuator (the lag modes have none and are refused, naming `integrator`).
    Exact,
}

impl HoldIntegrator {
    /// Whether this is the default, [`HoldIntegrator::Rk4`].
    pub fn is_rk4(&self) -> bool {
        *self == HoldIntegrator::Rk4
    }
}

/// RK4 steps per hold interval of a run whose spec does not say: 4 (step `1 / (4 fs)`).
pub const DEFAULT_STEPS_PER_HOLD: u32 = 4;

/// The most RK4 steps per hold interval a spec may ask for.
pub const MAX_STEPS_PER_HOLD: u32 = 4096;

/// `n` if `1 <= n <= MAX_STEPS_PER_HOLD`, else an error naming `steps_per_hold`.
///
/// ```
/// use asmc_examples::run::check_steps_per_hold;
/// assert_eq!(check_steps_per_hold(1).unwrap(), 1);
/// assert_eq!(check_steps_per_hold(0).unwrap_err().name, "steps_per_hold");
/// ```
pub fn check_steps_per_hold(n: u32) -> Result<u32, ParamError> {
    if (1..=MAX_STEPS_PER_HOLD).contains(&n) {
        Ok(n)
    } else {
        Err(ParamError::new(
            "steps_per_hold",
            f64::from(n),
            format!("in 1..={MAX_STEPS_PER_HOLD} (RK4 steps per hold interval)"),
        ))
    }
}

impl RunSpec {
    /// The paper's experiment: 120 s at 30 Hz, metrics over the last 20 s, noise on.
    pub fn paper(scenario: Scenario, actuator: ActuatorMode, seed: u64) -> Self {
        Self {
            scenario,
            actuator,
            noise: true,
            seed,
            t_end: 120.0,
            fs: 30.0,
            window: 20.0,
            noise_std: NOISE_STD,
            plant: None,
            steps_per_hold: None,
            integrator: HoldIntegrator::Rk4,
        }
    }

    /// The RK4 steps per hold interval of this run: [`RunSpec::steps_per_hold`] or
    /// [`DEFAULT_STEPS_PER_HOLD`].
    pub fn rk4_steps_per_hold(&self) -> u32 {
        self.steps_per_hold.unwrap_or(DEFAULT_STEPS_PER_HOLD)
    }

    /// Checks `t_end > 0`, `fs > 0`, `0 < window < t_end`, `noise_std >= 0` (all finite) and
    /// `1 <= steps_per_hold <= MAX_STEPS_PER_HOLD`.
    pub fn validate(&self) -> Result<(), ParamError> {
        if let Some(n) = self.steps_per_hold {
            check_steps_per_hold(n)?;
            if self.integrator == HoldIntegrator::Exact {
                return Err(ParamError::new(
                    "steps_per_hold",
                    f64::from(n),
                    "not set with the exact flow (integrator = exact takes no steps)",
                ));
            }
        }
        asmc_core::validate::positive("t_end", self.t_end)?;
        asmc_core::validate::positive("fs", self.fs)?;
        asmc_core::validate::positive("window", self.window)?;
        if self.window >= self.t_end {
            return Err(ParamError::new(
                "window",
                self.window,
                format!(
                    "< t_end = {} (the metrics window lies inside the run)",
                    self.t_end
                ),
            ));
        }
        asmc_core::validate::non_negative("noise_std", self.noise_std)?;
        if self.fs * self.window < 1.0 {
            return Err(ParamError::new(
                "fs",
                self.fs,
                format!(
                    ">= 1/window = {} Hz (at least one sample in the metrics window)",
                    1.0 / self.window
                ),
            ));
        }
        if self.fs * self.t_end > MAX_SAMPLES {
            return Err(ParamError::new(
                "t_end",
                self.t_end,
                format!(
                    "<= {MAX_SAMPLES:e} / fs = {} s (at most {MAX_SAMPLES:e} samples a run)",
                    MAX_SAMPLES / self.fs
                ),
            ));
        }
        Ok(())
    }
}

/// The most samples one run may record (the trace is kept in memory: 1e7 rows is ~1.3 GB).
pub const MAX_SAMPLES: f64 = 1e7;

/// One recorded sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TraceRow {
    /// Time (s).
    pub t: f64,
    /// Leader pose `(x, y, theta)`.
    pub leader: [f64; 3],
    /// Follower pose `(x, y, theta)`.
    pub follower: [f64; 3],
    /// True image-plane error `x = pi - pi_d`.
    pub x: [f64; 2],
    /// Measured `x`.
    pub measured: [f64; 2],
    /// Configuration-space formation error `r_ij - r_d` (m).
    pub r_err: [f64; 2],
    /// Commands `(b_cmd, w_cmd)`.
    pub u: [f64; 2],
    /// Sliding variable.
    pub sigma: [f64; 2],
    /// `e = sigma - kappa`.
    pub e: [f64; 2],
    /// Gain magnitude.
    pub gain: f64,
    /// Whether the reference was restarted at this sample.
    pub restarted: bool,
    /// The box `[lower, upper]` the controller keeps `x` in at this sample (a funnel moves),
    /// if it enforces one (`None` for law (19) and the barrier designs without a map).
    pub bounds: Option<[[f64; 2]; 2]>,
}

/// Table 1's metrics over the final window, at the controller's samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// RMSE (mm) of `r_ij - r_d`.
    pub rmse_mm: f64,
    /// Mean of `||r_ij - r_d|| / ||r_d||` (%).
    pub mape_pct: f64,
    /// Euclidean norm of the sequence of `b_cmd` samples held in the window (the command
    /// computed at the run's end is never applied and not counted).
    pub effort_b: f64,
    /// Euclidean norm of the sequence of `w_cmd` samples held in the window (likewise).
    pub effort_w: f64,
    /// Samples in the window.
    pub samples: usize,
}

/// How a run went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Design label.
    pub design: String,
    /// The run's settings.
    pub spec: RunSpec,
    /// Metrics over the last `window` seconds; `None` if the run stopped before its end.
    pub metrics: Option<Metrics>,
    /// Whether the image-plane constraint was violated.
    pub constraint_violated: bool,
    /// When tracking ended early (any stop before `t_end`), in seconds.
    pub feature_lost_at: Option<f64>,
    /// Why the run ended (machine-readable).
    pub stop_reason: String,
    /// Why the run ended (in words).
    pub stop_detail: String,
    /// `|w_i x_d / b_i|` per leader phase: a steady state exists only where it is `<= 1`.
    /// Infinite for a leader turning on the spot (`b_i = 0`, `w_i != 0`), written `"inf"` in
    /// JSON (a JSON number cannot be infinite, and `null` would read as missing).
    #[serde(with = "ratios_json")]
    pub feasibility_ratios: Vec<f64>,
    /// The recorded samples.
    #[serde(skip)]
    pub trace: Vec<TraceRow>,
}

impl RunResult {
    /// Whether the formation was held for the whole run.
    pub fn held(&self) -> bool {
        self.feature_lost_at.is_none()
    }
}

/// The sensor of a run: noise-free, or the camera's Gaussian pixel noise. One per run, on the
/// stack, so the size difference of the variants costs nothing.
#[allow(clippy::large_enum_variant)]
enum CameraSensor<T: Real> {
    Perfect,
    Noisy(GaussianSensor<T, 2>),
}

impl<T: Real> Sensor<T, 2> for CameraSensor<T> {
    fn measure(&mut self, t: T, x: &Vector2<T>) -> Vector2<T> {
        match self {
            CameraSensor::Perfect => PerfectSensor.measure(t, x),
            CameraSensor::Noisy(s) => s.measure(t, x),
        }
    }
}

fn v2<T: Real>(v: &Vector2<T>) -> [f64; 2] {
    [to_f64(v[0]), to_f64(v[1])]
}

/// What a run keeps of its samples besides the metrics ([`simulate_recording`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Recording {
    /// Every sample as a [`TraceRow`] in [`RunResult::trace`]: for the CSV trace, the figures
    /// and the tuner's measures.
    #[default]
    Trace,
    /// Only what the metrics read ([`MetricSample`], the samples in the metrics window);
    /// [`RunResult::trace`] stays empty. For outputs that print the metrics alone (`asmc run`
    /// without `--csv` or `--plots`, the runs of a table without figures): the metrics are the
    /// same, bit for bit, and the run neither computes nor stores the rows outside the window.
    Metrics,
}

/// What the metrics read of one sample ([`metrics()`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricSample {
    /// Time (s).
    pub t: f64,
    /// Configuration-space formation error `r_ij - r_d` (m).
    pub r_err: [f64; 2],
    /// Commands `(b_cmd, w_cmd)`.
    pub u: [f64; 2],
}

/// Runs `ctrl` on `plant` as the spec says, keeping every sample's [`TraceRow`]
/// ([`simulate_recording`] with [`Recording::Trace`]).
pub fn simulate<T: Real, C: FeedbackController<T, 2>>(
    design: &str,
    ctrl: &C,
    plant: &FormationPlant<T>,
    spec: &RunSpec,
) -> Result<RunResult, ParamError> {
    simulate_recording(design, ctrl, plant, spec, Recording::Trace)
}

/// Runs `ctrl` on `plant` as the spec says, with a sampled (ZOH) loop, RK4 with
/// [`RunSpec::rk4_steps_per_hold`] steps per hold (4 unless the spec says) or the exact flow,
/// controller states advanced by forward Euler, and the image box monitored after every
/// integrator step; `recording` says whether the trace is kept.
pub fn simulate_recording<T: Real, C: FeedbackController<T, 2>>(
    design: &str,
    ctrl: &C,
    plant: &FormationPlant<T>,
    spec: &RunSpec,
    recording: Recording,
) -> Result<RunResult, ParamError> {
    let mut cfg = SampledConfig::<T, 2>::new(c(spec.t_end), c(spec.fs))?;
    cfg.integrator = match spec.integrator {
        HoldIntegrator::Rk4 => Integrator::Rk4 {
            max_step: c(1.0 / (f64::from(spec.rk4_steps_per_hold()) * spec.fs)),
        },
        HoldIntegrator::Exact => Integrator::ExactFlow,
    };
    cfg.monitor = BoxMonitor::new(plant.box_lower(), plant.box_upper()).ok();
    let mut sensor = if spec.noise {
        CameraSensor::Noisy(
            GaussianSensor::isotropic(c(spec.noise_std), spec.seed)
                .expect("the noise std is validated with the spec (RunSpec::validate)"),
        )
    } else {
        CameraSensor::Perfect
    };
    let window = metrics_window(spec.t_end - spec.window, spec.t_end);
    // Reserve for the run, up to a bound: RunSpec::validate caps the sample count anyway.
    let rows = |seconds: f64| ((seconds * spec.fs) as usize + 2).min(1 << 20);
    let mut trace = Vec::with_capacity(match recording {
        Recording::Trace => rows(spec.t_end),
        Recording::Metrics => 0,
    });
    let mut in_window = Vec::with_capacity(rows(spec.window));
    let mut observe = |s: &Sample<'_, T, 2, FormationState<T>, C::State>| {
        let t = to_f64(s.t);
        let keep = window.is_some_and(|w| w.contains(t));
        if !keep && recording == Recording::Metrics {
            return;
        }
        let r_err = v2(&plant.formation_error(s.plant));
        let u = v2(&s.eval.u);
        if keep {
            in_window.push(MetricSample { t, r_err, u });
        }
        if recording == Recording::Trace {
            let lp = plant.leader_pose(s.plant);
            let fp = plant.follower_pose(s.plant);
            let g = &s.eval.signals;
            trace.push(TraceRow {
                t,
                leader: [to_f64(lp.x), to_f64(lp.y), to_f64(lp.theta)],
                follower: [to_f64(fp.x), to_f64(fp.y), to_f64(fp.theta)],
                x: v2(&s.x),
                measured: v2(&s.measured),
                r_err,
                u,
                sigma: v2(&g.sigma),
                e: v2(&g.e),
                gain: to_f64(g.gain.magnitude(&g.e)),
                restarted: g.restarted,
                bounds: ctrl.constraint(s.t).map(|(lo, hi)| [v2(&lo), v2(&hi)]),
            });
        }
    };
    let outcome = run_sampled(
        plant,
        ctrl,
        &mut sensor,
        &mut observe,
        plant.initial_state(),
        &cfg,
    )?;
    let stop = outcome.stop;
    let completed = matches!(stop, Stop::Completed);
    let constraint_violated = matches!(
        stop,
        Stop::ConstraintViolated { .. } | Stop::Controller(ControlError::OutsideConstraint { .. })
    );
    let r_d = plant.desired_position();
    let r_d_norm = to_f64(r_d.norm());
    let metrics = completed
        .then(|| metrics(&in_window, spec.t_end - spec.window, spec.t_end, r_d_norm))
        .filter(|m| m.samples > 0);
    Ok(RunResult {
        design: design.to_string(),
        spec: *spec,
        metrics,
        constraint_violated,
        feature_lost_at: stop.time(),
        stop_reason: stop.name().to_string(),
        stop_detail: stop.to_string(),
        feasibility_ratios: plant.feasibility().phases.iter().map(|p| p.ratio).collect(),
        trace,
    })
}

/// The metrics window `[t_from, t_end]` with a tolerance of 1e-9 s for the sample grid's
/// round-off; `None` if the bounds are not finite or out of order.
fn metrics_window(t_from: f64, t_end: f64) -> Option<Window<f64>> {
    Window::new(t_from, t_end)
        .and_then(|w| w.with_tolerance(1e-9))
        .ok()
}

/// RMSE, MAPE and efforts over the samples in `[t_from, t_end]` (NaN if there are none;
/// [`simulate`] reports `None` then), by [`asmc_core::metrics`]. The efforts count the
/// commands actually held: the one computed at `t_end` is never applied. `samples` may hold
/// samples outside the window (a whole trace): they are not counted.
pub fn metrics(samples: &[MetricSample], t_from: f64, t_end: f64, r_d_norm: f64) -> Metrics {
    let Some(window) = metrics_window(t_from, t_end) else {
        return Metrics {
            rmse_mm: f64::NAN,
            mape_pct: f64::NAN,
            effort_b: f64::NAN,
            effort_w: f64::NAN,
            samples: 0,
        };
    };
    let errors = || samples.iter().map(|r| (r.t, Vector2::from(r.r_err)));
    let effort = metrics::effort(&window, samples.iter().map(|r| (r.t, Vector2::from(r.u))))
        .unwrap_or(Vector2::repeat(f64::NAN));
    Metrics {
        rmse_mm: 1000.0 * metrics::rmse(&window, errors()).unwrap_or(f64::NAN),
        // A scale that is not positive gives no percentage: NaN, as without a sample.
        mape_pct: metrics::mape_pct(&window, errors(), r_d_norm)
            .ok()
            .flatten()
            .unwrap_or(f64::NAN),
        effort_b: effort[0],
        effort_w: effort[1],
        samples: samples.iter().filter(|r| window.contains(r.t)).count(),
    }
}

/// JSON for the feasibility ratios: finite ratios as numbers, infinite ones as `"inf"` /
/// `"-inf"`, so that a report says what the ratio is and reads back to the same value.
pub mod ratios_json {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Ratio {
        Finite(f64),
        Named(String),
    }

    fn to_json(x: f64) -> Ratio {
        if x.is_finite() {
            Ratio::Finite(x)
        } else if x == f64::INFINITY {
            Ratio::Named("inf".into())
        } else if x == f64::NEG_INFINITY {
            Ratio::Named("-inf".into())
        } else {
            Ratio::Named("nan".into())
        }
    }

    /// The ratios as a JSON value (the `formation --format json` report).
    pub fn value(ratios: &[f64]) -> serde_json::Value {
        serde_json::to_value(ratios.iter().map(|&x| to_json(x)).collect::<Vec<_>>())
            .expect("numbers and strings serialise")
    }

    /// Serialises the ratios (serde `with`).
    pub fn serialize<S: Serializer>(ratios: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(ratios.iter().map(|&x| to_json(x)))
    }

    /// Reads them back: numbers, `"inf"`, `"-inf"` or `"nan"`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Vec::<Ratio>::deserialize(d)?
            .into_iter()
            .map(|r| match r {
                Ratio::Finite(x) => Ok(x),
                Ratio::Named(n) => match n.as_str() {
                    "inf" => Ok(f64::INFINITY),
                    "-inf" => Ok(f64::NEG_INFINITY),
                    "nan" => Ok(f64::NAN),
                    other => Err(serde::de::Error::custom(format!(
                        "feasibility ratio {other:?}: expected a number, \"inf\", \"-inf\" or \"nan\""
                    ))),
                },
            })
            .collect()
    }

    #[cfg(test)]
    mod tests {
        /// An infinite ratio is written `"inf"` and reads back; finite ones stay numbers.
        #[test]
        fn infinite_ratios_round_trip() {
            #[derive(serde::Serialize, serde::Deserialize)]
            struct R {
                #[serde(with = "super")]
                r: Vec<f64>,
            }
            let v = R {
                r: vec![0.5, f64::INFINITY, 1.25],
            };
            let json = serde_json::to_string(&v).unwrap();
            assert_eq!(json, r#"{"r":[0.5,"inf",1.25]}"#);
            let back: R = serde_json::from_str(&json).unwrap();
            assert_eq!(back.r, v.r);
            assert_eq!(super::value(&v.r).to_string(), r#"[0.5,"inf",1.25]"#);
            assert!(serde_json::from_str::<R>(r#"{"r":["big"]}"#).is_err());
        }
    }
}
