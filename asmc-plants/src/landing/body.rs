//! The quadrotor rigid body: 13 states (position, unit quaternion, velocity, body rates) in a
//! north-east-down inertial frame, thrust along the body's `-z` axis, the torque about the
//! centre of mass, and a linear rate damping.

use asmc_core::ParamError;
use nalgebra::{Matrix3, SVector, Vector3, Vector4};

/// The 13-vector `[p; q; v; omega]`: inertial position (m), quaternion `[w, x, y, z]` of the
/// body-to-inertial rotation, inertial velocity (m/s), body rates (rad/s).
pub type QuadVector = SVector<f64, 13>;

/// The body's state: [`QuadVector`] with named parts. The quaternion is integrated as it comes
/// (the exact kinematics keep its norm; an integrator step changes it by its local error only)
/// and normalised wherever it is read as a rotation ([`QuadState::unit_quaternion`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadState(pub QuadVector);

impl QuadState {
    /// At rest at `position` with the identity attitude.
    pub fn at_rest(position: Vector3<f64>) -> Self {
        let mut v = QuadVector::zeros();
        v.fixed_rows_mut::<3>(0).copy_from(&position);
        v[3] = 1.0;
        Self(v)
    }
    /// Inertial position (m).
    pub fn position(&self) -> Vector3<f64> {
        self.0.fixed_rows::<3>(0).into_owned()
    }
    /// The quaternion `[w, x, y, z]` as integrated (not normalised).
    pub fn quaternion(&self) -> Vector4<f64> {
        self.0.fixed_rows::<4>(3).into_owned()
    }
    /// The quaternion normalised to unit length.
    pub fn unit_quaternion(&self) -> Vector4<f64> {
        let q = self.quaternion();
        q / q.norm()
    }
    /// Inertial velocity (m/s).
    pub fn velocity(&self) -> Vector3<f64> {
        self.0.fixed_rows::<3>(7).into_owned()
    }
    /// Body rates `omega` (rad/s).
    pub fn rates(&self) -> Vector3<f64> {
        self.0.fixed_rows::<3>(10).into_owned()
    }
    /// The body-to-inertial rotation of the normalised quaternion.
    pub fn rotation(&self) -> Matrix3<f64> {
        rotation(&self.unit_quaternion())
    }
}

/// The rotation matrix (body to inertial) of a unit quaternion `[w, x, y, z]`.
pub fn rotation(q: &Vector4<f64>) -> Matrix3<f64> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// The `X-Y-Z` Euler angles `[phi, theta, psi]` of a unit quaternion, `R = R_x(phi) R_y(theta)
/// R_z(psi)` (the sequence of the lab's attitude loop).
pub fn euler_xyz(q: &Vector4<f64>) -> Vector3<f64> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let s = (2.0 * (x * z + y * w)).clamp(-1.0, 1.0);
    Vector3::new(
        (-2.0 * (y * z - x * w)).atan2(w * w - x * x - y * y + z * z),
        s.asin(),
        (-2.0 * (x * y - z * w)).atan2(w * w + x * x - y * y - z * z),
    )
}

/// The heading `psi = atan2(2(w z + x y), 1 - 2(y^2 + z^2))` (the yaw of the `Z-Y-X` sequence),
/// which orients the virtual image plane.
pub fn heading(q: &Vector4<f64>) -> f64 {
    (2.0 * (q[0] * q[3] + q[1] * q[2])).atan2(1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]))
}

/// A rotation by `psi` about the inertial `z` axis.
pub fn rot_z(psi: f64) -> Matrix3<f64> {
    let (s, c) = psi.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The command the body receives: torque about the body axes (N m) and collective thrust (N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyCommand {
    /// Body torque (N m).
    pub torque: Vector3<f64>,
    /// Thrust (N), along the body's `-z` axis.
    pub thrust: f64,
}

/// The actuator limits: thrust in `[thrust_min, thrust_max]`, `|tau_x|, |tau_y| <=
/// torque_xy_max`, `|tau_z| <= torque_z_max`, and the rate commands of the attitude loop
/// within `rate_max` per axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLimits {
    /// Smallest thrust (N).
    pub thrust_min: f64,
    /// Largest thrust (N).
    pub thrust_max: f64,
    /// Largest roll and pitch torque (N m).
    pub torque_xy_max: f64,
    /// Largest yaw torque (N m).
    pub torque_z_max: f64,
    /// Largest commanded body rate per axis (rad/s).
    pub rate_max: Vector3<f64>,
}

impl ActuatorLimits {
    /// The lab's X500 limits: thrust `[0, 60]` N, torque `1.85` / `1.0` N m, rates `(4, 4, 2)`
    /// rad/s.
    pub fn x500() -> Self {
        Self {
            thrust_min: 0.0,
            thrust_max: 60.0,
            torque_xy_max: 1.85,
            torque_z_max: 1.0,
            rate_max: Vector3::new(4.0, 4.0, 2.0),
        }
    }

    /// Checks the limits: finite, `0 <= thrust_min < thrust_max`, positive torque and rate
    /// limits.
    pub fn validate(&self) -> Result<(), ParamError> {
        asmc_core::validate::non_negative("limits.thrust_min", self.thrust_min)?;
        asmc_core::validate::positive("limits.thrust_max", self.thrust_max)?;
        if self.thrust_max <= self.thrust_min {
            return Err(ParamError::new(
                "limits.thrust_max",
                self.thrust_max,
                "> limits.thrust_min",
            ));
        }
        asmc_core::validate::positive("limits.torque_xy_max", self.torque_xy_max)?;
        asmc_core::validate::positive("limits.torque_z_max", self.torque_z_max)?;
        for k in 0..3 {
            asmc_core::validate::positive(&format!("limits.rate_max[{k}]"), self.rate_max[k])?;
        }
        Ok(())
    }

    /// The torque limit of axis `k` (0, 1: roll, pitch; 2: yaw).
    pub fn torque_max(&self, k: usize) -> f64 {
        if k < 2 {
            self.torque_xy_max
        } else {
            self.torque_z_max
        }
    }
}

/// The rigid body's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadBody {
    /// Mass (kg).
    pub mass: f64,
    /// The principal moments of inertia (kg m^2).
    pub inertia: Vector3<f64>,
    /// The linear rate damping `D` of `omega_dot = J^{-1}(tau - omega x J omega) - D omega`
    /// (1/s).
    pub damping: Vector3<f64>,
    /// Gravity (m/s^2), along the inertial `+z` (down) axis.
    pub gravity: f64,
}

