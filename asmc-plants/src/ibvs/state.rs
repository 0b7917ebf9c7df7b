//! The camera's state: its pose (position and attitude quaternion, continuous) and the latched
//! twist (discrete). `Copy`, heap-free.

use asmc_core::real::is_finite;
use asmc_core::{Real, StateSpace};
use nalgebra::{Quaternion, UnitQuaternion, Vector3, Vector6};

/// The state of an [`IbvsPlant`](super::IbvsPlant).
///
/// Continuous (integrated): `position` and `attitude`. The attitude quaternion is integrated
/// as four numbers (`q' = q (0, omega) / 2`) and renormalised whenever a command is latched
/// and whenever it is read ([`CameraState::rotation`]), so integration drift never reaches
/// the projection. Discrete: `twist`, the latched command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraState<T: Real> {
    /// Camera centre in the world frame (m).
    pub position: Vector3<T>,
    /// Camera-to-world rotation as a quaternion (unit up to integration drift).
    pub attitude: Quaternion<T>,
    /// The latched twist `[v; omega]` in the camera frame (m/s, rad/s).
    pub twist: Vector6<T>,
}

impl<T: Real> CameraState<T> {
    /// A camera at rest at `position` with attitude `rotation`.
    pub fn at_rest(position: Vector3<T>, rotation: UnitQuaternion<T>) -> Self {
        Self {
            position,
            attitude: rotation.into_inner(),
            twist: Vector6::zeros(),
        }
    }

    /// The camera-to-world rotation (the attitude renormalised).
    pub fn rotation(&self) -> UnitQuaternion<T> {
        UnitQuaternion::new_normalize(self.attitude)
    }

    /// A world point in the camera frame: `R^T (P - p)`.
    pub fn to_camera(&self, world: &Vector3<T>) -> Vector3<T> {
        self.rotation()
            .inverse_transform_vector(&(world - self.position))
    }
}

impl<T: Real> StateSpace<T> for CameraState<T> {
    fn axpy(&self, h: T, d: &Self) -> Self {
        Self {
            position: self.position + d.position * h,
            attitude: Quaternion::from(self.attitude.coords + d.attitude.coords * h),
            twist: self.twist,
        }
    }

    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        let parts = |s: &Self| {
            let q = s.attitude.coords;
            [
                s.position[0],
                s.position[1],
                s.position[2],
                q[0],
                q[1],
                q[2],
                q[3],
            ]
        };
        parts(self).accumulate_error(&parts(err), &parts(other), atol, rtol, acc);
    }

    fn is_finite(&self) -> bool {
        self.position.iter().all(|v| is_finite(*v))
            && self.attitude.coords.iter().all(|v| is_finite(*v))
    }
}
