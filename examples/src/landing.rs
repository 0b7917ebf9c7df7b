//! The authors' lab's sibling design on its own plant (`asmc landing`): PLASMC, a cascade of
//! an outer visibility stage (`N = 2`) and an inner optic-flow stage (`N = 3`), each a
//! per-channel log-barrier funnel, landing a quadrotor on a moving pad
//! ([`asmc_plants::landing`]), with the lab's attitude and rate loops below it. The run, its
//! report (landing time, final distance, touchdown speed, both stages' funnel margins, the
//! gain's range) and the trace.
//!
//! The equations, from the lab's code and manuscript (`Shu6hamSingha1/Soft-Precise-Landing`,
//! `MATLAB/Comparison/visualControl_comparison.m`, case 1), per channel `j`:
//!
//! ```text
//! p_j(t) = (p_j0 - p_jinf) e^{-gamma_j t} + p_jinf                     (performance function)
//! S_j = e_j / p_j clamped to [-1 + 1e-6, 1 - 1e-6],  zeta_j = ln((1 + S_j)/(1 - S_j))
//! G_j = d zeta_j / d e_j = (e^{zeta_j} + 1)^2 / (2 e^{zeta_j} p_j)     (the map's Jacobian)
//! outer (e = s_xy - s*_xy):  zeta_d' = -zp zeta - zi int zeta - zd zeta'
//!     h_d = [G^{-1} zeta_d' + S p'; 0] + w x s + (h_rd - (w x s)_z) s
//! inner (e = h - h_d):  sigma = zeta + Omega int zeta                   (PI surface)
//!     c = w' x s + w x (w x s) + 2 w x h - (h + w x s)_z h - h_d'       (known drift)
//!     theta = -c + S p' - G^{-1} Omega zeta,  |Theta| = sqrt(|theta|^2 + 3)
//!     kappa' = |Theta| N G |sigma| - N P kappa                          (per-axis leakage gain)
//!     a_d = -G^{-1} (-Gamma sigma - |Theta| sat(E^{-1} sigma) G kappa + G theta)
//!     a_cd = R_V a_d - g e3                                             (to the attitude loop)
//! ```
//!
//! Derivatives `zeta'` and `h_d'` are backward differences smoothed by the lab's four-tap
//! weights `(0.1, 0.2, 0.3, 0.4)` (oldest first); `w'` is zero (the lab's code reads its
//! smoothed difference from the tail of a buffer that is still zero, so its value is zero for
//! the whole run; the same here, stated). A channel outside its funnel is clamped and the run
//! continues (the lab's policy); every clamped sample is counted in the report.

mod lin2022;
mod plasmc;

pub use lin2022::{
    lin2022_csv_text, lin2022_markdown, simulate_lin2022, Lin2022, Lin2022Gains, Lin2022Output,
    Lin2022Report, Lin2022Row, Lin2022Run, LIN2022_CSV_HEADER, LIN_CLAMP,
};

pub use plasmc::{
    FlowStage, FlowUpdate, FlowUpdateState, Plasmc, PlasmcGains, PlasmcOutput, PlasmcState,
    StateUpdate, VisibilityStage, VisibilityState, FUNNEL_CLAMP,
};

use asmc_plants::landing::{BodyIntegrator, LandingParams, LandingPlant, QuadState};
use nalgebra::{SVector, Vector3};
use serde::Serialize;

/// The bound on `||a_cd||` beyond which the run stops (m/s^2; the lab's safety check).
pub const ACCELERATION_BOUND: f64 = 1e2;

/// One recorded control period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LandingRow {
    /// Time at the start of the period (s).
    pub t: f64,
    /// The body's state at `t`: position, quaternion, velocity, rates.
    pub state: [f64; 13],
    /// The command held over the period: torque (N m), thrust (N).
    pub command: [f64; 4],
    /// The pad's position at `t`.
    pub target: [f64; 3],
    /// The commanded inertial acceleration.
    pub a_cd: [f64; 3],
    /// The visibility funnel `p_1` and the error `e_1`.
    pub p1: [f64; 2],
    /// `e_1 = s_xy - s*_xy`.
    pub e1: [f64; 2],
    /// The flow funnel `p_2`.
    pub p2: [f64; 3],
    /// `e_2 = h - h_d`.
    pub e2: [f64; 3],
    /// The desired flow `h_d`.
    pub h_d: [f64; 3],
    /// `kappa` after the period's update.
    pub kappa: [f64; 3],
    /// The surface `sigma`.
    pub sigma: [f64; 3],
    /// The virtual image points (pixels).
    pub image: [[f64; 2]; 4],
}

