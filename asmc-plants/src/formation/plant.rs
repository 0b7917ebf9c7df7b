//! The leader-follower formation as an [`asmc_core::Plant`]: two unicycles integrated in
//! configuration space, observed by the follower's pinhole camera (Sec. V.A).

use super::feasibility::{feasibility, Feasibility};
use super::kinematics::{Pose, RelativePose};
use super::model::FormationModel;
use super::params::{ActuatorMode, FormationParams, Scenario};
use super::state::{CommandQueue, FormationState};
use asmc_core::plant::NoExactFlow;
use asmc_core::{OutputLost, OutputRateError, ParamError, Plant, Real};
use nalgebra::Vector2;

/// The visual leader-follower formation of Sec. V.
///
/// Truth: the leader and the follower are unicycles `x' = b cos th, y' = b sin th, th' = w`;
/// the follower's actual `[b_j, w_j]` follow its commands through the actuator
/// ([`ActuatorMode`]). Output: `x = pi - pi_d` with `pi = [y_ij/x_ij, z_i/x_ij]` from the
/// relative pose (28); lost when the feature is behind the camera (`x_ij <= 0`) or, by
/// default, when `x` leaves the open box `delta1 < x < delta2`.
///
/// Discrete events (the simulator splits integration there): the release of each delayed
/// command at `t_apply + delay`, and the leader's velocity step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormationPlant<T: Real> {
    params: FormationParams<T>,
}

impl<T: Real> FormationPlant<T> {
    /// A plant from validated parameters.
    ///
    /// ```
    /// use asmc_plants::{ActuatorMode, FormationParams, FormationPlant, Scenario};
    /// let mut p = FormationParams::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    /// assert!(FormationPlant::new(p).is_ok());
    /// p.camera.z_i = -0.25;
    /// assert_eq!(FormationPlant::new(p).unwrap_err().name, "z_i");
    /// ```
    pub fn new(params: FormationParams<T>) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The experiment of Sec. V for `scenario` and actuator `mode` ([`FormationParams::paper`]).
    ///
    /// ```
    /// use asmc_core::Plant;
    /// use asmc_plants::{ActuatorMode, FormationPlant, Scenario};
    /// let plant = FormationPlant::<f64>::paper(Scenario::Varying, ActuatorMode::LagBeta);
    /// let s0 = plant.initial_state();
    /// let x0 = plant.output(0.0, &s0).unwrap(); // pi(0) - pi_d
    /// assert!((x0[1] - (0.25 / 1.2 - 0.17)).abs() < 1e-12);
    /// assert!(!plant.memoryless_input()); // input delay
    /// ```
    pub fn paper(scenario: Scenario, mode: ActuatorMode) -> Self {
        Self::new(FormationParams::paper(scenario, mode)).expect("the paper's parameters are valid")
    }

    /// The parameters.
    pub fn params(&self) -> &FormationParams<T> {
        &self.params
    }

    /// The initial state: leader at `leader_start`, follower at the initial relative pose, at
    /// rest, nothing queued.
    pub fn initial_state(&self) -> FormationState<T> {
        let p = &self.params;
        FormationState {
            leader: p.leader_start,
            follower: p.initial.follower_pose(&p.leader_start),
            velocity: Vector2::zeros(),
            active: Vector2::zeros(),
            last_command: Vector2::zeros(),
            queue: CommandQueue::new(),
            leader_stepped: false,
        }
    }

    /// The controller's model of this plant with `beta_lo = 0.5` (the paper's calibration).
    pub fn model(&self) -> FormationModel<T> {
        FormationModel::from_camera(&self.params.camera, asmc_core::real::c(0.5))
            .expect("a validated camera and beta_lo = 0.5 are valid")
    }

    /// The lower corner `delta1` of the image box (for the constraint map).
    pub fn box_lower(&self) -> Vector2<T> {
        self.params.camera.delta1
    }

    /// The upper corner `delta2` of the image box (for the constraint map).
    pub fn box_upper(&self) -> Vector2<T> {
        self.params.camera.delta2
    }

    /// The desired relative position `r_d = (x_d, y_d)`, `x_d = z_i / v_d`, `y_d = u_d x_d`.
    pub fn desired_position(&self) -> Vector2<T> {
        self.params.camera.desired_position()
    }

    /// The leader's pose relative to the follower, (28).
    pub fn relative_pose(&self, s: &FormationState<T>) -> RelativePose<T> {
        RelativePose::between(&s.leader, &s.follower)
    }

    /// The configuration-space formation error `r_ij - r_d` (m), the quantity of Table 1.
    pub fn formation_error(&self, s: &FormationState<T>) -> Vector2<T> {
        self.relative_pose(s).position() - self.desired_position()
    }

