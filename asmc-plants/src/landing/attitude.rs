//! The lab's inner loops below the visual controller: an attitude PID on the `X-Y-Z` Euler
//! angles (roll and pitch from the commanded acceleration, yaw from the image orientation)
//! that commands body rates and thrust, and a rate PID with feed-forward that commands the
//! torque, with saturation and integrator anti-windup.

use super::body::{euler_xyz, heading};
use super::body::{ActuatorLimits, BodyCommand, QuadBody, QuadState};
use asmc_core::ParamError;
use nalgebra::{Matrix3, Vector2, Vector3};

/// The gains of the attitude and rate loops (diagonal, per axis roll, pitch, yaw).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeGains {
    /// Attitude proportional gain.
    pub ep: Vector3<f64>,
    /// Attitude integral gain.
    pub ei: Vector3<f64>,
    /// Attitude derivative gain (on the backward difference of the error).
    pub ed: Vector3<f64>,
    /// Rate proportional gain.
    pub wp: Vector3<f64>,
    /// Rate integral gain.
    pub wi: Vector3<f64>,
    /// Rate derivative gain (on the filtered rate's filtered difference).
    pub wd: Vector3<f64>,
    /// Rate-command feed-forward gain.
    pub ff: Vector3<f64>,
    /// Time constant of the rate's low-pass filter (s).
    pub tau_rate: f64,
    /// Time constant of the rate-derivative low-pass filter (s).
    pub tau_rate_derivative: f64,
}

impl AttitudeGains {
    /// The lab's gains for PLASMC: `ep = (5, 5, 1)`, `ei = (0.1, 0.1, 0.5)`, `ed = (0.1, 0.1,
    /// 0.3)`, `wp = (5, 5, 5)`, `wi = (0.01, 0.01, 0.1)`, `wd = (0.1, 0.1, 0.2)`, `ff = 0.1`,
    /// both filters `0.08` s.
    pub fn lab() -> Self {
        Self {
            ep: Vector3::new(5.0, 5.0, 1.0),
            ei: Vector3::new(0.1, 0.1, 0.5),
            ed: Vector3::new(0.1, 0.1, 0.3),
            wp: Vector3::new(5.0, 5.0, 5.0),
            wi: Vector3::new(0.01, 0.01, 0.1),
            wd: Vector3::new(0.1, 0.1, 0.2),
            ff: Vector3::repeat(0.1),
            tau_rate: 0.08,
            tau_rate_derivative: 0.08,
        }
    }

    /// Checks the gains: finite and non-negative, positive filter time constants.
    pub fn validate(&self) -> Result<(), ParamError> {
        let named = [
            ("ep", self.ep),
            ("ei", self.ei),
            ("ed", self.ed),
            ("wp", self.wp),
            ("wi", self.wi),
            ("wd", self.wd),
            ("ff", self.ff),
        ];
        for (name, v) in named {
            for k in 0..3 {
                asmc_core::validate::non_negative(&format!("attitude.{name}[{k}]"), v[k])?;
            }
        }
        asmc_core::validate::positive("attitude.tau_rate", self.tau_rate)?;
        asmc_core::validate::positive("attitude.tau_rate_derivative", self.tau_rate_derivative)?;
        Ok(())
    }
}

/// The loops' memory between samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AttitudeState {
    started: bool,
    error: Vector3<f64>,
    error_integral: Vector3<f64>,
    rate_filtered: Vector3<f64>,
    rate_derivative: Vector3<f64>,
    rate_error: Vector3<f64>,
    rate_error_integral: Vector3<f64>,
}

/// What one sample of the loops produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeOutput {
    /// The command to the body (saturated torque, saturated thrust).
    pub command: BodyCommand,
    /// The desired roll and pitch (rad).
    pub attitude_desired: Vector2<f64>,
    /// The commanded body rates after saturation (rad/s).
    pub rates_commanded: Vector3<f64>,
    /// Whether any torque or the thrust hit its limit at this sample.
    pub saturated: bool,
}

/// The loops refused to go on: the commanded Euler-rate norm exceeded the bound (the lab's
/// code stops the run there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeDiverged {
    /// `||d E_cd / dt||` (rad/s).
    pub euler_rate_norm: f64,
}

/// The bound on the commanded Euler rate beyond which [`AttitudeLoop::step`] stops (rad/s).
pub const EULER_RATE_BOUND: f64 = 1e2;

/// The threshold below which a horizontal acceleration component commands zero tilt.
const TILT_DEADBAND: f64 = 1e-4;

/// The attitude and rate loops with the body's constants, its limits, the gains and the
/// sample period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeLoop {
    /// The body (mass and inertia used by the loops).
    pub body: QuadBody,
    /// The saturation limits.
    pub limits: ActuatorLimits,
    /// The gains.
    pub gains: AttitudeGains,
    /// The sample period (s).
    pub dt: f64,
}

