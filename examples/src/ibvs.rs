//! The second application: image-based visual servoing of a 6-DOF camera on three point
//! features (`asmc ibvs`), under law (9) or (21) composed for `N = 6`: the run, its report
//! (convergence time, final feature error, margin to the image box, peak command) and the
//! gains.

use asmc_constraints::LogisticBox;
use asmc_core::sim::{run_sampled, BoxMonitor, Integrator, Sample, SampledConfig, Stop};
use asmc_core::{
    barrier_law, leakage_law, BarrierLawParams, BarrierPolicy, ControllerParams,
    FeedbackController, LeakageLawParams, PForm, PerfectSensor, Sensor,
};
use asmc_plants::ibvs::{
    input_gain_margin, reciprocal_condition, stacked_interaction, CameraState, IbvsModel,
    IbvsParams, IbvsPlant, RCOND_MIN,
};
use asmc_plants::GaussianSensor;
use nalgebra::{SMatrix, SVector, Vector3, Vector6};
use serde::Serialize;

/// The controller of `asmc ibvs --law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum IbvsLaw {
    /// Law (9): logistic box over the image box, PI surface, leakage gain.
    #[serde(rename = "9")]
    Law9,
    /// Law (21): logistic box, time-base generator, barrier gain.
    #[serde(rename = "21")]
    Law21,
}

impl IbvsLaw {
    /// The `--law` spelling.
    pub fn name(self) -> &'static str {
        match self {
            IbvsLaw::Law9 => "9",
            IbvsLaw::Law21 => "21",
        }
    }
}

/// How the controller's model gets the depths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DepthChoice {
    /// The true depths at every sample ([`IbvsModel::known_depth`]).
    Known,
    /// `Z = Z*` ([`IbvsModel::desired_depth`]): outside Theorems 1 and 2.
    Desired,
}

/// Camera noise: half a pixel of an 800-pixel focal length on every normalised coordinate.
pub const IBVS_NOISE_STD: f64 = 0.5 / 800.0;

/// The feature error bound of the convergence time: `max_k |s_k - s*_k| <= 0.005`
/// (4 pixels at 800 pixels focal length, 8 noise standard deviations).
pub const CONVERGENCE_BOUND: f64 = 0.005;

/// The program's default initial offset from the desired pose: `(0.03, -0.02, -0.1)` m and
/// the rotation vector `(0.04, -0.03, 0.2)` rad, in the desired camera's frame.
pub const STANDARD_OFFSET: [f64; 6] = [0.03, -0.02, -0.1, 0.04, -0.03, 0.2];

/// One visual-servoing run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IbvsSpec {
    /// The law.
    pub law: IbvsLaw,
    /// The depth model.
    pub depth: DepthChoice,
    /// The target's velocity in the world frame (m/s), unknown to the controller.
    pub target_velocity: [f64; 3],
    /// Initial camera offset from the desired pose in the desired camera frame: translation
    /// (m) then rotation vector (rad).
    pub initial_offset: [f64; 6],
    /// Camera noise on or off.
    pub noise: bool,
    /// Noise seed.
    pub seed: u64,
    /// Run length (s).
    pub t_end: f64,
    /// Sampling rate (Hz).
    pub fs: f64,
}

impl IbvsSpec {
    /// Law `law` from the standard initial pose, known depth, static target, noise on
    /// (seed 1), 10 s at 30 Hz.
    pub fn standard(law: IbvsLaw) -> Self {
        Self {
            law,
            depth: DepthChoice::Known,
            target_velocity: [0.0; 3],
            initial_offset: STANDARD_OFFSET,
            noise: true,
            seed: 1,
            t_end: 10.0,
            fs: 30.0,
        }
    }

    /// The plant's parameters for this run.
    pub fn params(&self) -> IbvsParams<f64> {
        let o = &self.initial_offset;
        IbvsParams::standard()
            .with_initial_offset(
                Vector3::new(o[0], o[1], o[2]),
                Vector3::new(o[3], o[4], o[5]),
            )
            .with_target_velocity(Vector3::from(self.target_velocity))
    }
}