    /// The image coordinates `pi`, or `None` when the feature is behind the camera.
    pub fn image_point(&self, s: &FormationState<T>) -> Option<Vector2<T>> {
        self.relative_pose(s).image_point(self.params.camera.z_i)
    }

    /// Whether the leader's step is in effect at `t`: taken as an event, or `t` past it.
    fn stepped(&self, t: T, s: &FormationState<T>) -> bool {
        s.leader_stepped || self.params.leader.step_time().is_some_and(|ts| t > ts)
    }

    /// The leader's `[b_i, w_i]` at `t`.
    pub fn leader_velocity(&self, t: T, s: &FormationState<T>) -> Vector2<T> {
        self.params.leader.velocity(self.stepped(t, s))
    }

    /// `beta(t)` of the actuator (1 in [`ActuatorMode::Lag`]).
    pub fn beta(&self, t: T) -> T {
        match self.params.actuator.mode {
            ActuatorMode::Lag => T::one(),
            ActuatorMode::Gain | ActuatorMode::LagBeta => self.params.actuator.beta.value(t),
        }
    }

    /// The follower's actual `[b_j, w_j]` at `t`.
    pub fn actual_velocity(&self, t: T, s: &FormationState<T>) -> Vector2<T> {
        match self.params.actuator.mode {
            ActuatorMode::Gain => s.active * self.beta(t),
            ActuatorMode::Lag | ActuatorMode::LagBeta => s.velocity,
        }
    }

    /// The command in effect at the actuator's input at `t` (after the delay, before the lag).
    pub fn command_in_effect(&self, t: T, s: &FormationState<T>) -> Vector2<T> {
        s.queue.in_effect(t, s.active)
    }

    /// The steady-state feasibility of each leader phase for this plant's `r_d`.
    pub fn feasibility(&self) -> Feasibility {
        let r_d = self.desired_position();
        feasibility(&self.params.leader, r_d[0], r_d[1])
    }

    /// Takes every discrete transition due at or before `t`, in place.
    fn catch_up(&self, t: T, n: &mut FormationState<T>) {
        if let Some(u) = n.queue.release_due(t) {
            n.active = u;
        }
        if !n.leader_stepped && self.params.leader.step_time().is_some_and(|ts| t >= ts) {
            n.leader_stepped = true;
        }
    }
}

impl<T: Real> Plant<T, 2> for FormationPlant<T> {
    type State = FormationState<T>;

    fn derivative(&self, t: T, s: &FormationState<T>) -> FormationState<T> {
        let vi = self.leader_velocity(t, s);
        let vj = self.actual_velocity(t, s);
        let a = &self.params.actuator;
        let velocity = match a.mode {
            ActuatorMode::Gain => Vector2::zeros(),
            ActuatorMode::Lag => (self.command_in_effect(t, s) - s.velocity) / a.tau,
            ActuatorMode::LagBeta => {
                (self.command_in_effect(t, s) * self.beta(t) - s.velocity) / a.tau
            }
        };
        // The discrete parts of a derivative are never read (integrators carry the base
        // state's): an empty delay line instead of a copy of the pending one.
        FormationState {
            leader: s.leader.rate(vi[0], vi[1]),
            follower: s.follower.rate(vj[0], vj[1]),
            velocity,
            active: s.active,
            last_command: s.last_command,
            queue: CommandQueue::new(),
            leader_stepped: s.leader_stepped,
        }
    }

    fn apply_command(&self, t: T, s: &FormationState<T>, u: &Vector2<T>) -> FormationState<T> {
        let mut n = *s;
        self.latch_command(t, &mut n, u);
        n
    }

    /// [`Plant::apply_command`] without copying the state (its delay line is most of it).
    fn latch_command(&self, t: T, n: &mut FormationState<T>, u: &Vector2<T>) {
        self.catch_up(t, n);
        n.last_command = *u;
        let executed = self.params.actuator.saturate(u);
        let delay = self.params.actuator.effective_delay();
        if delay > T::zero() {
            n.queue.push(t + delay, executed);
        } else {
            n.active = executed;
        }
    }

    fn output(&self, _t: T, s: &FormationState<T>) -> Result<Vector2<T>, OutputLost> {
        let rel = self.relative_pose(s);
        if !(asmc_core::real::is_finite(rel.x) && asmc_core::real::is_finite(rel.y)) {
            return Err(OutputLost {
                reason: "relative pose is not finite",
            });
        }
        let pi = rel
            .image_point_of_finite(self.params.camera.z_i)
            .ok_or(OutputLost {
                reason: "feature behind the camera (x_ij <= 0)",
            })?;
        let x = pi - self.params.camera.pi_d;
        if self.params.lose_outside_box && self.params.camera.box_violation(&x).is_some() {
            return Err(OutputLost {
                reason: "feature left the usable image (x = pi - pi_d outside delta1 < x < delta2)",
            });
        }
        Ok(x)
    }

