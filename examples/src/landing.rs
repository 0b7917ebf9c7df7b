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

use asmc_plants::landing::{
    integrate_step, BodyIntegrator, LandingParams, LandingPlant, QuadState,
};
use nalgebra::{SVector, Vector2, Vector3};
use serde::Serialize;

/// The clamp of `S = e/p` inside the open interval `(-1, 1)`.
pub const FUNNEL_CLAMP: f64 = 1e-6;

/// The bound on `||a_cd||` beyond which the run stops (m/s^2; the lab's safety check).
pub const ACCELERATION_BOUND: f64 = 1e2;

/// An exponential performance function per channel, `p(t) = (p0 - pinf) e^{-gamma t} + pinf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Funnel<const N: usize> {
    /// `p(0)` per channel.
    pub p0: [f64; N],
    /// `p(inf)` per channel.
    pub p_inf: [f64; N],
    /// The rate `gamma` per channel (1/s).
    pub gamma: [f64; N],
}

impl<const N: usize> Funnel<N> {
    /// `p(t)` and `p'(t)`.
    pub fn at(&self, t: f64) -> (SVector<f64, N>, SVector<f64, N>) {
        let e = SVector::<f64, N>::from_fn(|j, _| (-self.gamma[j] * t).exp());
        (
            SVector::from_fn(|j, _| e[j] * (self.p0[j] - self.p_inf[j]) + self.p_inf[j]),
            SVector::from_fn(|j, _| -self.gamma[j] * e[j] * (self.p0[j] - self.p_inf[j])),
        )
    }

    fn validate(&self, name: &str) -> Result<(), String> {
        for j in 0..N {
            for (field, v) in [
                ("p0", self.p0[j]),
                ("p_inf", self.p_inf[j]),
                ("gamma", self.gamma[j]),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(format!("invalid {name}.{field}[{j}] = {v}: must be > 0"));
                }
            }
            if self.p_inf[j] > self.p0[j] {
                return Err(format!(
                    "invalid {name}.p_inf[{j}] = {}: must be <= {name}.p0[{j}] = {}",
                    self.p_inf[j], self.p0[j]
                ));
            }
        }
        Ok(())
    }
}

/// The log-barrier map of a per-channel funnel at one instant: `S`, `zeta`, `G`, and whether a
/// channel was clamped.
struct Barrier<const N: usize> {
    s: SVector<f64, N>,
    zeta: SVector<f64, N>,
    g: SVector<f64, N>,
    clamped: bool,
    ratio: f64,
}

fn barrier<const N: usize>(e: &SVector<f64, N>, p: &SVector<f64, N>) -> Barrier<N> {
    let raw = e.component_div(p);
    let s = raw.map(|v| v.clamp(-1.0 + FUNNEL_CLAMP, 1.0 - FUNNEL_CLAMP));
    let zeta = s.map(|v| ((1.0 + v) / (1.0 - v)).ln());
    let g = SVector::from_fn(|j, _| {
        let ez = zeta[j].exp();
        (ez + 1.0).powi(2) / (2.0 * ez * p[j])
    });
    Barrier {
        clamped: raw != s,
        ratio: raw.amax(),
        s,
        zeta,
        g,
    }
}

/// PLASMC's gains (the lab's `K_PLASMC`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlasmcGains {
    /// The visibility funnel on the centroid error `(x_g, y_g)`.
    pub visibility: Funnel<2>,
    /// Outer PID on `zeta_1`: proportional.
    pub zp: [f64; 2],
    /// Outer PID: integral.
    pub zi: [f64; 2],
    /// Outer PID: derivative.
    pub zd: [f64; 2],
    /// The optic-flow funnel on `h - h_d`.
    pub flow: Funnel<3>,
    /// The PI surface's `Omega`.
    pub omega: [f64; 3],
    /// The linear gain `Gamma`.
    pub gamma: [f64; 3],
    /// The leakage `P` of `kappa`.
    pub leakage: [f64; 3],
    /// The adaptation rate `N` of `kappa`.
    pub rate: [f64; 3],
    /// `kappa(0)`.
    pub kappa0: [f64; 3],
    /// The boundary-layer widths `E` of `sat(E^{-1} sigma)`.
    pub width: [f64; 3],
    /// The desired vertical optic flow `h_rd` (1/s; negative descends).
    pub h_rd: f64,
}

