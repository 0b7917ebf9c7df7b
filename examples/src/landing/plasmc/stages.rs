//! PLASMC's two stages as the loops of an [`asmc_core::Cascade`]: the visibility stage
//! ([`VisibilityStage`], a sampled PID in the funnel's coordinates) as the outer
//! [`FeedbackController`], and the optic-flow stage with its state update ([`FlowUpdate`]: the
//! composed [`FlowStage`] advanced as asmc does or as the lab does) as the inner
//! [`ExternalDrift`] controller.

use super::{FlowStage, StateUpdate, FUNNEL_CLAMP};
use asmc_constraints::{ChannelFunnel, ConstraintMap};
use asmc_core::{
    ControlError, ControllerState, DifferenceFilter, DifferenceState, Evaluation, ExternalDrift,
    FeedbackController, Gain, ReferenceRate, Signals, StateSpace, Step,
};
use asmc_plants::landing::{integrate_step, BodyIntegrator};
use nalgebra::{Vector2, Vector3};

/// The visibility stage: the funnel `ChannelFunnel::log_barrier` on the centroid error
/// `e_1`, clamped into it (margin [`FUNNEL_CLAMP`]), and a PID in `zeta_1` coordinates,
///
/// ```text
/// zeta_d' = -zp zeta - zi int zeta - zd zeta',     u_o = s_d' = J zeta_d' + partial_t x
/// ```
///
/// with `int zeta` by the trapezoid including the current sample (`zeta dt` at the first) and
/// `zeta'` by [`DifferenceFilter::smooth4`]. A sampled stage of period `dt`: its state is
/// discrete (advanced only by [`FeedbackController::step`], which refuses another period),
/// and [`FeedbackController::evaluate`] is its command at a sample.
#[derive(Debug, Clone, Copy)]
pub struct VisibilityStage {
    pub(super) funnel: ChannelFunnel<f64, 2>,
    pub(super) zp: Vector2<f64>,
    pub(super) zi: Vector2<f64>,
    pub(super) zd: Vector2<f64>,
    pub(super) filter: DifferenceFilter<f64, 4>,
    pub(super) dt: f64,
}

/// The visibility stage's memory: the previous `zeta_1`, `int zeta_1`, the difference filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisibilityState {
    started: bool,
    zeta: Vector2<f64>,
    integral: Vector2<f64>,
    rate: DifferenceState<f64, 2, 4>,
}

impl StateSpace<f64> for VisibilityState {
    /// Every component is discrete: kept.
    fn axpy(&self, _h: f64, _d: &Self) -> Self {
        *self
    }
    fn accumulate_error(&self, _: &Self, _: &Self, _: f64, _: f64, _: &mut (f64, usize)) {}
    fn is_finite(&self) -> bool {
        let f = |v: &Vector2<f64>| v.iter().all(|x| x.is_finite());
        f(&self.zeta)
            && f(&self.integral)
            && f(&self.rate.last)
            && self.rate.differences.iter().all(f)
    }
}

impl VisibilityStage {
    /// The command at `t` and the state after the sample.
    fn advance(
        &self,
        t: f64,
        e1: &Vector2<f64>,
        state: &VisibilityState,
    ) -> Result<Step<f64, 2, VisibilityState>, ControlError> {
        let (f, dt) = (&self.funnel, self.dt);
        let wall = f.p(t) * (1.0 - FUNNEL_CLAMP);
        let x = Vector2::from_fn(|k, _| e1[k].clamp(-wall[k], wall[k]));
        let zeta = f.to_unconstrained(&x, t)?;
        let (integral, (dzeta, rate)) = if state.started {
            (
                state.integral + (state.zeta + zeta) * (dt / 2.0),
                self.filter.rate(t, &zeta, &state.rate, dt),
            )
        } else {
            let first = self.filter.initial_state(t, &zeta);
            (zeta * dt, self.filter.rate(t, &zeta, &first, dt))
        };
        let zeta_rate = -self.zp.component_mul(&zeta)
            - self.zi.component_mul(&integral)
            - self.zd.component_mul(&dzeta);
        let ds = f.jacobian(&zeta, t).component_mul(&zeta_rate) + f.time_derivative(&zeta, t);
        let next = VisibilityState {
            started: true,
            zeta,
            integral,
            rate,
        };
        let ev = Evaluation {
            u: ds,
            state: *state,
            derivative: *state,
            signals: Signals {
                zeta,
                chi: zeta,
                sigma: zeta,
                kappa: Vector2::zeros(),
                e: zeta,
                gain: Gain::PerChannel(self.zp),
                h: 1.0,
                f_norm: 0.0,
                v: zeta_rate,
                restarted: false,
                clamped: x != *e1,
            },
        };
        Ok((ev, next))
    }
}

