//! Parameters of the formation experiment (Sec. V), validated at construction.

use super::kinematics::{Pose, RelativePose};
use asmc_core::real::{c, to_f64};
use asmc_core::validate::{self, finite};
use asmc_core::{ParamError, Real};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Run length of the experiment's programs (s).
pub const RUN_LENGTH_S: f64 = 120.0;
/// Camera and control-loop rate (Hz), Sec. V.B.
pub const CONTROL_RATE_HZ: f64 = 30.0;
/// Focal length of the camera (px), Sec. V.B.
pub const FOCAL_LENGTH_PX: f64 = 610.5;
/// Default measurement-noise standard deviation of each normalised image coordinate: half a
/// pixel, `0.5 / 610.5`.
pub const NOISE_STD: f64 = 0.5 / FOCAL_LENGTH_PX;

/// The camera, the feature and the image-plane constraint (Sec. V.A-C).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraParams<T: Real> {
    /// Height `z_i > 0` (m) of the tracked point on the leader above the optical axis.
    pub z_i: T,
    /// Desired image coordinates `pi_d = [u_d, v_d]`, `v_d > 0`.
    pub pi_d: Vector2<T>,
    /// Lower corner `delta1 < 0` of the open box on `x = pi - pi_d`.
    pub delta1: Vector2<T>,
    /// Upper corner `delta2 > 0` of the open box on `x = pi - pi_d`.
    pub delta2: Vector2<T>,
}

impl<T: Real> CameraParams<T> {
    /// The experiment's values: `z_i = 0.25 m`, `pi_d = [-0.016, 0.17]`,
    /// `delta1 = [-0.38, -0.47]`, `delta2 = [0.40, 0.11]`.
    pub fn paper() -> Self {
        Self {
            z_i: c(0.25),
            pi_d: Vector2::new(c(-0.016), c(0.17)),
            delta1: Vector2::new(c(-0.38), c(-0.47)),
            delta2: Vector2::new(c(0.40), c(0.11)),
        }
    }

    /// Checks `z_i > 0`, `v_d > 0` and `delta1 < 0 < delta2` (all finite).
    pub fn validate(&self) -> Result<(), ParamError> {
        validate::positive("z_i", self.z_i)?;
        finite("pi_d[0]", self.pi_d[0])?;
        if finite("pi_d[1]", self.pi_d[1])? <= T::zero() {
            return Err(ParamError::new(
                "pi_d[1]",
                to_f64(self.pi_d[1]),
                "> 0 (v_d = z_i / x_d: the desired leader position is in front of the camera)",
            ));
        }
        for k in 0..2 {
            validate::negative(&format!("delta1[{k}]"), self.delta1[k])?;
            validate::positive(&format!("delta2[{k}]"), self.delta2[k])?;
        }
        Ok(())
    }

    /// The desired relative position `r_d = (x_d, y_d)`, `x_d = z_i / v_d`, `y_d = u_d x_d`.
    pub fn desired_position(&self) -> Vector2<T> {
        let x_d = self.z_i / self.pi_d[1];
        Vector2::new(x_d, self.pi_d[0] * x_d)
    }

    /// Whether `x` lies in the open box `delta1 < x < delta2`; `None` if it does, else the
    /// first offending component.
    pub fn box_violation(&self, x: &Vector2<T>) -> Option<usize> {
        (0..2).find(|&k| !(x[k] > self.delta1[k] && x[k] < self.delta2[k]))
    }
}

/// The leader's velocity profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum LeaderProfile<T: Real> {
    /// Constant linear and angular velocity: a circle.
    Constant {
        /// Linear velocity `b_i` (m/s).
        b: T,
        /// Angular velocity `w_i` (rad/s).
        w: T,
    },
    /// One step from `(b0, w0)` to `(b1, w1)` at `t_step`, taken as a plant event.
    Step {
        /// Linear velocity before the step (m/s).
        b0: T,
        /// Angular velocity before the step (rad/s).
        w0: T,
        /// Time of the step (s), `> 0`.
        t_step: T,
        /// Linear velocity after the step (m/s).
        b1: T,
        /// Angular velocity after the step (rad/s).
        w1: T,
    },
}