impl PlasmcGains {
    /// The lab's gains: visibility funnel from half the image (`120/135`, `160/135`) to `0.2`
    /// at rate `0.5`, `zp = 7.5`, `zi = 0.1`, `zd = 3`; flow funnel `10 -> 1` at `0.5`;
    /// `Omega = (0.005, 0.005, 0.01)`, `Gamma = (0.2, 0.2, 0.1)`, `P = (2, 2, 5)`, `N = 0.05`,
    /// `kappa(0) = 0.1`, `E = (1.5, 1.5, 0.5)`, `h_rd = -1`.
    pub fn lab() -> Self {
        Self {
            visibility: Funnel {
                p0: [240.0 / 2.0 / 135.0, 320.0 / 2.0 / 135.0],
                p_inf: [0.2; 2],
                gamma: [0.5; 2],
            },
            zp: [7.5; 2],
            zi: [0.1; 2],
            zd: [3.0; 2],
            flow: Funnel {
                p0: [10.0; 3],
                p_inf: [1.0; 3],
                gamma: [0.5; 3],
            },
            omega: [0.005, 0.005, 0.01],
            gamma: [0.2, 0.2, 0.1],
            leakage: [2.0, 2.0, 5.0],
            rate: [0.05; 3],
            kappa0: [0.1; 3],
            width: [1.5, 1.5, 0.5],
            h_rd: -1.0,
        }
    }

    /// Checks the gains: funnels as [`Funnel`] needs, finite non-negative PID and gains,
    /// positive widths and rates, `h_rd` finite.
    pub fn validate(&self) -> Result<(), String> {
        self.visibility.validate("visibility")?;
        self.flow.validate("flow")?;
        let two = [("zp", self.zp), ("zi", self.zi), ("zd", self.zd)];
        for (name, v) in two {
            for (j, x) in v.iter().enumerate() {
                if !(x.is_finite() && *x >= 0.0) {
                    return Err(format!("invalid {name}[{j}] = {x}: must be >= 0"));
                }
            }
        }
        let three = [
            ("omega", self.omega, false),
            ("gamma", self.gamma, false),
            ("leakage", self.leakage, false),
            ("rate", self.rate, true),
            ("kappa0", self.kappa0, false),
            ("width", self.width, true),
        ];
        for (name, v, strict) in three {
            for (j, x) in v.iter().enumerate() {
                let ok = x.is_finite() && if strict { *x > 0.0 } else { *x >= 0.0 };
                if !ok {
                    let rule = if strict { "> 0" } else { ">= 0" };
                    return Err(format!("invalid {name}[{j}] = {x}: must be {rule}"));
                }
            }
        }
        if !self.h_rd.is_finite() {
            return Err(format!("invalid h_rd = {}: must be finite", self.h_rd));
        }
        Ok(())
    }
}

/// The lab's four-tap smoothed difference: the last four backward differences with weights
/// `0.1, 0.2, 0.3, 0.4` (oldest first), zeros before the run.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Smoothed<const N: usize> {
    taps: [SVector<f64, N>; 3],
}

impl<const N: usize> Smoothed<N> {
    fn new() -> Self {
        Self {
            taps: [SVector::zeros(); 3],
        }
    }
    fn push(&mut self, d: SVector<f64, N>) -> SVector<f64, N> {
        let out = self.taps[0] * 0.1 + self.taps[1] * 0.2 + self.taps[2] * 0.3 + d * 0.4;
        self.taps = [self.taps[1], self.taps[2], d];
        out
    }
}