/// As a [`FeedbackController`]: `evaluate`'s `u` is `s_d'`, its signals carry `zeta_1` (as
/// `zeta`, `chi`, `sigma` and `e`: a PID has no sliding variable), `zeta_d'` (as `v`), `zp`
/// (as the gain) and the clamp; its `derivative` is the state itself (discrete: unused).
impl FeedbackController<f64, 2> for VisibilityStage {
    type State = VisibilityState;
    fn initial_state(&self, _t0: f64, _x0: &Vector2<f64>) -> Result<VisibilityState, ControlError> {
        Ok(VisibilityState {
            started: false,
            zeta: Vector2::zeros(),
            integral: Vector2::zeros(),
            rate: self.filter.initial_state(0.0, &Vector2::zeros()),
        })
    }
    fn evaluate(
        &self,
        t: f64,
        x: &Vector2<f64>,
        state: &VisibilityState,
    ) -> Result<Evaluation<f64, 2, VisibilityState>, ControlError> {
        Ok(self.advance(t, x, state)?.0)
    }
    /// The stage's own update; refused for a period other than the stage's.
    fn step(
        &self,
        t: f64,
        x: &Vector2<f64>,
        state: &VisibilityState,
        dt: f64,
    ) -> Result<Step<f64, 2, VisibilityState>, ControlError> {
        if dt != self.dt {
            return Err(ControlError::StepRefused {
                t,
                dt,
                rule: "the visibility stage's own period",
            });
        }
        self.advance(t, x, state)
    }
    fn constraint(&self, t: f64) -> Option<(Vector2<f64>, Vector2<f64>)> {
        self.funnel.bounds(t)
    }
}

type FlowState = ControllerState<Vector3<f64>, (), Vector3<f64>>;

/// The optic-flow stage [`FlowStage`] with its [`StateUpdate`]: asmc's
/// ([`ExternalDrift::step_with_drift`] of the composed stage, forward Euler) or the lab's
/// (trapezoidal `int zeta_2` including the current sample; `kappa` advanced first by RK5 of
/// its linear ODE with the sample's inputs frozen and used in the same sample's command).
#[derive(Debug, Clone, Copy)]
pub struct FlowUpdate {
    pub(super) flow: FlowStage,
    pub(super) update: StateUpdate,
    /// `N P` of `kappa' = .. - N P kappa`.
    pub(super) decay: Vector3<f64>,
}

/// The optic-flow stage's memory: the composed stage's state and the previous `zeta_2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowUpdateState {
    started: bool,
    zeta: Vector3<f64>,
    /// The composed stage's state.
    pub flow: FlowState,
}

impl StateSpace<f64> for FlowUpdateState {
    /// The composed stage's state is continuous, `zeta_2` and the start flag are kept.
    fn axpy(&self, h: f64, d: &Self) -> Self {
        Self {
            flow: self.flow.axpy(h, &d.flow),
            ..*self
        }
    }
    fn accumulate_error(
        &self,
        err: &Self,
        other: &Self,
        atol: f64,
        rtol: f64,
        acc: &mut (f64, usize),
    ) {
        self.flow
            .accumulate_error(&err.flow, &other.flow, atol, rtol, acc);
    }
    fn is_finite(&self) -> bool {
        self.flow.is_finite() && self.zeta.iter().all(|x| x.is_finite())
    }
}

impl FlowUpdate {
    fn wrap(
        &self,
        ev: Evaluation<f64, 3, FlowState>,
        state: &FlowUpdateState,
    ) -> Evaluation<f64, 3, FlowUpdateState> {
        Evaluation {
            u: ev.u,
            state: FlowUpdateState {
                flow: ev.state,
                ..*state
            },
            derivative: FlowUpdateState {
                started: state.started,
                zeta: Vector3::zeros(),
                flow: ev.derivative,
            },
            signals: ev.signals,
        }
    }
}

