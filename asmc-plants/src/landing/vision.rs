//! The downward camera, the four coplanar target points, the target's motion and the virtual
//! image plane (a camera frame with the body's heading but level: the image features there do
//! not move with roll and pitch).

use super::body::{heading, rot_z, QuadState};
use asmc_core::ParamError;
use nalgebra::{Matrix3, Vector2, Vector3, Vector4};

/// The number of target points.
pub const TARGET_POINTS: usize = 4;

/// The landing target: four coplanar points in its own frame (centred on their mean) moving
/// with a constant velocity and no rotation, `p_t(t) = p_t(0) + v_t t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// The points in the target frame (m), centred: their mean is the origin.
    pub points: [Vector3<f64>; TARGET_POINTS],
    /// The target's position at `t = 0` (m).
    pub initial_position: Vector3<f64>,
    /// The target's velocity (m/s).
    pub velocity: Vector3<f64>,
}

impl Target {
    /// The lab's pad: the points `(-20, 20), (15, 15), (15, -15), (-15, -15)` / 250 m, centred
    /// on their mean, at the origin and moving at `(0.5, 0.5, 0)` m/s (its "Linear" motion).
    pub fn lab() -> Self {
        let raw = [(-20.0, 20.0), (15.0, 15.0), (15.0, -15.0), (-15.0, -15.0)];
        let mean = raw.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        let (mx, my) = (mean.0 / 4.0, mean.1 / 4.0);
        let points =
            raw.map(|(x, y)| Vector3::new(x / 250.0 - mx / 250.0, y / 250.0 - my / 250.0, 0.0));
        Self {
            points,
            initial_position: Vector3::zeros(),
            velocity: Vector3::new(0.5, 0.5, 0.0),
        }
    }

    /// The target's position at `t`.
    pub fn position(&self, t: f64) -> Vector3<f64> {
        self.initial_position + self.velocity * t
    }

    /// The points in the inertial frame at `t`.
    pub fn world_points(&self, t: f64) -> [Vector3<f64>; TARGET_POINTS] {
        let c = self.position(t);
        self.points.map(|p| p + c)
    }

    /// Checks the target: finite, points coplanar (`z = 0` in the target frame) and centred,
    /// not all on a line.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (k, p) in self.points.iter().enumerate() {
            for i in 0..3 {
                asmc_core::validate::finite(&format!("target.points[{k}][{i}]"), p[i])?;
            }
            if p.z != 0.0 {
                return Err(ParamError::new(
                    format!("target.points[{k}][2]"),
                    p.z,
                    "= 0 (coplanar points in the target frame)",
                ));
            }
        }
        let mean: Vector3<f64> = self.points.iter().sum::<Vector3<f64>>() / 4.0;
        if mean.norm() > 1e-12 {
            return Err(ParamError::new(
                "target.points",
                mean.norm(),
                "mean point at the origin (|mean| <= 1e-12)",
            ));
        }
        let a = self.points[1] - self.points[0];
        let spread = (1..4)
            .map(|k| a.cross(&(self.points[k] - self.points[0])).norm())
            .fold(0.0, f64::max);
        if spread <= 1e-9 {
            return Err(ParamError::new(
                "target.points",
                spread,
                "not collinear (area > 1e-9)",
            ));
        }
        for i in 0..3 {
            asmc_core::validate::finite(&format!("target.velocity[{i}]"), self.velocity[i])?;
            asmc_core::validate::finite(
                &format!("target.initial_position[{i}]"),
                self.initial_position[i],
            )?;
        }
        Ok(())
    }
}

/// The camera: focal length (pixels) and the height `z_f` of the camera above the pad at
/// touchdown, added to every depth (`Z = z + z_f`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Focal length (pixels).
    pub focal_px: f64,
    /// The landing height `z_f` (m).
    pub landing_height: f64,
}

impl Camera {
    /// The lab's camera: `f = 135` px, `z_f = 0.1` m.
    pub fn lab() -> Self {
        Self {
            focal_px: 135.0,
            landing_height: 0.1,
        }
    }

    /// Checks the camera: positive focal length and landing height.
    pub fn validate(&self) -> Result<(), ParamError> {
        asmc_core::validate::positive("camera.focal_px", self.focal_px)?;
        asmc_core::validate::positive("camera.landing_height", self.landing_height)?;
        Ok(())
    }

