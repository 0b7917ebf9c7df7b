//! The lab's baseline Lin et al. 2022 (IEEE TII, "Low-complexity control for vision-based
//! landing of quadrotor UAV on unknown moving platform"), as the lab configures it: a
//! two-stage prescribed-performance position controller over the relative position, then the
//! geometric attitude loop ([`geometric_attitude`]).
//!
//! ```text
//! e_p = (p - p_t) - r_d,   rho_p(t) = (rho_p0 - rho_inf) e^{-l_p t} + rho_inf   (per axis)
//! xi = e/rho clamped to [-0.999, 0.999],  eps = 1/2 ln((1 + xi)/(1 - xi)),  q = 1/(1 - xi^2)
//! v_hat = -k1 q_p eps_p,   e_v = v - v_hat  (funnel rho_v likewise)
//! F = -k2 q_v eps_v - m g e3                                 (to the attitude loop)
//! rho_p0 = |e_p(0)| + margin_p,  rho_v0 = |v(0) - v_hat(0)| + margin_v
//! ```
//!
//! Each funnel is [`ChannelFunnel`] in its [`BarrierForm::Half`] form (`eps` of the equations),
//! and `q = rho / J` from the map's Jacobian `J = dx/d eps`.

use asmc_constraints::{BarrierForm, ChannelFunnel, ConstraintMap};
use asmc_plants::landing::{
    geometric_attitude, GeometricGains, LandingParams, LandingPlant, QuadState,
};
use nalgebra::Vector3;

/// The clamp of `xi = e/rho` (the lab's `+-0.999`).
pub const LIN_CLAMP: f64 = 0.999;

/// The baseline's gains (the lab's `K_Lin2022`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lin2022Gains {
    /// Position stage gain `k1`.
    pub k1: f64,
    /// Velocity stage gain `k2`.
    pub k2: f64,
    /// `rho_inf` of the position funnel.
    pub rho_inf_p: f64,
    /// `rho_inf` of the velocity funnel.
    pub rho_inf_v: f64,
    /// Decay rate of the position funnel (1/s).
    pub l_p: f64,
    /// Decay rate of the velocity funnel (1/s).
    pub l_v: f64,
    /// Added to `|e_p(0)|` for `rho_p0`.
    pub margin_p: f64,
    /// Added to `|e_v(0)|` for `rho_v0`.
    pub margin_v: f64,
    /// The desired relative position `r_d` (m).
    pub r_d: Vector3<f64>,
    /// The desired heading (rad).
    pub psi_d: f64,
    /// The attitude loop's gains.
    pub attitude: GeometricGains,
}

impl Lin2022Gains {
    /// The lab's values: `k1 = 0.3`, `k2 = 3`, `rho_inf = 0.05`, `l = 0.05`, margins `1`,
    /// `r_d = 0`, `psi_d = 0`, [`GeometricGains::lab`].
    pub fn lab() -> Self {
        Self {
            k1: 0.3,
            k2: 3.0,
            rho_inf_p: 0.05,
            rho_inf_v: 0.05,
            l_p: 0.05,
            l_v: 0.05,
            margin_p: 1.0,
            margin_v: 1.0,
            r_d: Vector3::zeros(),
            psi_d: 0.0,
            attitude: GeometricGains::lab(),
        }
    }
}

/// One stage's transformed error: `eps`, `q = 1/(1 - xi^2)` and whether a channel was clamped.
fn transformed(
    funnel: &ChannelFunnel<f64, 3>,
    e: &Vector3<f64>,
    t: f64,
) -> Result<(Vector3<f64>, Vector3<f64>, bool), String> {
    let p = funnel.p(t);
    let wall = p * LIN_CLAMP;
    let x = Vector3::from_fn(|k, _| e[k].clamp(-wall[k], wall[k]));
    let eps = funnel.to_unconstrained(&x, t).map_err(|e| e.to_string())?;
    let q = p.component_div(&funnel.jacobian(&eps, t));
    Ok((eps, q, x != *e))
}

/// The baseline with its funnels, fixed at the first sample from the initial errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lin2022 {
    gains: Lin2022Gains,
    position: ChannelFunnel<f64, 3>,
    velocity: ChannelFunnel<f64, 3>,
}

/// One sample's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lin2022Output {
    /// The command to the body.
    pub command: asmc_plants::landing::BodyCommand,
    /// The desired acceleration `F/m`.
    pub a_cd: Vector3<f64>,
    /// `rho_p(t)` and the position error.
    pub rho_p: Vector3<f64>,
    /// The position error `e_p`.
    pub e_p: Vector3<f64>,
    /// `rho_v(t)`.
    pub rho_v: Vector3<f64>,
    /// The velocity error `e_v = v - v_hat`.
    pub e_v: Vector3<f64>,
    /// A channel of either stage was clamped.
    pub clamped: bool,
}

