//! PLASMC composed from asmc's parts.
//!
//! - **Inner (optic-flow) stage, `N = 3`**: one [`Controller`] over the per-channel log-barrier
//!   funnel [`ChannelFunnel::log_barrier`] on `e_2 = h - h_d`, with `Phi = -I`, the PI
//!   surface `sigma = zeta + Omega int zeta` ([`PiSurface`], `mu = 1`), the per-axis leakage
//!   gain [`PerChannelLeakageGain`] (`kappa' = ||Theta|| N G |sigma| - N P kappa`, `G = 1/J`),
//!   the per-axis boundary layers [`PerChannelSaturation`], `Gamma`, and the known drift `c`
//!   cancelled through [`ExternalDrift`]; a channel outside its funnel is clamped and counted
//!   ([`ConstraintPolicy::Clamp`] with margin `1e-6`, the lab's `S` clamp). Its command
//!   `u = -G^{-1}(u_sw + u_eq)` is the virtual-frame acceleration.
//! - **Outer (visibility) stage, `N = 2`**: the funnel [`ChannelFunnel::log_barrier`] on the
//!   centroid error `e_1`, a PID in `zeta_1` coordinates `zeta_d' = -zp zeta - zi int zeta -
//!   zd zeta'` (the derivative by [`DifferenceFilter::smooth4`]), mapped back through the
//!   map's Jacobian and time derivative, `s_d' = J zeta_d' + partial_t x`; the reference
//!   `h_d = [s_d'; 0] + w x s + (h_rd - (w x s)_z) s` and its rate `h_d'` by
//!   [`DifferenceFilter::smooth4`] (lag `1.5 dt`). The two stages run through
//!   [`Cascade`]: the outer PID is the [`asmc_core::FeedbackController`] [`VisibilityStage`]
//!   (a sampled stage with its own update), the link forms `h_d` from its `s_d'` and the
//!   sample's features and rate (the cascade is formed around that link at each sample; its
//!   parts are `Copy`), the cascade's rate method is the filter above and the inner stage is
//!   [`FlowUpdate`] (the composed stage with its [`StateUpdate`]), which the cascade hands
//!   the known drift `c + h_d'` minus `h_d'`.
//! - **Known drift** of the flow error, `c = w' x s + w x (w x s) + 2 w x h - (h + w x s)_z h -
//!   h_d'` (`w'` is zero: see [`crate::landing`]).
//!
//! Two ways of carrying the controller's state from one sample to the next
//! ([`StateUpdate`]): the lab's (trapezoidal integral of `zeta_2` including the current
//! sample; `kappa` advanced first by RK5 of its linear ODE with the sample's inputs frozen and
//! the advanced value used in the same sample's command) and asmc's own
//! ([`ExternalDrift::step_with_drift`]: forward Euler, the current `kappa` in the command).

mod stages;

pub use stages::{FlowUpdate, FlowUpdateState, VisibilityStage, VisibilityState};

use asmc_constraints::ChannelFunnel;
#[cfg(doc)]
use asmc_core::ExternalDrift;
use asmc_core::{
    Cascade, CascadeState, ConstraintPolicy, Controller, ControllerParams, DifferenceFilter,
    DifferenceState, FnModel, InputScaling, PerChannelLeakageGain, PerChannelSaturation, PiSurface,
    ZeroReference,
};
use asmc_plants::landing::VirtualView;
use nalgebra::{Matrix3, Vector2, Vector3};

/// The clamp margin of both funnels: `S = e/p` is kept in `[-1 + 1e-6, 1 - 1e-6]`.
pub const FUNNEL_CLAMP: f64 = 1e-6;

/// PLASMC's gains (the lab's `K_PLASMC`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlasmcGains {
    /// The visibility funnel on the centroid error `(x_g, y_g)`.
    pub visibility: ChannelFunnel<f64, 2>,
    /// Outer PID on `zeta_1`: proportional.
    pub zp: Vector2<f64>,
    /// Outer PID: integral.
    pub zi: Vector2<f64>,
    /// Outer PID: derivative.
    pub zd: Vector2<f64>,
    /// The desired vertical optic flow `h_rd` (1/s; negative descends).
    pub h_rd: f64,
    /// The optic-flow funnel on `h - h_d`.
    pub flow: ChannelFunnel<f64, 3>,
    /// The PI surface's `Omega`.
    pub omega: Vector3<f64>,
    /// The linear gain `Gamma` (diagonal).
    pub gamma: Vector3<f64>,
    /// The adaptation rate `N` of `kappa`.
    pub rate: Vector3<f64>,
    /// The leakage `P` of `kappa`.
    pub leakage: Vector3<f64>,
    /// `kappa(0)`.
    pub kappa0: Vector3<f64>,
    /// The boundary-layer widths `E` of `sat(E^{-1} sigma)`.
    pub width: Vector3<f64>,
}

