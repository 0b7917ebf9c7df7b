//! A geometric attitude controller on SO(3) (Lee, Leok and McClamroch 2010), the inner loop of
//! the lab's comparison baselines: from a desired force vector to thrust and torque.

use super::body::{ActuatorLimits, BodyCommand, QuadBody, QuadState};
use asmc_core::ParamError;
use nalgebra::{Matrix3, Vector3};

/// The gains `k_R` (attitude error) and `k_Omega` (rate error), diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometricGains {
    /// `k_R` per body axis.
    pub k_r: Vector3<f64>,
    /// `k_Omega` per body axis.
    pub k_omega: Vector3<f64>,
}

impl GeometricGains {
    /// The lab's shared gains for its baselines: `k_R = (0.8, 0.8, 0.4)`, `k_Omega = (0.15,
    /// 0.15, 0.08)`.
    pub fn lab() -> Self {
        Self {
            k_r: Vector3::new(0.8, 0.8, 0.4),
            k_omega: Vector3::new(0.15, 0.15, 0.08),
        }
    }

    /// Checks the gains: finite and non-negative.
    pub fn validate(&self) -> Result<(), ParamError> {
        for k in 0..3 {
            asmc_core::validate::non_negative(&format!("geometric.k_r[{k}]"), self.k_r[k])?;
            asmc_core::validate::non_negative(&format!("geometric.k_omega[{k}]"), self.k_omega[k])?;
        }
        Ok(())
    }
}

/// The controller's output at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometricOutput {
    /// The command (torque and thrust saturated to the limits).
    pub command: BodyCommand,
    /// The desired attitude `R_d`.
    pub desired: Matrix3<f64>,
}

/// Thrust and torque for the desired inertial force `force` (N, the thrust vector including
/// gravity's compensation, NED) and heading `psi_d`: `T = ||F||`, `b3_d = -F/||F||`, `b2_d =
/// b3_d x (cos psi_d, sin psi_d, 0)` normalised (`(0, 1, 0)` if degenerate), `b1_d = b2_d x
/// b3_d` (`R_d = I` for `||F|| < 1e-6`); `e_R = 1/2 vee(R_d^T R - R^T R_d)`, `e_Omega =
/// Omega` (zero desired rate), `tau = -k_R e_R - k_Omega e_Omega + Omega x J Omega`; torque
/// and thrust saturated to `limits`.
pub fn geometric_attitude(
    body: &QuadBody,
    limits: &ActuatorLimits,
    gains: &GeometricGains,
    quad: &QuadState,
    force: &Vector3<f64>,
    psi_d: f64,
) -> GeometricOutput {
    let f = force.norm();
    let desired = if f < 1e-6 {
        Matrix3::identity()
    } else {
        let b3 = -force / f;
        let heading = Vector3::new(psi_d.cos(), psi_d.sin(), 0.0);
        let raw = b3.cross(&heading);
        let n = raw.norm();
        let b2 = if n < 1e-6 {
            Vector3::new(0.0, 1.0, 0.0)
        } else {
            raw / n
        };
        let b1 = b2.cross(&b3);
        Matrix3::from_columns(&[b1, b2, b3])
    };
    let r = quad.rotation();
    let skew = (desired.transpose() * r - r.transpose() * desired) * 0.5;
    let e_r = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
    let w = quad.rates();
    let jw = body.inertia.component_mul(&w);
    let raw = -gains.k_r.component_mul(&e_r) - gains.k_omega.component_mul(&w) + w.cross(&jw);
    let torque = Vector3::from_fn(|k, _| raw[k].clamp(-limits.torque_max(k), limits.torque_max(k)));
    GeometricOutput {
        command: BodyCommand {
            torque,
            thrust: f.clamp(limits.thrust_min, limits.thrust_max),
        },
        desired,
    }
}