impl<T: Real> LeaderProfile<T> {
    /// The velocity `(b_i, w_i)` before (`stepped == false`) or after the step.
    pub fn velocity(&self, stepped: bool) -> Vector2<T> {
        match *self {
            LeaderProfile::Constant { b, w } => Vector2::new(b, w),
            LeaderProfile::Step { b0, w0, b1, w1, .. } => {
                if stepped {
                    Vector2::new(b1, w1)
                } else {
                    Vector2::new(b0, w0)
                }
            }
        }
    }

    /// The step time, if any.
    pub fn step_time(&self) -> Option<T> {
        match *self {
            LeaderProfile::Constant { .. } => None,
            LeaderProfile::Step { t_step, .. } => Some(t_step),
        }
    }

    /// The phases `(t_start, b_i, w_i)` in time order (one or two).
    pub fn phases(&self) -> Vec<(T, T, T)> {
        match *self {
            LeaderProfile::Constant { b, w } => vec![(T::zero(), b, w)],
            LeaderProfile::Step {
                b0,
                w0,
                t_step,
                b1,
                w1,
            } => vec![(T::zero(), b0, w0), (t_step, b1, w1)],
        }
    }

    /// Checks that every value is finite and `t_step > 0`.
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            LeaderProfile::Constant { b, w } => {
                finite("b_i", b)?;
                finite("w_i", w)?;
            }
            LeaderProfile::Step {
                b0,
                w0,
                t_step,
                b1,
                w1,
            } => {
                finite("b_i (before the step)", b0)?;
                finite("w_i (before the step)", w0)?;
                validate::positive("t_step", t_step)?;
                finite("b_i (after the step)", b1)?;
                finite("w_i (after the step)", w1)?;
            }
        }
        Ok(())
    }
}

/// The leader scenarios of Sec. V.C.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Scenario {
    /// `b_i = 0.1 m/s`, `w_i = 0.07 rad/s` throughout.
    Constant,
    /// As `Constant`, stepping to `b_i = 0.25 m/s`, `w_i = 0.17 rad/s` at `t = 39 s`.
    Varying,
}

impl Scenario {
    /// The leader profile of this scenario.
    pub fn leader<T: Real>(self) -> LeaderProfile<T> {
        match self {
            Scenario::Constant => LeaderProfile::Constant {
                b: c(0.1),
                w: c(0.07),
            },
            Scenario::Varying => LeaderProfile::Step {
                b0: c(0.1),
                w0: c(0.07),
                t_step: c(39.0),
                b1: c(0.25),
                w1: c(0.17),
            },
        }
    }

    /// The name accepted by [`str::parse`]: `constant` or `varying`.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Constant => "constant",
            Scenario::Varying => "varying",
        }
    }
}

/// An unrecognised name for a [`Scenario`] or an [`ActuatorMode`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{given}`: expected one of {expected}")]
pub struct UnknownName {
    /// What was being parsed.
    pub what: &'static str,
    /// The name given.
    pub given: String,
    /// The accepted names.
    pub expected: &'static str,
}

impl core::str::FromStr for Scenario {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "constant" => Ok(Scenario::Constant),
            "varying" => Ok(Scenario::Varying),
            _ => Err(UnknownName {
                what: "scenario",
                given: s.to_owned(),
                expected: "constant, varying",
            }),
        }
    }
}

/// How the follower's actual velocities follow the commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum ActuatorMode {
    /// First-order lag with time constant `tau` behind an input delay, unit gain (default).
    #[default]
    Lag,
    /// No lag, no delay: actual velocity `= beta(t) * command`.
    Gain,
    /// Lag and delay, with `beta(t)` multiplying the delayed command entering the lag.
    LagBeta,
}

impl ActuatorMode {
    /// The name accepted by [`str::parse`]: `lag`, `gain` or `lag+beta`.
    pub fn name(self) -> &'static str {
        match self {
            ActuatorMode::Lag => "lag",
            ActuatorMode::Gain => "gain",
            ActuatorMode::LagBeta => "lag+beta",
        }
    }
}

