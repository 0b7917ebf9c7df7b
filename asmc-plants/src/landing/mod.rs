//! The vision-based landing of a quadrotor on a moving pad: the plant of the authors' lab's
//! PLASMC simulation (`Shu6hamSingha1/Soft-Precise-Landing`, `MATLAB/Comparison`), written
//! here from its equations.
//!
//! - [`QuadBody`]: the 13-state rigid body (position, quaternion, velocity, body rates) in a
//!   north-east-down frame, thrust along the body's `-z`, a linear rate damping;
//!   [`ActuatorLimits`] on thrust, torque and commanded rates;
//! - [`Camera`] looking down the body's `z` axis, [`Target`] with four coplanar points moving
//!   at a constant velocity, and the virtual image plane ([`Camera::virtual_view`]: the
//!   features, the optic flow and the plane's rate, analytic);
//! - [`AttitudeLoop`]: the lab's attitude and rate PID loops from a commanded acceleration to
//!   torque and thrust; [`geometric_attitude`], the SO(3) attitude controller of the lab's
//!   baselines;
//! - [`BodyIntegrator`]: Butcher's fifth-order Runge-Kutta method (the lab's) or RK4, one step
//!   per control period;
//! - [`LandingParams`]: all of it with the lab's values ([`LandingParams::lab`]).
//!
//! ```
//! use asmc_plants::landing::{LandingParams, LandingPlant};
//! let plant = LandingPlant::new(LandingParams::lab()).unwrap();
//! let s0 = plant.initial_state();
//! let view = plant.params().camera.virtual_view(&s0, &plant.params().target, 0.0);
//! assert!((view.depth - 5.1).abs() < 1e-12); // 5 m above the pad, plus z_f
//! ```

mod attitude;
mod body;
mod geometric;
mod vision;

pub use attitude::{
    AttitudeDiverged, AttitudeGains, AttitudeLoop, AttitudeOutput, AttitudeState, EULER_RATE_BOUND,
};
pub use body::{
    euler_xyz, heading, integrate_step, rot_z, rotation, ActuatorLimits, BodyCommand,
    BodyIntegrator, QuadBody, QuadState, QuadVector,
};
pub use geometric::{geometric_attitude, GeometricGains, GeometricOutput};
pub use vision::{image_features, Camera, Target, VirtualView, TARGET_POINTS};

use asmc_core::ParamError;
use nalgebra::Vector3;

/// Every setting of the landing plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandingParams {
    /// The rigid body.
    pub body: QuadBody,
    /// Thrust, torque and rate limits.
    pub limits: ActuatorLimits,
    /// The camera.
    pub camera: Camera,
    /// The pad.
    pub target: Target,
    /// The attitude and rate loops' gains.
    pub attitude: AttitudeGains,
    /// The integrator of a control period.
    pub integrator: BodyIntegrator,
    /// The control period (s).
    pub dt: f64,
    /// The initial position (m, NED: `z < 0` is above the ground).
    pub initial_position: Vector3<f64>,
    /// The distance to the pad's centre at which the vehicle counts as landed (m).
    pub touchdown_distance: f64,
    /// The run's length if it does not land (s).
    pub t_end: f64,
}

impl LandingParams {
    /// The lab's first driver configuration: the X500 body and limits, the camera `f = 135`
    /// px, `z_f = 0.1` m, the pad moving at `(0.5, 0.5, 0)` m/s, the lab's attitude gains,
    /// RK5 at 100 Hz, start at rest at `(-2, -2, -5)` m, touchdown within 0.1 m, 40 s.
    pub fn lab() -> Self {
        Self {
            body: QuadBody::x500(),
            limits: ActuatorLimits::x500(),
            camera: Camera::lab(),
            target: Target::lab(),
            attitude: AttitudeGains::lab(),
            integrator: BodyIntegrator::Rk5,
            dt: 0.01,
            initial_position: Vector3::new(-2.0, -2.0, -5.0),
            touchdown_distance: 0.1,
            t_end: 40.0,
        }
    }

    /// Checks every part; the first refusal names the parameter, its value and the rule.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.body.validate()?;
        self.limits.validate()?;
        self.camera.validate()?;
        self.target.validate()?;
        self.attitude.validate()?;
        asmc_core::validate::in_half_open("dt", self.dt, 0.0, 1.0)?;
        for k in 0..3 {
            asmc_core::validate::finite(
                &format!("initial_position[{k}]"),
                self.initial_position[k],
            )?;
        }
        if -self.initial_position.z <= self.camera.landing_height {
            return Err(ParamError::new(
                "initial_position[2]",
                self.initial_position.z,
                "< -camera.landing_height (start above the landing height)",
            ));
        }
        asmc_core::validate::positive("touchdown_distance", self.touchdown_distance)?;
        asmc_core::validate::positive("t_end", self.t_end)?;
        if self.t_end / self.dt > 1e7 {
            return Err(ParamError::new(
                "t_end",
                self.t_end,
                "<= 1e7 control periods",
            ));
        }
        Ok(())
    }
}

/// The landing plant: validated [`LandingParams`], the body's step and the attitude loops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandingPlant {
    params: LandingParams,
}

impl LandingPlant {
    /// The plant of `params`, checked ([`LandingParams::validate`]).
    ///
    /// ```
    /// use asmc_plants::landing::{LandingParams, LandingPlant};
    /// let mut p = LandingParams::lab();
    /// p.body.mass = -1.0;
    /// let e = LandingPlant::new(p).unwrap_err();
    /// assert!(e.to_string().contains("body.mass"));
    /// ```
    pub fn new(params: LandingParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The settings.
    pub fn params(&self) -> &LandingParams {
        &self.params
    }

    /// At rest at the initial position, level, heading north.
    pub fn initial_state(&self) -> QuadState {
        QuadState::at_rest(self.params.initial_position)
    }

    /// The attitude and rate loops of this plant.
    pub fn attitude_loop(&self) -> AttitudeLoop {
        AttitudeLoop {
            body: self.params.body,
            limits: self.params.limits,
            gains: self.params.attitude,
            dt: self.params.dt,
        }
    }

    /// One control period with `command` held (the command saturated to the limits first).
    pub fn step(&self, state: &QuadState, command: &BodyCommand) -> QuadState {
        let l = &self.params.limits;
        let held = BodyCommand {
            torque: Vector3::from_fn(|k, _| {
                command.torque[k].clamp(-l.torque_max(k), l.torque_max(k))
            }),
            thrust: command.thrust.clamp(l.thrust_min, l.thrust_max),
        };
        let body = self.params.body;
        QuadState(integrate_step(
            self.params.integrator,
            |x| body.derivative(x, &held),
            &state.0,
            self.params.dt,
        ))
    }
}