/// The gains of law (9) for the camera (`N = 6`): `Omega = I`, `mu = 1`, `Gamma = 0.5 I`,
/// and the paper's adaptation `eta = 0.025`, `rho = 500`, `Kbar(0) = 0.01`, with `eps = 0.05`.
/// The logistic box of the image box has `||f|| ~ 20`, so a faster adaptation (`eta = 0.5`,
/// `rho = 10` was tried) lets `Kbar` jump within one 30 Hz sample and commands tens of m/s;
/// with these the commands stay under 1 m/s over the tested poses.
pub fn law9_gains() -> LeakageLawParams<f64, 6> {
    LeakageLawParams {
        omega: SVector::repeat(1.0),
        mu: 1.0,
        gamma: SMatrix::identity() * 0.5,
        eta: 0.025,
        rho: 500.0,
        eps: 0.05,
        kbar0: 0.01,
    }
}

/// The gains of law (21) for the camera (`N = 6`): `Omega = 0.5 I`, `mu = 1`, generator
/// `Tc = 3 s`, `iota = 0.1` (the `theta_dot` form, reading 1), barrier `eps_t = 3`,
/// `varrho = 0.005` (with `||f|| ~ 20` the switching gain is about `0.1 ||e||/(3 - ||e||)`),
/// reject at the barrier.
pub fn law21_gains() -> BarrierLawParams<f64, 6> {
    BarrierLawParams {
        omega: SVector::repeat(0.5),
        mu: 1.0,
        iota: 0.1,
        tc: 3.0,
        eps_t: 3.0,
        varrho: 0.005,
        p_form: PForm::ThetaDot,
        policy: BarrierPolicy::Reject,
    }
}

/// One recorded sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IbvsRow {
    /// Time (s).
    pub t: f64,
    /// The true features `s`.
    pub s: [f64; 6],
    /// The true error `x = s - s*`.
    pub x: [f64; 6],
    /// The command `[v; omega]` (m/s, rad/s).
    pub u: [f64; 6],
    /// The camera centre (world frame, m).
    pub position: [f64; 3],
    /// The smallest distance of a feature coordinate to the image box.
    pub margin: f64,
    /// [`input_gain_margin`] of the model's depths at this sample (1 with known depth).
    pub input_gain: Option<f64>,
    /// The switching gain's magnitude `K` at `e` (the adaptive gain of (9), the barrier gain
    /// of (21)).
    pub gain: f64,
    /// The reciprocal condition number of the true interaction matrix at this sample.
    pub rcond: f64,
}

/// The report of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IbvsReport {
    /// The run's settings.
    pub spec: IbvsSpec,
    /// Why the run ended (`completed`, `output_lost`, ...).
    pub stop_reason: String,
    /// The stop in words.
    pub stop_detail: String,
    /// Samples taken.
    pub samples: usize,
    /// The error bound of `convergence_time_s`.
    pub convergence_bound: f64,
    /// The first sample time after which `max_k |x_k| <= convergence_bound` at every sample to
    /// the end; `None` if never (or the run stopped early).
    pub convergence_time_s: Option<f64>,
    /// `max_k |x_k|` at the last sample (true features).
    pub final_feature_error: f64,
    /// The smallest distance of any feature coordinate to the image box over the run.
    pub min_box_margin: f64,
    /// The largest `||v||` commanded (m/s).
    pub peak_linear_speed: f64,
    /// The largest `||omega||` commanded (rad/s).
    pub peak_angular_speed: f64,
    /// The smallest [`input_gain_margin`] over the run (1 with known depth).
    pub min_input_gain: Option<f64>,
}

/// A run: its report and its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct IbvsRun {
    /// The report.
    pub report: IbvsReport,
    /// The image box on each point's `(x, y)`: lower, upper.
    pub image_box: [[f64; 2]; 2],
    /// The desired features.
    pub s_star: [f64; 6],
    /// Every sample.
    pub trace: Vec<IbvsRow>,
}

fn arr<const K: usize>(v: &SVector<f64, K>) -> [f64; K] {
    let mut a = [0.0; K];
    a.copy_from_slice(v.as_slice());
    a
}

/// The camera: noisy, or exact when `None`.
struct Camera(Option<GaussianSensor<f64, 6>>);

impl Sensor<f64, 6> for Camera {
    fn measure(&mut self, t: f64, x: &Vector6<f64>) -> Vector6<f64> {
        match &mut self.0 {
            Some(s) => s.measure(t, x),
            None => PerfectSensor.measure(t, x),
        }
    }
}

/// The gains of both laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IbvsGains {
    /// Law (9).
    pub law9: LeakageLawParams<f64, 6>,
    /// Law (21).
    pub law21: BarrierLawParams<f64, 6>,
}