/// PLASMC's memory between samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlasmcState {
    started: bool,
    zeta1: Vector2<f64>,
    izeta1: Vector2<f64>,
    dzeta1: Smoothed<2>,
    zeta2: Vector3<f64>,
    izeta2: Vector3<f64>,
    h_d: Vector3<f64>,
    dh_d: Smoothed<3>,
    /// The per-axis adaptive gain `kappa`.
    pub kappa: Vector3<f64>,
}

/// What PLASMC computed at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlasmcOutput {
    /// The commanded inertial acceleration `a_cd` (including gravity's compensation).
    pub a_cd: Vector3<f64>,
    /// The commanded acceleration in the virtual frame.
    pub a_virtual: Vector3<f64>,
    /// Outer funnel `p_1` and error `e_1`.
    pub p1: Vector2<f64>,
    /// Outer error `s_xy - s*_xy`.
    pub e1: Vector2<f64>,
    /// Inner funnel `p_2`.
    pub p2: Vector3<f64>,
    /// Inner error `h - h_d`.
    pub e2: Vector3<f64>,
    /// The desired optic flow.
    pub h_d: Vector3<f64>,
    /// The surface `sigma`.
    pub sigma: Vector3<f64>,
    /// `max_j |e_1j| / p_1j` before the clamp.
    pub outer_ratio: f64,
    /// `max_j |e_2j| / p_2j` before the clamp.
    pub inner_ratio: f64,
    /// The outer stage clamped a channel.
    pub outer_clamped: bool,
    /// The inner stage clamped a channel.
    pub inner_clamped: bool,
}

/// PLASMC with its gains, the desired features and the sample period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plasmc {
    gains: PlasmcGains,
    s_star: Vector2<f64>,
    gravity: f64,
    dt: f64,
}

impl Plasmc {
    /// PLASMC for desired centroid `s_star`, gravity `gravity` (m/s^2), period `dt` (s).
    pub fn new(
        gains: PlasmcGains,
        s_star: Vector2<f64>,
        gravity: f64,
        dt: f64,
    ) -> Result<Self, String> {
        gains.validate()?;
        Ok(Self {
            gains,
            s_star,
            gravity,
            dt,
        })
    }

    /// The state at the first sample.
    pub fn initial_state(&self) -> PlasmcState {
        PlasmcState {
            started: false,
            zeta1: Vector2::zeros(),
            izeta1: Vector2::zeros(),
            dzeta1: Smoothed::new(),
            zeta2: Vector3::zeros(),
            izeta2: Vector3::zeros(),
            h_d: Vector3::zeros(),
            dh_d: Smoothed::new(),
            kappa: Vector3::from(self.gains.kappa0),
        }
    }