impl Lin2022 {
    /// The baseline for the plant's initial state and the pad's initial position; the funnels'
    /// initial widths follow from the initial errors. `Err` names a refused gain.
    pub fn new(gains: Lin2022Gains, plant: &LandingPlant) -> Result<Self, String> {
        for (name, v) in [
            ("k1", gains.k1),
            ("k2", gains.k2),
            ("rho_inf_p", gains.rho_inf_p),
            ("rho_inf_v", gains.rho_inf_v),
            ("l_p", gains.l_p),
            ("l_v", gains.l_v),
            ("margin_p", gains.margin_p),
            ("margin_v", gains.margin_v),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("invalid {name} = {v}: must be > 0"));
            }
        }
        gains.attitude.validate().map_err(|e| e.to_string())?;
        let p = plant.params();
        let s0 = plant.initial_state();
        let e_p = (s0.position() - p.target.position(0.0)) - gains.r_d;
        let funnel = |p0: Vector3<f64>, inf: f64, l: f64| {
            ChannelFunnel::new(
                p0,
                Vector3::repeat(inf),
                Vector3::repeat(l),
                BarrierForm::Half,
            )
            .map_err(|e| e.to_string())
        };
        let position = funnel(
            e_p.abs().add_scalar(gains.margin_p),
            gains.rho_inf_p,
            gains.l_p,
        )?;
        let (eps, q, _) = transformed(&position, &e_p, 0.0)?;
        let v_hat = -q.component_mul(&eps) * gains.k1;
        let velocity = funnel(
            (s0.velocity() - v_hat).abs().add_scalar(gains.margin_v),
            gains.rho_inf_v,
            gains.l_v,
        )?;
        Ok(Self {
            gains,
            position,
            velocity,
        })
    }

    /// One sample at `t`; `Err` if a funnel refuses (a non-finite error).
    pub fn step(
        &self,
        plant: &LandingPlant,
        quad: &QuadState,
        t: f64,
    ) -> Result<Lin2022Output, String> {
        let p = plant.params();
        let g = &self.gains;
        let e_p = (quad.position() - p.target.position(t)) - g.r_d;
        let (eps_p, q_p, c1) = transformed(&self.position, &e_p, t)?;
        let v_hat = -q_p.component_mul(&eps_p) * g.k1;
        let e_v = quad.velocity() - v_hat;
        let (eps_v, q_v, c2) = transformed(&self.velocity, &e_v, t)?;
        let m = p.body.mass;
        let force = -q_v.component_mul(&eps_v) * g.k2 - Vector3::new(0.0, 0.0, m * p.body.gravity);
        let out = geometric_attitude(&p.body, &p.limits, &g.attitude, quad, &force, g.psi_d);
        Ok(Lin2022Output {
            command: out.command,
            a_cd: force / m,
            rho_p: self.position.p(t),
            e_p,
            rho_v: self.velocity.p(t),
            e_v,
            clamped: c1 || c2,
        })
    }
}

/// One recorded period of the baseline.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Lin2022Row {
    /// Time at the start of the period (s).
    pub t: f64,
    /// The body's state at `t`.
    pub state: [f64; 13],
    /// The command held over the period: torque (N m), thrust (N).
    pub command: [f64; 4],
    /// The pad's position at `t`.
    pub target: [f64; 3],
    /// `F/m`.
    pub a_cd: [f64; 3],
    /// The position funnel.
    pub rho_p: [f64; 3],
    /// The position error.
    pub e_p: [f64; 3],
    /// The velocity funnel.
    pub rho_v: [f64; 3],
    /// The velocity error.
    pub e_v: [f64; 3],
}

/// The report of a baseline run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Lin2022Report {
    /// Why the run ended.
    pub stop: super::LandingStop,
    /// Control periods run.
    pub samples: usize,
    /// The control period (s).
    pub dt: f64,
    /// As [`super::LandingReport::landing_time_s`].
    pub landing_time_s: Option<f64>,
    /// The distance to the pad's centre at the end (m).
    pub final_distance_m: f64,
    /// `||v - v_t||` at the end (m/s).
    pub touchdown_relative_speed: f64,
    /// `max_t max_k |e_pk| / rho_pk`.
    pub position_funnel_max: f64,
    /// `max_t max_k |e_vk| / rho_vk`.
    pub velocity_funnel_max: f64,
    /// Samples with a clamped channel.
    pub clamped_samples: usize,
}

/// A baseline run: report, trace and the final state.
#[derive(Debug, Clone, PartialEq)]
pub struct Lin2022Run {
    /// The report.
    pub report: Lin2022Report,
    /// Every period.
    pub trace: Vec<Lin2022Row>,
    /// The body's state at the end.
    pub final_state: [f64; 13],
}