impl QuadBody {
    /// The lab's X500: `m = 2.114` kg, `J = diag(0.0256, 0.0256, 0.0440)`, `D = diag(0.05,
    /// 0.05, 0.02)`, `g = 9.81`.
    pub fn x500() -> Self {
        Self {
            mass: 2.114,
            inertia: Vector3::new(0.0256, 0.0256, 0.0440),
            damping: Vector3::new(0.05, 0.05, 0.02),
            gravity: 9.81,
        }
    }

    /// Checks the constants: positive mass and inertia, non-negative damping and gravity.
    pub fn validate(&self) -> Result<(), ParamError> {
        asmc_core::validate::positive("body.mass", self.mass)?;
        for k in 0..3 {
            asmc_core::validate::positive(&format!("body.inertia[{k}]"), self.inertia[k])?;
            asmc_core::validate::non_negative(&format!("body.damping[{k}]"), self.damping[k])?;
        }
        asmc_core::validate::non_negative("body.gravity", self.gravity)?;
        Ok(())
    }

    /// The equations of motion, `p' = v`, `v' = R [0, 0, -T]/m + g e3`,
    /// `q' = 1/2 [0, -omega^T; omega, -[omega]x] q`, `omega' = J^{-1}(tau - omega x J omega) -
    /// D omega`, with `R` from the normalised quaternion.
    pub fn derivative(&self, x: &QuadVector, u: &BodyCommand) -> QuadVector {
        let s = QuadState(*x);
        let q = s.quaternion();
        let v = s.velocity();
        let w = s.rates();
        let r = rotation(&(q / q.norm()));
        let acc = r * Vector3::new(0.0, 0.0, -u.thrust / self.mass)
            + Vector3::new(0.0, 0.0, self.gravity);
        let dq = 0.5
            * Vector4::new(
                -w.dot(&q.fixed_rows::<3>(1)),
                q[0] * w[0] + (w[2] * q[2] - w[1] * q[3]),
                q[0] * w[1] + (w[0] * q[3] - w[2] * q[1]),
                q[0] * w[2] + (w[1] * q[1] - w[0] * q[2]),
            );
        let jw = self.inertia.component_mul(&w);
        let dw =
            (u.torque - w.cross(&jw)).component_div(&self.inertia) - self.damping.component_mul(&w);
        let mut d = QuadVector::zeros();
        d.fixed_rows_mut::<3>(0).copy_from(&v);
        d.fixed_rows_mut::<4>(3).copy_from(&dq);
        d.fixed_rows_mut::<3>(7).copy_from(&acc);
        d.fixed_rows_mut::<3>(10).copy_from(&dw);
        d
    }
}

/// The integrator of one hold (the command is held constant over the step).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyIntegrator {
    /// Butcher's six-stage fifth-order Runge-Kutta method (the lab's `RK5`), one step per hold.
    Rk5,
    /// The classical fourth-order Runge-Kutta method, one step per hold.
    Rk4,
}

/// One step of `y' = f(y)` by `method` over `h`.
pub fn integrate_step<const N: usize, F>(
    method: BodyIntegrator,
    f: F,
    y: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N>
where
    F: Fn(&SVector<f64, N>) -> SVector<f64, N>,
{
    match method {
        BodyIntegrator::Rk5 => {
            // Butcher (1964), fifth order, six stages.
            let k1 = f(y);
            let k2 = f(&(y + k1 * (h / 4.0)));
            let k3 = f(&(y + (k1 + k2) * (h / 8.0)));
            let k4 = f(&(y + (k3 * 2.0 - k2) * (h / 2.0)));
            let k5 = f(&(y + (k1 * 3.0 + k4 * 9.0) * (h / 16.0)));
            let k6 =
                f(&(y + (k1 * -3.0 + k2 * 2.0 + k3 * 12.0 - k4 * 12.0 + k5 * 8.0) * (h / 7.0)));
            y + (k1 * 7.0 + k3 * 32.0 + k4 * 12.0 + k5 * 32.0 + k6 * 7.0) * (h / 90.0)
        }
        BodyIntegrator::Rk4 => {
            let k1 = f(y);
            let k2 = f(&(y + k1 * (h / 2.0)));
            let k3 = f(&(y + k2 * (h / 2.0)));
            let k4 = f(&(y + k3 * h));
            y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
        }
    }
}