impl PlasmcGains {
    /// The lab's gains: visibility funnel from half the image (`120/135`, `160/135`) to `0.2`
    /// at rate `0.5`, `zp = 7.5`, `zi = 0.1`, `zd = 3`, `h_rd = -1`; flow funnel `10 -> 1` at
    /// `0.5`; `Omega = (0.005, 0.005, 0.01)`, `Gamma = (0.2, 0.2, 0.1)`, `N = 0.05`, `P = (2,
    /// 2, 5)`, `kappa(0) = 0.1`, `E = (1.5, 1.5, 0.5)`.
    pub fn lab() -> Self {
        Self {
            visibility: ChannelFunnel::log_barrier(
                Vector2::new(240.0 / 2.0 / 135.0, 320.0 / 2.0 / 135.0),
                Vector2::repeat(0.2),
                Vector2::repeat(0.5),
            )
            .expect("the lab's visibility funnel is valid"),
            zp: Vector2::repeat(7.5),
            zi: Vector2::repeat(0.1),
            zd: Vector2::repeat(3.0),
            h_rd: -1.0,
            flow: ChannelFunnel::log_barrier(
                Vector3::repeat(10.0),
                Vector3::repeat(1.0),
                Vector3::repeat(0.5),
            )
            .expect("the lab's flow funnel is valid"),
            omega: Vector3::new(0.005, 0.005, 0.01),
            gamma: Vector3::new(0.2, 0.2, 0.1),
            rate: Vector3::repeat(0.05),
            leakage: Vector3::new(2.0, 2.0, 5.0),
            kappa0: Vector3::repeat(0.1),
            width: Vector3::new(1.5, 1.5, 0.5),
        }
    }
}

/// How the controller's state advances between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateUpdate {
    /// The lab's: trapezoidal `int zeta` (current sample included), `kappa` advanced by RK5
    /// before the command and used in it.
    Lab,
    /// asmc's: [`ExternalDrift::step_with_drift`] (forward Euler; the command uses the state
    /// at the sample).
    Asmc,
}

type Phi = fn(&Vector3<f64>) -> Matrix3<f64>;
type Alpha0 = fn(&Vector3<f64>) -> f64;

/// The inner stage's composed controller.
pub type FlowStage = Controller<
    FnModel<f64, Phi, Alpha0>,
    ChannelFunnel<f64, 3>,
    PiSurface<f64, 3>,
    ZeroReference,
    PerChannelLeakageGain<f64, 3>,
    PerChannelSaturation<f64, 3>,
    ControllerParams<f64, 3>,
>;

fn minus_identity(_x: &Vector3<f64>) -> Matrix3<f64> {
    -Matrix3::identity()
}

fn no_uncertainty_bound(_x: &Vector3<f64>) -> f64 {
    0.0
}

/// The cascade's state: the visibility stage's, the optic-flow stage's, `h_d`'s filter.
type PlasmcCascadeState =
    CascadeState<VisibilityState, FlowUpdateState, DifferenceState<f64, 3, 4>>;

/// PLASMC's memory between samples: the cascade's state from the first sample on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlasmcState {
    kappa0: Vector3<f64>,
    cascade: Option<PlasmcCascadeState>,
}

impl PlasmcState {
    /// The per-axis adaptive gain `kappa`.
    pub fn kappa(&self) -> Vector3<f64> {
        self.cascade.map_or(self.kappa0, |c| c.inner.flow.gain)
    }
}

/// What PLASMC computed at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlasmcOutput {
    /// The commanded inertial acceleration `a_cd = R_V a - g e3`.
    pub a_cd: Vector3<f64>,
    /// The visibility funnel `p_1`.
    pub p1: Vector2<f64>,
    /// The outer error `e_1 = s_xy - s*_xy`.
    pub e1: Vector2<f64>,
    /// The flow funnel `p_2`.
    pub p2: Vector3<f64>,
    /// The inner error `e_2 = h - h_d`.
    pub e2: Vector3<f64>,
    /// The desired flow.
    pub h_d: Vector3<f64>,
    /// The surface `sigma`.
    pub sigma: Vector3<f64>,
    /// The outer stage clamped a channel.
    pub outer_clamped: bool,
    /// The inner stage clamped a channel.
    pub inner_clamped: bool,
}

/// PLASMC: the gains, the composed inner stage, the desired features, gravity, the period.
#[derive(Debug, Clone, Copy)]
pub struct Plasmc {
    gains: PlasmcGains,
    visibility: VisibilityStage,
    flow: FlowUpdate,
    filter: DifferenceFilter<f64, 4>,
    s_star: Vector2<f64>,
    gravity: f64,
}