impl core::str::FromStr for ActuatorMode {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "lag" => Ok(ActuatorMode::Lag),
            "gain" | "beta" => Ok(ActuatorMode::Gain),
            "lag+beta" | "lagbeta" | "lag-beta" | "lag_beta" => Ok(ActuatorMode::LagBeta),
            _ => Err(UnknownName {
                what: "actuator mode",
                given: s.to_owned(),
                expected: "lag, gain, lag+beta",
            }),
        }
    }
}

/// A multiplicative input gain `beta(t) = mean + amplitude sin(omega t)`, the `beta` of (1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BetaProfile<T: Real> {
    /// Mean value.
    pub mean: T,
    /// Amplitude.
    pub amplitude: T,
    /// Angular frequency (rad/s).
    pub omega: T,
}

impl<T: Real> BetaProfile<T> {
    /// `beta(t) = 0.75 + 0.25 sin(0.3 t)`, in `[0.5, 1]`: the calibrated `beta_lo = 0.5` is its
    /// infimum.
    pub fn paper() -> Self {
        Self {
            mean: c(0.75),
            amplitude: c(0.25),
            omega: c(0.3),
        }
    }

    /// `beta(t)`.
    pub fn value(&self, t: T) -> T {
        self.mean + self.amplitude * (self.omega * t).sin()
    }

    /// `int_t0^t1 beta(t) dt = mean (t1 - t0) + amplitude (cos(omega t0) - cos(omega t1)) / omega`,
    /// written as `(t1 - t0) (mean + amplitude sin(omega m) sinc(omega (t1 - t0) / 2))` with the
    /// midpoint `m = (t0 + t1) / 2`, which has no cancellation for short spans and is right at
    /// `omega = 0` ([`sinc`](super::kinematics::sinc)).
    pub fn integral(&self, t0: T, t1: T) -> T {
        let span = t1 - t0;
        let mid = (t0 + t1) * c::<T>(0.5);
        span * (self.mean
            + self.amplitude
                * (self.omega * mid).sin()
                * super::kinematics::sinc(self.omega * span * c::<T>(0.5)))
    }

    /// The infimum `mean - |amplitude|`.
    pub fn min(&self) -> T {
        self.mean - self.amplitude.abs()
    }

    /// Checks finiteness and `mean - |amplitude| > 0`.
    pub fn validate(&self) -> Result<(), ParamError> {
        finite("beta.mean", self.mean)?;
        finite("beta.amplitude", self.amplitude)?;
        finite("beta.omega", self.omega)?;
        // Finite after the checks above, so the comparison is total.
        if self.min() <= T::zero() {
            return Err(ParamError::new(
                "beta.mean - |beta.amplitude|",
                to_f64(self.min()),
                "> 0 (beta(t) must stay positive)",
            ));
        }
        Ok(())
    }
}

fn no_limits<T>() -> Option<Vector2<T>> {
    None
}

/// The follower's actuator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActuatorParams<T: Real> {
    /// Structure.
    pub mode: ActuatorMode,
    /// Lag time constant `tau > 0` (s); unused by [`ActuatorMode::Gain`].
    pub tau: T,
    /// Input delay `>= 0` (s); unused by [`ActuatorMode::Gain`].
    pub delay: T,
    /// The gain `beta(t)`; used by [`ActuatorMode::Gain`] and [`ActuatorMode::LagBeta`].
    pub beta: BetaProfile<T>,
    /// Velocity limits `[b_max, w_max] > 0` of a real robot's drive, applied to each command as
    /// it is latched (a physical saturation, not an input check); `None` (the default and the
    /// paper's model) for none.
    #[serde(default = "no_limits")]
    pub limits: Option<Vector2<T>>,
}

impl<T: Real> ActuatorParams<T> {
    /// `tau = 0.15 s`, `delay = 0.05 s`, `beta(t) = 0.75 + 0.25 sin(0.3 t)`, in `mode`.
    pub fn paper(mode: ActuatorMode) -> Self {
        Self {
            mode,
            tau: c(0.15),
            delay: c(0.05),
            beta: BetaProfile::paper(),
            limits: None,
        }
    }

    /// The same actuator with velocity limits `|b| <= b_max`, `|w| <= w_max`.
    pub fn with_limits(mut self, b_max: T, w_max: T) -> Self {
        self.limits = Some(Vector2::new(b_max, w_max));
        self
    }