    /// The points on the body camera's image (pixels): `C_P_j = R_c^T (P_j - p_c)`, projected
    /// with the depth of the target's centre, `f / (Z_tc + z_f) [C_P_j]_xy`.
    pub fn image_points(
        &self,
        body: &QuadState,
        target: &Target,
        t: f64,
    ) -> [Vector2<f64>; TARGET_POINTS] {
        self.project(&body.rotation(), body, target, t)
    }

    /// The virtual image plane's points (pixels): as [`Camera::image_points`] in the frame
    /// `R_V = R_z(psi)` of the body's heading.
    pub fn virtual_points(
        &self,
        body: &QuadState,
        target: &Target,
        t: f64,
    ) -> [Vector2<f64>; TARGET_POINTS] {
        self.project(&rot_z(heading(&body.unit_quaternion())), body, target, t)
    }

    fn project(
        &self,
        r: &Matrix3<f64>,
        body: &QuadState,
        target: &Target,
        t: f64,
    ) -> [Vector2<f64>; TARGET_POINTS] {
        let pc = body.position();
        let depth = (r.transpose() * (target.position(t) - pc)).z + self.landing_height;
        let scale = self.focal_px / depth;
        target
            .world_points(t)
            .map(|p| (r.transpose() * (p - pc)).xy() * scale)
    }

    /// The desired image (pixels): the pad seen from `z_f` straight above its centre,
    /// `f / z_f [P_j]_xy`.
    pub fn desired_points(&self, target: &Target) -> [Vector2<f64>; TARGET_POINTS] {
        target
            .points
            .map(|p| p.xy() * (self.focal_px / self.landing_height))
    }

    /// What the controller sees in the virtual image plane (analytic, noise-free): the
    /// features, the optic flow and the plane's angular rate.
    pub fn virtual_view(&self, body: &QuadState, target: &Target, t: f64) -> VirtualView {
        let r_v = rot_z(heading(&body.unit_quaternion()));
        let pc = body.position();
        let rel = r_v.transpose() * (target.position(t) - pc);
        let depth = rel.z + self.landing_height;
        let points = self.project(&r_v, body, target, t);
        let s = image_features(&points.map(|p| p / self.focal_px));
        let flow = r_v.transpose() * (target.velocity - body.velocity()) / depth;
        let yaw_rate = (body.rotation() * body.rates()).z;
        let rate = r_v.transpose() * Vector3::new(0.0, 0.0, -yaw_rate);
        VirtualView {
            features: s,
            flow,
            rate,
            depth,
            r_v,
            points,
        }
    }
}

/// The virtual image plane's signals at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualView {
    /// `s = [x_g, y_g, 1, alpha]`: the points' centroid (normalised), 1, and the orientation
    /// of their second moments ([`image_features`]).
    pub features: Vector4<f64>,
    /// The optic flow `h = R_V^T (v_t - v_c) / Z`, `Z` the target's depth plus `z_f`.
    pub flow: Vector3<f64>,
    /// The virtual plane's angular rate `R_V^T (omega_t - [0, 0, (R_c omega)_z])` (the target
    /// does not rotate).
    pub rate: Vector3<f64>,
    /// The depth `Z` (m).
    pub depth: f64,
    /// The virtual plane's rotation `R_V = R_z(psi)`.
    pub r_v: Matrix3<f64>,
    /// The virtual image points (pixels).
    pub points: [Vector2<f64>; TARGET_POINTS],
}

/// The image features of normalised points: the centroid `x_g = m10/m00`, `y_g = m01/m00`
/// (moments `m_ij = sum x^i y^j`), the constant `1`, and the orientation `alpha = 1/2
/// atan2(2 mu11, mu20 - mu02)` of the centred second moments `mu_ij` (set to zero when
/// `|alpha| < 1e-3`, as in the lab's code).
pub fn image_features(points: &[Vector2<f64>; TARGET_POINTS]) -> Vector4<f64> {
    let n = points.len() as f64;
    let g = points.iter().sum::<Vector2<f64>>() / n;
    let (mut mu20, mut mu02, mut mu11) = (0.0, 0.0, 0.0);
    for p in points {
        let d = p - g;
        mu20 += d.x * d.x;
        mu02 += d.y * d.y;
        mu11 += d.x * d.y;
    }
    let mut alpha = 0.5 * (2.0 * mu11).atan2(mu20 - mu02);
    if alpha.abs() < 1e-3 {
        alpha = 0.0;
    }
    Vector4::new(g.x, g.y, 1.0, alpha)
}