/// Why the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LandingStop {
    /// Within the touchdown distance of the pad.
    Landed,
    /// The run's length passed without touchdown.
    TimedOut,
    /// `||a_cd||` beyond [`ACCELERATION_BOUND`] or not finite.
    AccelerationBound,
    /// The attitude loop's Euler-rate bound.
    AttitudeDiverged,
    /// The state became non-finite.
    NonFinite,
    /// The composed controller refused the sample (a non-finite signal).
    ControllerRefused,
    /// The pad is not in front of the camera (its depth in the virtual plane, `Z + z_f`, is
    /// not `> 0`, or a feature is not finite): the image the controller would read is
    /// meaningless, so the run stops before using it.
    PadNotInView,
}

/// The report of a landing run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LandingReport {
    /// Why the run ended.
    pub stop: LandingStop,
    /// Control periods run.
    pub samples: usize,
    /// The control period (s).
    pub dt: f64,
    /// The start of the period after which the vehicle was within the touchdown distance (the
    /// lab's convention); `None` without touchdown.
    pub landing_time_s: Option<f64>,
    /// The distance to the pad's centre at the end (m).
    pub final_distance_m: f64,
    /// `||v - v_t||` at the end (m/s).
    pub touchdown_relative_speed: f64,
    /// The vertical part of it (m/s, down positive).
    pub touchdown_vertical_speed: f64,
    /// `max_t max_j |e_1j| / p_1j`: below 1 means inside the visibility funnel.
    pub visibility_funnel_max: f64,
    /// `max_t max_j |e_2j| / p_2j`: below 1 means inside the flow funnel.
    pub flow_funnel_max: f64,
    /// Samples with a clamped visibility channel.
    pub visibility_clamps: usize,
    /// Samples with a clamped flow channel.
    pub flow_clamps: usize,
    /// The smallest `kappa_j` over the run.
    pub kappa_min: f64,
    /// The largest `kappa_j` over the run.
    pub kappa_max: f64,
    /// Samples with a saturated torque or thrust.
    pub saturated_samples: usize,
}

/// A run: its report and its trace.
#[derive(Debug, Clone, PartialEq)]
pub struct LandingRun {
    /// The report.
    pub report: LandingReport,
    /// The desired virtual image points (pixels).
    pub desired_image: [[f64; 2]; 4],
    /// Every period.
    pub trace: Vec<LandingRow>,
    /// The body's state at the end.
    pub final_state: [f64; 13],
}

fn arr<const K: usize>(v: &SVector<f64, K>) -> [f64; K] {
    let mut a = [0.0; K];
    a.copy_from_slice(v.as_slice());
    a
}