    /// The command the drive can execute: `u` clipped to the limits, if any.
    pub fn saturate(&self, u: &Vector2<T>) -> Vector2<T> {
        match self.limits {
            None => *u,
            Some(l) => u.zip_map(&l, |v, m| v.max(-m).min(m)),
        }
    }

    /// The delay in effect: `delay`, or zero for [`ActuatorMode::Gain`].
    pub fn effective_delay(&self) -> T {
        match self.mode {
            ActuatorMode::Gain => T::zero(),
            _ => self.delay,
        }
    }

    /// Checks `tau > 0`, `delay >= 0` and the gain profile.
    pub fn validate(&self) -> Result<(), ParamError> {
        validate::positive("tau", self.tau)?;
        validate::non_negative("delay", self.delay)?;
        if let Some(l) = self.limits {
            validate::positive("limits[0] (b_max)", l[0])?;
            validate::positive("limits[1] (w_max)", l[1])?;
        }
        self.beta.validate()
    }
}

/// Everything that defines a formation plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FormationParams<T: Real> {
    /// Camera, feature and image box.
    pub camera: CameraParams<T>,
    /// Leader velocity profile.
    pub leader: LeaderProfile<T>,
    /// Follower actuator.
    pub actuator: ActuatorParams<T>,
    /// The leader's initial pose in the fixed frame.
    pub leader_start: Pose<T>,
    /// The initial relative pose (the follower starts at rest).
    pub initial: RelativePose<T>,
    /// Whether the output is lost when `x = pi - pi_d` leaves the open box (the feature left
    /// the usable image). The output is always lost for `x_ij <= 0`.
    pub lose_outside_box: bool,
}

impl<T: Real> FormationParams<T> {
    /// The experiment of Sec. V for a scenario and an actuator: leader at the origin heading
    /// `+x`, follower at rest at `x_ij = 1.2 m`, `y_ij = 0.2 m`, `theta_ij = 0`.
    ///
    /// ```
    /// use asmc_plants::{ActuatorMode, FormationParams, Scenario};
    /// let mode: ActuatorMode = "lag+beta".parse().unwrap();
    /// let mut p = FormationParams::<f32>::paper("varying".parse().unwrap(), mode);
    /// assert_eq!(p.leader.step_time(), Some(39.0));
    /// assert!(p.validate().is_ok());
    /// p.actuator.delay = -0.05;
    /// assert_eq!(p.validate().unwrap_err().name, "delay");
    /// # let _ = Scenario::Constant;
    /// ```
    pub fn paper(scenario: Scenario, mode: ActuatorMode) -> Self {
        Self {
            camera: CameraParams::paper(),
            leader: scenario.leader(),
            actuator: ActuatorParams::paper(mode),
            leader_start: Pose::new(T::zero(), T::zero(), T::zero()),
            initial: RelativePose::new(c(1.2), c(0.2), T::zero()),
            lose_outside_box: true,
        }
    }

    /// Checks every part, `x_ij(0) > 0`, and (when the output is lost outside the box) that
    /// the initial `x = pi(0) - pi_d` is inside the open box.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.camera.validate()?;
        self.leader.validate()?;
        self.actuator.validate()?;
        finite("leader_start.x", self.leader_start.x)?;
        finite("leader_start.y", self.leader_start.y)?;
        finite("leader_start.theta", self.leader_start.theta)?;
        validate::positive("x_ij(0)", self.initial.x)?;
        finite("y_ij(0)", self.initial.y)?;
        finite("theta_ij(0)", self.initial.theta)?;
        let pi = self
            .initial
            .image_point(self.camera.z_i)
            .ok_or_else(|| ParamError::new("x_ij(0)", to_f64(self.initial.x), "> 0"))?;
        let x = pi - self.camera.pi_d;
        if let Some(k) = self
            .camera
            .box_violation(&x)
            .filter(|_| self.lose_outside_box)
        {
            return Err(ParamError::new(
                format!("x(0)[{k}] = pi(0)[{k}] - pi_d[{k}]"),
                to_f64(x[k]),
                format!(
                    "in the open box ({}, {})",
                    to_f64(self.camera.delta1[k]),
                    to_f64(self.camera.delta2[k])
                ),
            ));
        }
        Ok(())
    }
}