    /// `d/dt (pi - pi_d) = pi'` of (30) (`kinematics::image_rate`): the drift from the
    /// leader's speed plus `Phi(pi) v_j` with the follower's actual velocities (for every
    /// actuator mode: `v_j` is what the actuator delivers at this state).
    fn output_rate(&self, t: T, s: &FormationState<T>) -> Result<Vector2<T>, OutputRateError> {
        self.output(t, s)?;
        let rel = self.relative_pose(s);
        let z_i = self.params.camera.z_i;
        let pi = rel.image_point(z_i).ok_or(OutputLost {
            reason: "feature behind the camera (x_ij <= 0)",
        })?;
        let b_i = self.leader_velocity(t, s)[0];
        Ok(super::kinematics::image_rate(
            z_i,
            &pi,
            rel.theta,
            b_i,
            &self.actual_velocity(t, s),
        ))
    }

    fn next_event(&self, t: T, s: &FormationState<T>) -> Option<T> {
        let release = s.queue.next_release_after(t);
        let step = if s.leader_stepped {
            None
        } else {
            self.params.leader.step_time().filter(|&ts| ts > t)
        };
        match (release, step) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    fn on_event(&self, t: T, s: &FormationState<T>) -> FormationState<T> {
        let mut n = *s;
        self.catch_up(t, &mut n);
        n
    }

    /// The delay line holds [`QUEUE_CAPACITY`](super::state::QUEUE_CAPACITY) commands; a hold
    /// at `fs` keeps about `delay * fs` of them pending, so faster rates are refused here rather
    /// than silently dropping commands.
    fn check_sampling(&self, fs: T) -> Result<(), ParamError> {
        let delay = asmc_core::real::to_f64(self.params.actuator.effective_delay());
        let fs = asmc_core::real::to_f64(fs);
        let cap = super::state::QUEUE_CAPACITY as f64;
        if delay > 0.0 && (delay * fs).floor() + 2.0 > cap {
            return Err(ParamError::new(
                "fs",
                fs,
                // Accepted iff floor(delay fs) <= cap - 2, i.e. fs < (cap - 1) / delay.
                format!(
                    "< {:.0} Hz (floor(delay * fs) + 2 <= {cap}): the actuator's {delay} s delay \
                     line holds {cap} commands",
                    (cap - 1.0) / delay
                ),
            ));
        }
        Ok(())
    }

    /// The closed-form flow in [`ActuatorMode::Gain`] (no lag, no delay): the leader moves
    /// at its constant `[b_i, w_i]` (its step is a plant event, so a segment never spans it)
    /// over the span, the follower at `beta(t)` times its held command over
    /// `int beta dt` ([`BetaProfile::integral`](super::params::BetaProfile::integral)), each
    /// by [`Pose::flowed`]. The lag modes have none (the lag's velocity state couples the
    /// poses to `beta(t)` through a convolution): [`NoExactFlow`].
    fn exact_flow(&self, t0: T, t1: T, s: &mut FormationState<T>) -> Result<(), NoExactFlow> {
        if self.params.actuator.mode != ActuatorMode::Gain {
            return Err(NoExactFlow {
                reason: "the formation plant has a closed-form flow only with the `gain` \
                         actuator (no lag, no delay)",
            });
        }
        let mid = (t0 + t1) * asmc_core::real::c::<T>(0.5);
        let vi = self.leader_velocity(mid, s);
        s.leader = s.leader.flowed(vi[0], vi[1], t1 - t0);
        let ds = self.params.actuator.beta.integral(t0, t1);
        s.follower = s.follower.flowed(s.active[0], s.active[1], ds);
        Ok(())
    }

    fn memoryless_input(&self) -> bool {
        // The delay is validated finite and non-negative.
        self.params.actuator.effective_delay() <= T::zero()
    }
}

impl<T: Real> FormationPlant<T> {
    /// The leader's pose.
    pub fn leader_pose(&self, s: &FormationState<T>) -> Pose<T> {
        s.leader
    }

    /// The follower's pose.
    pub fn follower_pose(&self, s: &FormationState<T>) -> Pose<T> {
        s.follower
    }

    /// The most recent command `[b_cmd, w_cmd]` applied (before the delay).
    pub fn last_command(&self, s: &FormationState<T>) -> Vector2<T> {
        s.last_command
    }
}