impl Default for IbvsGains {
    /// [`law9_gains`] and [`law21_gains`].
    fn default() -> Self {
        Self {
            law9: law9_gains(),
            law21: law21_gains(),
        }
    }
}

/// [`simulate_ibvs_with`] the default gains.
pub fn simulate_ibvs(spec: &IbvsSpec) -> Result<IbvsRun, String> {
    simulate_ibvs_with(spec, &IbvsGains::default())
}

/// Runs `spec` with `gains`: the standard plant with the spec's initial pose and target motion, the chosen
/// law over the logistic box of the image box, a sampled loop at `fs` (RK4, forward-Euler
/// controller, the box monitored after every integrator step). `Err` names a bad setting.
pub fn simulate_ibvs_with(spec: &IbvsSpec, gains: &IbvsGains) -> Result<IbvsRun, String> {
    if !(spec.fs.is_finite() && spec.fs > 0.0 && spec.fs <= 10_000.0) {
        return Err(format!(
            "invalid fs = {}: must be in (0, 10000] Hz",
            spec.fs
        ));
    }
    if !(spec.t_end.is_finite() && spec.t_end > 0.0 && spec.t_end * spec.fs <= 1e6) {
        return Err(format!(
            "invalid t_end = {}: must be > 0 with at most 1e6 samples",
            spec.t_end
        ));
    }
    let plant = IbvsPlant::new(spec.params()).map_err(|e| e.to_string())?;
    let model = match spec.depth {
        DepthChoice::Known => IbvsModel::known_depth(&plant),
        DepthChoice::Desired => IbvsModel::desired_depth(&plant),
    };
    let map = LogisticBox::new(plant.box_lower(), plant.box_upper()).map_err(|e| e.to_string())?;
    match spec.law {
        IbvsLaw::Law9 => {
            let ctrl = leakage_law(model.clone(), map, &gains.law9).map_err(|e| e.to_string())?;
            let params = conditioned(*ctrl.params());
            let ctrl = ctrl.with_params(params).map_err(|e| e.to_string())?;
            run_with(spec, &plant, &model, &ctrl)
        }
        IbvsLaw::Law21 => {
            let ctrl = barrier_law(model.clone(), map, &gains.law21).map_err(|e| e.to_string())?;
            let params = conditioned(*ctrl.params());
            let ctrl = ctrl.with_params(params).map_err(|e| e.to_string())?;
            run_with(spec, &plant, &model, &ctrl)
        }
    }
}

/// The controller refuses `Phi` with a reciprocal condition below [`RCOND_MIN`] (the plant's
/// own threshold for a usable pose) instead of the default `sqrt(eps)`: near the singular
/// cylinder of three points `Phi^{-1}` commands twists of hundreds of m/s, and the run should
/// stop there with `SingularRegressor`, not fly.
fn conditioned(mut p: ControllerParams<f64, 6>) -> ControllerParams<f64, 6> {
    p.rcond_min = RCOND_MIN;
    p
}