fn arr3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Runs the baseline on the plant of `params`: at each period the baseline, one integrator
/// step with the command held; stops at touchdown, at `t_end`, or at the lab's safety bound on
/// `||F/m||`.
pub fn simulate_lin2022(
    params: &LandingParams,
    gains: &Lin2022Gains,
) -> Result<Lin2022Run, String> {
    use super::{LandingStop, ACCELERATION_BOUND};
    let plant = LandingPlant::new(*params).map_err(|e| e.to_string())?;
    let p = plant.params();
    let ctrl = Lin2022::new(*gains, &plant)?;
    let mut quad = plant.initial_state();
    let steps = (p.t_end / p.dt).round() as usize + 1;
    let mut trace = Vec::with_capacity(steps.min(1 << 20));
    let mut stop = LandingStop::TimedOut;
    let (mut landing_time, mut clamps, mut last_t) = (None, 0usize, 0.0);
    for k in 0..steps {
        let t = k as f64 * p.dt;
        last_t = t;
        let Ok(out) = ctrl.step(&plant, &quad, t) else {
            stop = LandingStop::ControllerRefused;
            break;
        };
        if !(out.a_cd.iter().all(|v| v.is_finite()) && out.a_cd.norm() <= ACCELERATION_BOUND) {
            stop = LandingStop::AccelerationBound;
            break;
        }
        clamps += usize::from(out.clamped);
        let next = plant.step(&quad, &out.command);
        let c = out.command;
        trace.push(Lin2022Row {
            t,
            state: quad.0.into(),
            command: [c.torque.x, c.torque.y, c.torque.z, c.thrust],
            target: arr3(&p.target.position(t)),
            a_cd: arr3(&out.a_cd),
            rho_p: arr3(&out.rho_p),
            e_p: arr3(&out.e_p),
            rho_v: arr3(&out.rho_v),
            e_v: arr3(&out.e_v),
        });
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
    let ratio =
        |e: &[f64; 3], r: &[f64; 3]| (0..3).map(|k| (e[k] / r[k]).abs()).fold(0.0, f64::max);
    let report = Lin2022Report {
        stop,
        samples: trace.len(),
        dt: p.dt,
        landing_time_s: landing_time,
        final_distance_m: (quad.position() - p.target.position(last_t)).norm(),
        touchdown_relative_speed: (quad.velocity() - p.target.velocity).norm(),
        position_funnel_max: trace
            .iter()
            .map(|r| ratio(&r.e_p, &r.rho_p))
            .fold(0.0, f64::max),
        velocity_funnel_max: trace
            .iter()
            .map(|r| ratio(&r.e_v, &r.rho_v))
            .fold(0.0, f64::max),
        clamped_samples: clamps,
    };
    Ok(Lin2022Run {
        report,
        trace,
        final_state: quad.0.into(),
    })
}

/// The CSV header of [`lin2022_csv_text`].
pub const LIN2022_CSV_HEADER: &str = "t,px,py,pz,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,tau_x,tau_y,tau_z,thrust,tx,ty,tz,ax_cd,ay_cd,az_cd,rho_px,rho_py,rho_pz,e_px,e_py,e_pz,rho_vx,rho_vy,rho_vz,e_vx,e_vy,e_vz";

/// The baseline's trace as CSV text ([`LIN2022_CSV_HEADER`] first).
pub fn lin2022_csv_text(run: &Lin2022Run) -> String {
    let mut out = String::with_capacity(run.trace.len() * 500);
    out.push_str(LIN2022_CSV_HEADER);
    out.push('\n');
    for r in &run.trace {
        let cols = std::iter::once(r.t)
            .chain(r.state)
            .chain(r.command)
            .chain(r.target)
            .chain(r.a_cd)
            .chain(r.rho_p)
            .chain(r.e_p)
            .chain(r.rho_v)
            .chain(r.e_v);
        let line: Vec<String> = cols.map(|v| format!("{v:?}")).collect();
        out.push_str(&line.join(","));
        out.push('\n');
    }
    out
}

/// The baseline's report as a markdown table, under the run's heading
/// ([`run_heading`](crate::landing::run_heading)).
pub fn lin2022_markdown(r: &Lin2022Report, p: &LandingParams) -> String {
    let mut out = crate::landing::run_heading("Lin 2022 PPC baseline (the lab's gains)", p);
    out.push_str("| quantity | value |\n|---|---|\n");
    let rows = [
        ("stop", format!("{:?}", r.stop)),
        (
            "landing time",
            r.landing_time_s
                .map_or("—".to_string(), |t| format!("{t:.2} s")),
        ),
        ("periods run", r.samples.to_string()),
        ("final distance", format!("{:.4} m", r.final_distance_m)),
        (
            "final relative speed",
            format!("{:.4} m/s", r.touchdown_relative_speed),
        ),
        (
            "position funnel max abs(e_p)/rho_p",
            format!("{:.4}", r.position_funnel_max),
        ),
        (
            "velocity funnel max abs(e_v)/rho_v",
            format!("{:.4}", r.velocity_funnel_max),
        ),
        ("clamped samples", r.clamped_samples.to_string()),
    ];
    for (k, v) in rows {
        out.push_str(&format!("| {k} | {v} |\n"));
    }
    out
}