impl AttitudeLoop {
    /// One sample of the attitude and rate loops at period `dt`.
    ///
    /// `a_cd` is the commanded inertial acceleration including gravity's compensation (the thrust
    /// direction is `-a_cd`), `yaw_error` the heading error (the image orientation's error in the
    /// lab's design). The desired tilt is `theta_d = atan2(-(c a_1 + s a_2), -a_3)`, `phi_d =
    /// atan2(-(s a_1 - c a_2), -a_3 / cos theta)` (`c, s` of the heading; zero inside a `1e-4`
    /// dead band); the Euler error `E = [phi - phi_d, theta - theta_d, yaw_error]` feeds a PID
    /// (trapezoidal integral, backward-difference derivative), mapped to body rates by `W(E)`;
    /// the thrust is `-m a_3 / (cos phi cos theta)`. The rate loop is `omega_dot_d = -wp e_w - wi
    /// int e_w - wd dw_f + ff omega_d` with `e_w = omega - omega_d` and `dw_f` the filtered
    /// derivative of the filtered rate, `tau = J omega_dot_d + omega x J omega`, saturated, and
    /// the integral of a saturated axis reset to zero.
    pub fn step(
        &self,
        state: &AttitudeState,
        quad: &QuadState,
        a_cd: &Vector3<f64>,
        yaw_error: f64,
    ) -> Result<(AttitudeOutput, AttitudeState), AttitudeDiverged> {
        let (body, limits, gains, dt) = (&self.body, &self.limits, &self.gains, self.dt);
        let heading = heading(&quad.unit_quaternion());
        let euler = euler_xyz(&quad.unit_quaternion());
        let rates = quad.rates();
        let (s, c) = heading.sin_cos();
        let along = c * a_cd.x + s * a_cd.y;
        let across = s * a_cd.x - c * a_cd.y;
        let theta_d = if along.abs() < TILT_DEADBAND {
            0.0
        } else {
            (-along).atan2(-a_cd.z)
        };
        let phi_d = if across.abs() < TILT_DEADBAND {
            0.0
        } else {
            (-across).atan2(-a_cd.z / euler.y.cos())
        };
        let error = Vector3::new(euler.x - phi_d, euler.y - theta_d, yaw_error);
        let alpha_w = gains.tau_rate / (gains.tau_rate + dt);
        let alpha_dw = gains.tau_rate_derivative / (gains.tau_rate_derivative + dt);
        let mut next = *state;
        let derivative;
        if state.started {
            next.error_integral = state.error_integral + (state.error + error) * (dt / 2.0);
            derivative = (error - state.error) / dt;
            next.rate_filtered = state.rate_filtered * alpha_w + rates * (1.0 - alpha_w);
            next.rate_derivative = state.rate_derivative * alpha_dw
                + (next.rate_filtered - state.rate_filtered) / dt * (1.0 - alpha_dw);
        } else {
            next.error_integral = error * (dt / 2.0);
            derivative = Vector3::zeros();
            next.rate_filtered = rates;
            next.rate_derivative = Vector3::zeros();
        }
        next.error = error;
        let euler_rate = -gains.ep.component_mul(&error)
            - gains.ei.component_mul(&next.error_integral)
            - gains.ed.component_mul(&derivative);
        if euler_rate.norm() > EULER_RATE_BOUND {
            return Err(AttitudeDiverged {
                euler_rate_norm: euler_rate.norm(),
            });
        }
        let (sp, cp) = euler.x.sin_cos();
        let (st, ct) = euler.y.sin_cos();
        let w = Matrix3::new(1.0, 0.0, -st, 0.0, cp, sp * ct, 0.0, -sp, cp * ct);
        let rate_cmd_raw = w * euler_rate;
        let thrust_raw = -body.mass * a_cd.z / (cp * ct);
        let thrust = thrust_raw.clamp(limits.thrust_min, limits.thrust_max);
        let rates_cmd =
            Vector3::from_fn(|k, _| rate_cmd_raw[k].clamp(-limits.rate_max[k], limits.rate_max[k]));
        let rate_error = rates - rates_cmd;
        let mut integral = if state.started {
            state.rate_error_integral + (state.rate_error + rate_error) * (dt / 2.0)
        } else {
            rate_error * (dt / 2.0)
        };
        next.rate_error = rate_error;
        let rate_dot = -gains.wp.component_mul(&rate_error)
            - gains.wi.component_mul(&integral)
            - gains.wd.component_mul(&next.rate_derivative)
            + gains.ff.component_mul(&rates_cmd);
        let jw = body.inertia.component_mul(&rates);
        let raw = body.inertia.component_mul(&rate_dot) + rates.cross(&jw);
        let mut torque = raw;
        let mut saturated = thrust != thrust_raw;
        for k in 0..3 {
            let lim = limits.torque_max(k);
            torque[k] = raw[k].clamp(-lim, lim);
            if torque[k].abs() >= lim {
                integral[k] = 0.0;
                saturated = true;
            }
        }
        next.rate_error_integral = integral;
        next.started = true;
        Ok((
            AttitudeOutput {
                command: BodyCommand { torque, thrust },
                attitude_desired: Vector2::new(phi_d, theta_d),
                rates_commanded: rates_cmd,
                saturated,
            },
            next,
        ))
    }
}