fn run_with<C: FeedbackController<f64, 6>>(
    spec: &IbvsSpec,
    plant: &IbvsPlant<f64>,
    model: &IbvsModel<f64>,
    ctrl: &C,
) -> Result<IbvsRun, String> {
    let mut cfg = SampledConfig::<f64, 6>::new(spec.t_end, spec.fs).map_err(|e| e.to_string())?;
    cfg.integrator = Integrator::Rk4 {
        max_step: 1.0 / (4.0 * spec.fs),
    };
    cfg.monitor =
        Some(BoxMonitor::new(plant.box_lower(), plant.box_upper()).map_err(|e| e.to_string())?);
    let mut sensor = Camera(if spec.noise {
        Some(GaussianSensor::isotropic(IBVS_NOISE_STD, spec.seed).map_err(|e| e.to_string())?)
    } else {
        None
    });
    let p = plant.params();
    let (lo, hi) = (p.image_lower, p.image_upper);
    let s_star = plant.desired_features();
    let mut trace = Vec::with_capacity((spec.t_end * spec.fs) as usize + 2);
    let mut observe = |smp: &Sample<'_, f64, 6, CameraState<f64>, C::State>| {
        let s = smp.x + s_star;
        let margin = (0..6)
            .map(|k| (s[k] - lo[k % 2]).min(hi[k % 2] - s[k]))
            .fold(f64::INFINITY, f64::min);
        let truth = plant.features(smp.t, smp.plant).ok();
        let input_gain =
            truth.and_then(|(s_true, z)| input_gain_margin(&s_true, &z, &model.depths()));
        let rcond = truth
            .and_then(|(s_true, z)| stacked_interaction(&s_true, &z).ok())
            .map_or(0.0, |l| reciprocal_condition(&l));
        let g = &smp.eval.signals;
        trace.push(IbvsRow {
            t: smp.t,
            s: arr(&s),
            x: arr(&smp.x),
            u: arr(&smp.eval.u),
            position: arr(&smp.plant.position),
            margin,
            input_gain,
            gain: g.gain.magnitude(&g.e),
            rcond,
        });
    };
    let outcome = run_sampled(
        plant,
        ctrl,
        &mut sensor,
        &mut observe,
        plant.initial_state(),
        &cfg,
    )
    .map_err(|e| e.to_string())?;
    let report = report(spec, &outcome.stop, outcome.samples, &trace);
    Ok(IbvsRun {
        report,
        image_box: [[lo[0], lo[1]], [hi[0], hi[1]]],
        s_star: arr(&s_star),
        trace,
    })
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn report(spec: &IbvsSpec, stop: &Stop, samples: usize, trace: &[IbvsRow]) -> IbvsReport {
    let completed = matches!(stop, Stop::Completed);
    // The last sample that breaks the bound; convergence is the sample after it.
    let convergence_time_s = if completed {
        match trace
            .iter()
            .rposition(|r| inf_norm(&r.x) > CONVERGENCE_BOUND)
        {
            None => trace.first().map(|r| r.t),
            Some(k) => trace.get(k + 1).map(|r| r.t),
        }
    } else {
        None
    };
    let norm3 = |a: &[f64]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    IbvsReport {
        spec: *spec,
        stop_reason: stop.name().to_string(),
        stop_detail: stop.to_string(),
        samples,
        convergence_bound: CONVERGENCE_BOUND,
        convergence_time_s,
        final_feature_error: trace.last().map_or(f64::NAN, |r| inf_norm(&r.x)),
        min_box_margin: trace.iter().map(|r| r.margin).fold(f64::INFINITY, f64::min),
        peak_linear_speed: trace.iter().map(|r| norm3(&r.u[..3])).fold(0.0, f64::max),
        peak_angular_speed: trace.iter().map(|r| norm3(&r.u[3..])).fold(0.0, f64::max),
        min_input_gain: trace.iter().filter_map(|r| r.input_gain).reduce(f64::min),
    }
}

/// The report as a markdown table (one row per quantity).
pub fn report_markdown(r: &IbvsReport) -> String {
    let opt = |v: Option<f64>, unit: &str| v.map_or("—".to_string(), |v| format!("{v:.3}{unit}"));
    let s = &r.spec;
    let tv = s.target_velocity;
    let mut out = format!(
        "IBVS, law ({}), {} depth, target {}, noise {}, {} s at {} Hz\n\n",
        s.law.name(),
        match s.depth {
            DepthChoice::Known => "known",
            DepthChoice::Desired => "desired (Z = Z*)",
        },
        if tv == [0.0; 3] {
            "static".to_string()
        } else {
            format!("moving at ({}, {}, {}) m/s", tv[0], tv[1], tv[2])
        },
        if s.noise {
            format!("on (seed {})", s.seed)
        } else {
            "off".to_string()
        },
        s.t_end,
        s.fs
    );
    out.push_str("| quantity | value |\n|---|---|\n");
    let rows = [
        ("stop", r.stop_reason.clone()),
        (
            "convergence time (max_k abs(s_k - s*_k) <= 0.005)",
            opt(r.convergence_time_s, " s"),
        ),
        (
            "final feature error max_k abs(s_k - s*_k)",
            format!("{:.2e}", r.final_feature_error),
        ),
        (
            "min margin to the image box",
            format!("{:.4}", r.min_box_margin),
        ),
        (
            "peak linear speed",
            format!("{:.3} m/s", r.peak_linear_speed),
        ),
        (
            "peak angular speed",
            format!("{:.3} rad/s", r.peak_angular_speed),
        ),
        ("min input-gain eigenvalue", opt(r.min_input_gain, "")),
    ];
    for (k, v) in rows {
        out.push_str(&format!("| {k} | {v} |\n"));
    }
    out
}