/// Runs PLASMC with `gains` on the plant of `params`: at each period the virtual view, PLASMC,
/// the attitude loops, one integrator step with the command held; stops at touchdown, at
/// `t_end`, or at the lab's safety bounds. `Err` names a bad setting.
pub fn simulate_landing(
    params: &LandingParams,
    gains: &PlasmcGains,
    update: StateUpdate,
) -> Result<LandingRun, String> {
    let plant = LandingPlant::new(*params).map_err(|e| e.to_string())?;
    let p = plant.params();
    let desired = p.camera.desired_points(&p.target);
    let s_star_full = asmc_plants::landing::image_features(&desired.map(|q| q / p.camera.focal_px));
    let ctrl = Plasmc::new(*gains, s_star_full.xy(), p.body.gravity, p.dt, update)?;
    let inner = plant.attitude_loop();
    let mut quad: QuadState = plant.initial_state();
    let mut cs = ctrl.initial_state();
    let mut att = asmc_plants::landing::AttitudeState::default();
    let steps = (p.t_end / p.dt).round() as usize + 1;
    let mut trace = Vec::with_capacity(steps.min(1 << 20));
    let mut stop = LandingStop::TimedOut;
    let mut landing_time = None;
    let (mut c1, mut c2, mut sat) = (0usize, 0usize, 0usize);
    let mut last_t = 0.0;
    for k in 0..steps {
        let t = k as f64 * p.dt;
        last_t = t;
        let view = p.camera.virtual_view(&quad, &p.target, t);
        // `!(> 0)` also refuses a NaN depth.
        if !(view.depth > 0.0
            && view
                .features
                .iter()
                .chain(&view.flow)
                .all(|v| v.is_finite()))
        {
            stop = LandingStop::PadNotInView;
            break;
        }
        let Ok((out, cs_next)) = ctrl.step(&cs, t, &view) else {
            stop = LandingStop::ControllerRefused;
            break;
        };
        if !(out.a_cd.iter().all(|v| v.is_finite()) && out.a_cd.norm() <= ACCELERATION_BOUND) {
            stop = LandingStop::AccelerationBound;
            break;
        }
        let yaw_error = -view.features.w + s_star_full.w;
        let Ok((cmd, att_next)) = inner.step(&att, &quad, &out.a_cd, yaw_error) else {
            stop = LandingStop::AttitudeDiverged;
            break;
        };
        c1 += usize::from(out.outer_clamped);
        c2 += usize::from(out.inner_clamped);
        sat += usize::from(cmd.saturated);
        let next = plant.step(&quad, &cmd.command);
        trace.push(LandingRow {
            t,
            state: arr(&quad.0),
            command: [
                cmd.command.torque.x,
                cmd.command.torque.y,
                cmd.command.torque.z,
                cmd.command.thrust,
            ],
            target: arr(&p.target.position(t)),
            a_cd: arr(&out.a_cd),
            p1: arr(&out.p1),
            e1: arr(&out.e1),
            p2: arr(&out.p2),
            e2: arr(&out.e2),
            h_d: arr(&out.h_d),
            kappa: arr(&cs_next.kappa()),
            sigma: arr(&out.sigma),
            image: view.points.map(|q| [q.x, q.y]),
        });
        cs = cs_next;
        att = att_next;
        quad = next;
        if !quad.0.iter().all(|v| v.is_finite()) {
            stop = LandingStop::NonFinite;
            break;
        }
        if (quad.position() - p.target.position(t)).norm() <= p.touchdown_distance {
            stop = LandingStop::Landed;
            landing_time = Some(t);
            break;
        }
    }
    let rel = quad.velocity() - p.target.velocity;
    let kappas = trace.iter().flat_map(|r| r.kappa);
    let kappa0 = gains.kappa0.iter().copied();
    let (kappa_min, kappa_max) = kappas
        .chain(kappa0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let ratio = |e: &[f64], q: &[f64]| {
        e.iter()
            .zip(q)
            .map(|(e, q)| (e / q).abs())
            .fold(0.0, f64::max)
    };
    let report = LandingReport {
        stop,
        samples: trace.len(),
        dt: p.dt,
        landing_time_s: landing_time,
        final_distance_m: (quad.position() - p.target.position(last_t)).norm(),
        touchdown_relative_speed: rel.norm(),
        touchdown_vertical_speed: rel.z,
        visibility_funnel_max: trace
            .iter()
            .map(|r| ratio(&r.e1, &r.p1))
            .fold(0.0, f64::max),
        flow_funnel_max: trace
            .iter()
            .map(|r| ratio(&r.e2, &r.p2))
            .fold(0.0, f64::max),
        visibility_clamps: c1,
        flow_clamps: c2,
        kappa_min,
        kappa_max,
        saturated_samples: sat,
    };
    Ok(LandingRun {
        report,
        desired_image: desired.map(|q| [q.x, q.y]),
        trace,
        final_state: arr(&quad.0),
    })
}

/// The CSV header of [`csv_text`] (the columns of the lab's run exported the same way).
pub const CSV_HEADER: &str = "t,px,py,pz,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,tau_x,tau_y,tau_z,thrust,tx,ty,tz,ax_cd,ay_cd,az_cd,p1x,p1y,e1x,e1y,p2x,p2y,p2z,e2x,e2y,e2z,hdx,hdy,hdz,kappa_x,kappa_y,kappa_z,sigma_x,sigma_y,sigma_z";

/// The trace as CSV text: one line per period, [`CSV_HEADER`] first, shortest round-trip
/// decimal numbers.
pub fn csv_text(run: &LandingRun) -> String {
    let mut out = String::with_capacity(run.trace.len() * 600);
    out.push_str(CSV_HEADER);
    out.push('\n');
    for r in &run.trace {
        let cols = std::iter::once(r.t)
            .chain(r.state)
            .chain(r.command)
            .chain(r.target)
            .chain(r.a_cd)
            .chain(r.p1)
            .chain(r.e1)
            .chain(r.p2)
            .chain(r.e2)
            .chain(r.h_d)
            .chain(r.kappa)
            .chain(r.sigma);
        let line: Vec<String> = cols.map(|v| format!("{v:?}")).collect();
        out.push_str(&line.join(","));
        out.push('\n');
    }
    out
}

/// The first line of a report: the controller, the start and the pad's velocity, and whether
/// every setting is the lab's first configuration's.
pub fn run_heading(controller: &str, p: &LandingParams) -> String {
    let (x, v) = (p.initial_position, p.target.velocity);
    let which = if *p == LandingParams::lab() {
        " (the lab's first configuration)"
    } else {
        ""
    };
    format!(
        "{controller} from ({}, {}, {}) m, the pad moving at ({}, {}, {}) m/s{which}\n\n",
        x.x, x.y, x.z, v.x, v.y, v.z
    )
}

/// The report as a markdown table, under [`run_heading`]'s line for the run's parameters.
pub fn report_markdown(r: &LandingReport, p: &LandingParams) -> String {
    let mut out = run_heading("PLASMC landing", p);
    out.push_str("| quantity | value |\n|---|---|\n");
    let landing = r
        .landing_time_s
        .map_or("—".to_string(), |t| format!("{t:.2} s"));
    let rows = [
        ("stop", format!("{:?}", r.stop)),
        ("landing time", landing),
        ("final distance", format!("{:.4} m", r.final_distance_m)),
        (
            "touchdown relative speed",
            format!("{:.4} m/s", r.touchdown_relative_speed),
        ),
        (
            "visibility funnel max abs(e1)/p1",
            format!("{:.4}", r.visibility_funnel_max),
        ),
        (
            "flow funnel max abs(e2)/p2",
            format!("{:.4}", r.flow_funnel_max),
        ),
        (
            "clamped samples (visibility, flow)",
            format!("{}, {}", r.visibility_clamps, r.flow_clamps),
        ),
        (
            "kappa range",
            format!("[{:.4}, {:.4}]", r.kappa_min, r.kappa_max),
        ),
        ("saturated samples", r.saturated_samples.to_string()),
    ];
    for (k, v) in rows {
        out.push_str(&format!("| {k} | {v} |\n"));
    }
    out
}

/// The settings of `asmc landing`: the lab's plant with the options applied.
pub fn landing_params(a: &crate::cli::LandingArgs) -> Result<LandingParams, String> {
    use crate::cli::LandingIntegratorArg;
    if !(a.fs.is_finite() && a.fs >= 10.0 && a.fs <= 10_000.0) {
        return Err(format!(
            "invalid --fs = {}: must be in [10, 10000] Hz",
            a.fs
        ));
    }
    if !(a.t_end.is_finite() && a.t_end > 0.0 && a.t_end * a.fs <= 1e6) {
        return Err(format!(
            "invalid --t-end = {}: must be > 0 with at most 1e6 periods",
            a.t_end
        ));
    }
    let mut p = LandingParams::lab();
    p.target.velocity = Vector3::from(a.target_velocity);
    p.initial_position = Vector3::from(a.initial);
    p.integrator = match a.integrator {
        LandingIntegratorArg::Rk5 => BodyIntegrator::Rk5,
        LandingIntegratorArg::Rk4 => BodyIntegrator::Rk4,
    };
    p.dt = 1.0 / a.fs;
    p.t_end = a.t_end;
    p.validate().map_err(|e| {
        let e = e.to_string();
        if e.contains("initial_position") {
            format!("--initial: {e}")
        } else {
            e
        }
    })?;
    Ok(p)
}

/// The `asmc landing` program: the run, then the CSV and figures if asked, then the report.
pub fn landing_program(a: &crate::cli::LandingArgs) -> Result<(), crate::program::ProgramError> {
    use crate::atomic::{check_output_dir, check_output_file, write_text_atomically};
    use crate::cli::IbvsFormat;
    use crate::program::ProgramError;
    use crate::progress::StderrPolicy;
    let usage = |e: String| ProgramError::Usage(e);
    let params = landing_params(a).map_err(usage)?;
    if let Some(path) = &a.csv {
        check_output_file("--csv", path).map_err(usage)?;
    }
    if let Some(dir) = &a.plots {
        check_output_dir("--plots", dir).map_err(usage)?;
    }
    if a.controller == crate::cli::LandingControllerArg::Lin2022 {
        return lin2022_program(a, &params);
    }
    let update = match a.state_update {
        None | Some(crate::cli::StateUpdateArg::Lab) => StateUpdate::Lab,
        Some(crate::cli::StateUpdateArg::Asmc) => StateUpdate::Asmc,
    };
    let run = simulate_landing(&params, &PlasmcGains::lab(), update).map_err(usage)?;
    let notes = StderrPolicy::detect(a.quiet).shows_notes();
    if let Some(path) = &a.csv {
        write_text_atomically(path, &csv_text(&run)).map_err(|e| {
            ProgramError::Output(format!("cannot write --csv {}: {e}", path.display()))
        })?;
        if notes {
            eprintln!("wrote {}", path.display());
        }
    }
    if let Some(dir) = &a.plots {
        let path = crate::landing_plots::write_landing_figure(&run, dir).map_err(|e| {
            ProgramError::Output(format!("cannot write figures into {}: {e}", dir.display()))
        })?;
        if notes {
            eprintln!("wrote {}", path.display());
        }
    }
    match a.format {
        IbvsFormat::Json => crate::program::report(&format!(
            "{}\n",
            serde_json::to_string_pretty(&run.report).expect("a report serialises")
        )),
        IbvsFormat::Markdown => crate::program::report(&report_markdown(&run.report, &params)),
    }
}

/// `asmc landing --controller lin2022`: the baseline's run, its CSV, its report.
fn lin2022_program(
    a: &crate::cli::LandingArgs,
    params: &LandingParams,
) -> Result<(), crate::program::ProgramError> {
    use crate::atomic::write_text_atomically;
    use crate::cli::IbvsFormat;
    use crate::program::ProgramError;
    use crate::progress::StderrPolicy;
    if a.state_update.is_some() {
        return Err(ProgramError::Usage(
            "--state-update applies to --controller plasmc only".to_string(),
        ));
    }
    if a.plots.is_some() {
        return Err(ProgramError::Usage(
            "--plots draws PLASMC runs only (--controller plasmc)".to_string(),
        ));
    }
    let run = simulate_lin2022(params, &Lin2022Gains::lab()).map_err(ProgramError::Usage)?;
    if let Some(path) = &a.csv {
        write_text_atomically(path, &lin2022_csv_text(&run)).map_err(|e| {
            ProgramError::Output(format!("cannot write --csv {}: {e}", path.display()))
        })?;
        if StderrPolicy::detect(a.quiet).shows_notes() {
            eprintln!("wrote {}", path.display());
        }
    }
    match a.format {
        IbvsFormat::Json => crate::program::report(&format!(
            "{}\n",
            serde_json::to_string_pretty(&run.report).expect("a report serialises")
        )),
        IbvsFormat::Markdown => crate::program::report(&lin2022_markdown(&run.report, params)),
    }
}