impl FeedbackController<f64, 3> for FlowUpdate {
    type State = FlowUpdateState;
    fn initial_state(&self, t0: f64, x0: &Vector3<f64>) -> Result<FlowUpdateState, ControlError> {
        Ok(FlowUpdateState {
            started: false,
            zeta: Vector3::zeros(),
            flow: self.flow.initial_state(t0, x0)?,
        })
    }
    fn evaluate(
        &self,
        t: f64,
        x: &Vector3<f64>,
        state: &FlowUpdateState,
    ) -> Result<Evaluation<f64, 3, FlowUpdateState>, ControlError> {
        Ok(self.wrap(self.flow.evaluate(t, x, &state.flow)?, state))
    }
    fn check_step(&self, dt: f64) -> Result<(), asmc_core::ParamError> {
        self.flow.check_step(dt)
    }
    fn check_state(&self, t: f64, state: &FlowUpdateState) -> Result<(), ControlError> {
        self.flow.check_state(t, &state.flow)
    }
    fn constraint(&self, t: f64) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.flow.constraint(t)
    }
}

impl ExternalDrift<f64, 3> for FlowUpdate {
    fn evaluate_with_drift(
        &self,
        t: f64,
        x: &Vector3<f64>,
        state: &FlowUpdateState,
        drift: &Vector3<f64>,
        dt: f64,
    ) -> Result<Evaluation<f64, 3, FlowUpdateState>, ControlError> {
        Ok(self.wrap(
            self.flow
                .evaluate_with_drift(t, x, &state.flow, drift, dt)?,
            state,
        ))
    }
    /// One sample with the stage's [`StateUpdate`].
    fn step_with_drift(
        &self,
        t: f64,
        e2: &Vector3<f64>,
        state: &FlowUpdateState,
        c: &Vector3<f64>,
        dt: f64,
    ) -> Result<Step<f64, 3, FlowUpdateState>, ControlError> {
        match self.update {
            StateUpdate::Asmc => {
                let (ev, after) = self.flow.step_with_drift(t, e2, &state.flow, c, dt)?;
                let next = FlowUpdateState {
                    started: true,
                    zeta: ev.signals.zeta,
                    flow: after,
                };
                Ok((self.wrap(ev, state), next))
            }
            StateUpdate::Lab => {
                // zeta_2 at this sample (the surface's state does not change it).
                let probe = self.flow.evaluate_with_drift(t, e2, &state.flow, c, 0.0)?;
                let zeta2 = probe.signals.zeta;
                let integral = if state.started {
                    state.flow.surface + (state.zeta + zeta2) * (dt / 2.0)
                } else {
                    zeta2 * dt
                };
                let here = ControllerState {
                    surface: integral,
                    ..state.flow
                };
                // kappa' = a - b kappa with a, b frozen over the period: RK5 as the lab.
                let rates = self.flow.evaluate_with_drift(t, e2, &here, c, 0.0)?;
                let decay = self.decay;
                let drive = rates.derivative.gain + decay.component_mul(&here.gain);
                let kappa = integrate_step(
                    BodyIntegrator::Rk5,
                    |kap: &Vector3<f64>| drive - decay.component_mul(kap),
                    &here.gain,
                    dt,
                );
                let next = FlowUpdateState {
                    started: true,
                    zeta: zeta2,
                    flow: ControllerState {
                        gain: kappa,
                        ..here
                    },
                };
                let ev = self.flow.evaluate_with_drift(t, e2, &next.flow, c, 0.0)?;
                Ok((self.wrap(ev, &next), next))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::landing::PlasmcGains;

    fn stage() -> VisibilityStage {
        let g = PlasmcGains::lab();
        VisibilityStage {
            funnel: g.visibility,
            zp: g.zp,
            zi: g.zi,
            zd: g.zd,
            filter: DifferenceFilter::smooth4(),
            dt: 0.01,
        }
    }

    /// `evaluate` gives the command `step` gives; `step` refuses another period, and a
    /// measurement outside the funnel is clamped and reported.
    #[test]
    fn the_visibility_stage_steps_at_its_own_period_only() {
        let v = stage();
        let e1 = Vector2::new(0.3, -0.2);
        let s0 = v.initial_state(0.0, &e1).unwrap();
        let (ev, next) = v.step(0.0, &e1, &s0, 0.01).unwrap();
        assert_eq!(ev.u, v.evaluate(0.0, &e1, &s0).unwrap().u);
        assert_ne!(next, s0);
        assert!(!ev.signals.clamped);
        assert!(matches!(
            v.step(0.01, &e1, &next, 0.02),
            Err(ControlError::StepRefused { .. })
        ));
        let far = Vector2::new(5.0, 0.0);
        assert!(v.step(0.01, &far, &next, 0.01).unwrap().0.signals.clamped);
    }
}