    /// One sample at `t` from the virtual view's features `s`, flow `h`, rate `w` and frame
    /// `R_V` (the equations of the module's doc).
    pub fn step(
        &self,
        state: &PlasmcState,
        t: f64,
        view: &asmc_plants::landing::VirtualView,
    ) -> (PlasmcOutput, PlasmcState) {
        let k = &self.gains;
        let dt = self.dt;
        let mut next = *state;
        let s = view.features.xyz();
        let (h, w) = (view.flow, view.rate);
        let w_dot = Vector3::zeros();
        // Outer (visibility) stage.
        let (p1, dp1) = k.visibility.at(t);
        let e1 = view.features.xy() - self.s_star;
        let b1 = barrier(&e1, &p1);
        let dzeta1 = if state.started {
            next.izeta1 = state.izeta1 + (state.zeta1 + b1.zeta) * (dt / 2.0);
            next.dzeta1.push((b1.zeta - state.zeta1) / dt)
        } else {
            next.izeta1 = b1.zeta * dt;
            next.dzeta1.push(Vector2::zeros())
        };
        next.zeta1 = b1.zeta;
        let zeta1_rate = -Vector2::from(k.zp).component_mul(&b1.zeta)
            - Vector2::from(k.zi).component_mul(&next.izeta1)
            - Vector2::from(k.zd).component_mul(&dzeta1);
        let ds = zeta1_rate.component_div(&b1.g) + b1.s.component_mul(&dp1);
        let ws = w.cross(&s);
        let h_d = Vector3::new(ds.x, ds.y, 0.0) + ws + s * (k.h_rd - ws.z);
        // Inner (optic-flow) stage.
        let (p2, dp2) = k.flow.at(t);
        let e2 = h - h_d;
        let b2 = barrier(&e2, &p2);
        let omega = Vector3::from(k.omega);
        let dh_d = if state.started {
            next.izeta2 = state.izeta2 + (state.zeta2 + b2.zeta) * (dt / 2.0);
            next.dh_d.push((h_d - state.h_d) / dt)
        } else {
            next.izeta2 = b2.zeta * dt;
            next.dh_d.push(Vector3::zeros())
        };
        next.zeta2 = b2.zeta;
        next.h_d = h_d;
        let sigma = b2.zeta + omega.component_mul(&next.izeta2);
        let c = w_dot.cross(&s) + w.cross(&ws) + w.cross(&h) * 2.0 - h * (h + ws).z - dh_d;
        let theta =
            -c + b2.s.component_mul(&dp2) - omega.component_mul(&b2.zeta).component_div(&b2.g);
        let theta_norm = (theta.norm_squared() + 3.0).sqrt();
        let rate = Vector3::from(k.rate);
        let drive = (b2.g.component_mul(&sigma.abs()) * theta_norm).component_mul(&rate);
        let decay = rate.component_mul(&Vector3::from(k.leakage));
        next.kappa = integrate_step(
            BodyIntegrator::Rk5,
            |kap: &Vector3<f64>| drive - decay.component_mul(kap),
            &state.kappa,
            dt,
        );
        let sat = sigma
            .component_div(&Vector3::from(k.width))
            .map(|v| v.clamp(-1.0, 1.0));
        let u_sw = -Vector3::from(k.gamma).component_mul(&sigma)
            - sat.component_mul(&b2.g).component_mul(&next.kappa) * theta_norm;
        let u_eq = b2.g.component_mul(&theta);
        let a_virtual = -(u_sw + u_eq).component_div(&b2.g);
        let a_cd = view.r_v * a_virtual - Vector3::new(0.0, 0.0, self.gravity);
        next.started = true;
        (
            PlasmcOutput {
                a_cd,
                a_virtual,
                p1,
                e1,
                p2,
                e2,
                h_d,
                sigma,
                outer_ratio: b1.ratio,
                inner_ratio: b2.ratio,
                outer_clamped: b1.clamped,
                inner_clamped: b2.clamped,
            },
            next,
        )
    }
}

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
pub fn simulate_landing(params: &LandingParams, gains: &PlasmcGains) -> Result<LandingRun, String> {
    let plant = LandingPlant::new(*params).map_err(|e| e.to_string())?;
    let p = plant.params();
    let desired = p.camera.desired_points(&p.target);
    let s_star_full = asmc_plants::landing::image_features(&desired.map(|q| q / p.camera.focal_px));
    let ctrl = Plasmc::new(*gains, s_star_full.xy(), p.body.gravity, p.dt)?;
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
        let (out, cs_next) = ctrl.step(&cs, t, &view);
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
            kappa: arr(&cs_next.kappa),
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

/// The CSV header of [`write_csv`] (the columns of the lab's run exported the same way).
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

/// The report as a markdown table.
pub fn report_markdown(r: &LandingReport) -> String {
    let mut out = String::from(
        "PLASMC landing on the pad moving at (0.5, 0.5, 0) m/s (the lab's first configuration)\n\n",
    );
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
    let run = simulate_landing(&params, &PlasmcGains::lab()).map_err(usage)?;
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
        IbvsFormat::Json => println!(
            "{}",
            serde_json::to_string_pretty(&run.report).expect("a report serialises")
        ),
        IbvsFormat::Markdown => print!("{}", report_markdown(&run.report)),
    }
    Ok(())
}