fn nonneg(name: &str, v: &[f64]) -> Result<(), String> {
    for (j, x) in v.iter().enumerate() {
        if !(x.is_finite() && *x >= 0.0) {
            return Err(format!("invalid {name}[{j}] = {x}: must be >= 0"));
        }
    }
    Ok(())
}

impl Plasmc {
    /// PLASMC for the desired centroid `s_star`, gravity (m/s^2), period `dt` (s) and the
    /// state update; `Err` names a refused gain.
    pub fn new(
        gains: PlasmcGains,
        s_star: Vector2<f64>,
        gravity: f64,
        dt: f64,
        update: StateUpdate,
    ) -> Result<Self, String> {
        nonneg("zp", gains.zp.as_slice())?;
        nonneg("zi", gains.zi.as_slice())?;
        nonneg("zd", gains.zd.as_slice())?;
        nonneg("gamma", gains.gamma.as_slice())?;
        if !gains.h_rd.is_finite() {
            return Err(format!("invalid h_rd = {}: must be finite", gains.h_rd));
        }
        let e = |e: asmc_core::ParamError| e.to_string();
        let model =
            FnModel::new(minus_identity as Phi, no_uncertainty_bound as Alpha0, 1.0).map_err(e)?;
        let flow = Controller::builder(model, gains.flow)
            .surface(PiSurface::new(gains.omega, 1.0).map_err(e)?)
            .gain(PerChannelLeakageGain::new(gains.rate, gains.leakage, gains.kappa0).map_err(e)?)
            .switching(PerChannelSaturation::new(gains.width).map_err(e)?)
            .params(
                ControllerParams::new()
                    .with_gamma(Matrix3::from_diagonal(&gains.gamma))
                    .with_scaling(InputScaling::Unit)
                    .with_constraint_policy(ConstraintPolicy::Clamp {
                        margin: FUNNEL_CLAMP,
                    }),
            )
            .build()
            .map_err(e)?;
        let filter = DifferenceFilter::smooth4();
        Ok(Self {
            gains,
            visibility: VisibilityStage {
                funnel: gains.visibility,
                zp: gains.zp,
                zi: gains.zi,
                zd: gains.zd,
                filter,
                dt,
            },
            flow: FlowUpdate {
                flow,
                update,
                decay: gains.rate.component_mul(&gains.leakage),
            },
            filter,
            s_star,
            gravity,
        })
    }

    /// The composed inner stage.
    pub fn flow_stage(&self) -> &FlowStage {
        &self.flow.flow
    }

    /// The state before the first sample.
    pub fn initial_state(&self) -> PlasmcState {
        PlasmcState {
            kappa0: self.gains.kappa0,
            cascade: None,
        }
    }

    /// One sample at `t` from the virtual view (features `s`, flow `h`, rate `w`, frame
    /// `R_V`); `Err` is a stage's refusal.
    pub fn step(
        &self,
        state: &PlasmcState,
        t: f64,
        view: &VirtualView,
    ) -> Result<(PlasmcOutput, PlasmcState), asmc_core::ControlError> {
        let k = &self.gains;
        let s = view.features.xyz();
        let (h, w) = (view.flow, view.rate);
        let w_dot = Vector3::zeros();
        let e1 = view.features.xy() - self.s_star;
        let ws = w.cross(&s);
        let h_rd = k.h_rd;
        // The desired flow from the outer stage's s_d' and this sample's features and rate.
        let link = move |_t: f64, ds: &Vector2<f64>, _h: &Vector3<f64>| {
            Vector3::new(ds.x, ds.y, 0.0) + ws + s * (h_rd - ws.z)
        };
        let cascade = Cascade::new(self.visibility, self.flow, link, self.filter);
        let current = match &state.cascade {
            Some(c) => *c,
            None => cascade.initial_state(t, &e1, &h)?,
        };
        // The known drift of h without the reference's rate (the cascade subtracts h_d').
        let drift = w_dot.cross(&s) + w.cross(&ws) + w.cross(&h) * 2.0 - h * (h + ws).z;
        let st = cascade.step(t, &e1, &h, &drift, &current, self.visibility.dt)?;
        let a_cd = view.r_v * st.inner.u - Vector3::new(0.0, 0.0, self.gravity);
        Ok((
            PlasmcOutput {
                a_cd,
                p1: k.visibility.p(t),
                e1,
                p2: k.flow.p(t),
                e2: h - st.reference,
                h_d: st.reference,
                sigma: st.inner.signals.sigma,
                outer_clamped: st.outer.signals.clamped,
                inner_clamped: st.inner.signals.clamped,
            },
            PlasmcState {
                kappa0: state.kappa0,
                cascade: Some(st.next),
            },
        ))
    }
}
