//! The visual-servoing plant: a free-flying camera (6-DOF, twist input) observing three target
//! points, its parameters and the depth feed its output publishes.

use super::geometry::{
    check_in_image, check_interaction, project, IbvsError, COLLINEAR_AREA_MIN, POINTS, RCOND_MIN,
};
use super::state::CameraState;
use asmc_core::real::{c, is_finite};
use asmc_core::{OutputLost, ParamError, Plant, Real};
use nalgebra::{Quaternion, UnitQuaternion, Vector2, Vector3, Vector6};
use std::sync::{Arc, Mutex, PoisonError};

/// The depths `Z_1..Z_3` of the three points at the plant's latest output, shared between the
/// plant (which writes them, like the depth channel of an RGB-D camera read with the image)
/// and an [`IbvsModel`](super::IbvsModel) with known depth (which reads them).
///
/// The sampled simulator calls [`Plant::output`] at every sample instant immediately before
/// measuring and evaluating the controller, so the model evaluated at `t_k` sees the depths at
/// `t_k` (noise-free: camera noise is on the image coordinates only). A clone shares the same
/// cell; reading and writing allocate nothing. The cell is a mutex (uncontended in a run), so a
/// plant and its model can be sent to another thread together (a campaign's worker); one
/// feed per run all the same, since two runs writing one feed would read each other's depths.
#[derive(Debug, Clone)]
pub struct DepthFeed<T: Real>(Arc<Mutex<[T; POINTS]>>);

impl<T: Real> DepthFeed<T> {
    /// A feed holding `depths`.
    ///
    /// ```
    /// use asmc_plants::ibvs::DepthFeed;
    /// use nalgebra::Vector3;
    /// let feed = DepthFeed::new(Vector3::new(1.0, 2.0, 3.0));
    /// feed.set(&Vector3::new(1.5, 2.0, 3.0));
    /// assert_eq!(feed.get(), Vector3::new(1.5, 2.0, 3.0));
    /// ```
    pub fn new(depths: Vector3<T>) -> Self {
        Self(Arc::new(Mutex::new([depths[0], depths[1], depths[2]])))
    }
    /// The latest depths.
    pub fn get(&self) -> Vector3<T> {
        // A poisoned lock still holds a whole `[T; 3]` (a write is one assignment).
        let d = *self.0.lock().unwrap_or_else(PoisonError::into_inner);
        Vector3::new(d[0], d[1], d[2])
    }
    /// Publishes new depths.
    pub fn set(&self, depths: &Vector3<T>) {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner) = [depths[0], depths[1], depths[2]];
    }
}

/// Parameters of an [`IbvsPlant`]: the target, the desired and initial camera poses, the
/// image box and the target's motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IbvsParams<T: Real> {
    /// The three target points in the world frame at `t = 0` (m).
    pub target: [Vector3<T>; POINTS],
    /// The target's constant translational velocity in the world frame (m/s); zero for a
    /// static target. Unknown to the controller: it enters the plant's `alpha`.
    pub target_velocity: Vector3<T>,
    /// The desired camera pose: centre (world frame).
    pub desired_position: Vector3<T>,
    /// The desired camera pose: camera-to-world rotation.
    pub desired_rotation: UnitQuaternion<T>,
    /// The initial camera centre (world frame).
    pub initial_position: Vector3<T>,
    /// The initial camera-to-world rotation.
    pub initial_rotation: UnitQuaternion<T>,
    /// Lower corner of the field-of-view box on each point's normalised `(x, y)`.
    pub image_lower: Vector2<T>,
    /// Upper corner of the field-of-view box on each point's normalised `(x, y)`.
    pub image_upper: Vector2<T>,
    /// Whether the output is lost when a feature leaves the image box (it always is when a
    /// point goes behind the camera).
    pub lose_outside_box: bool,
}

impl<T: Real> IbvsParams<T> {
    /// The standard set-up: three points `(-0.25, -0.2)`, `(0.25, -0.2)`, `(0, 0.25)` in the
    /// plane `Z_w = 0`; desired camera 1 m in front of it looking along `+Z_w` (so
    /// `s* = [-0.25, -0.2, 0.25, -0.2, 0, 0.25]`, `Z* = 1`); image box `|x| < 0.5`,
    /// `|y| < 0.4` (a 90 x 77 degree field of view); static target; initial pose displaced by
    /// `(0.03, -0.02, -0.1)` m and rotated by the rotation vector `(0.04, -0.03, 0.2)` rad in
    /// the desired camera's frame ([`IbvsParams::with_initial_offset`]).
    ///
    /// ```
    /// use asmc_plants::ibvs::{IbvsParams, IbvsPlant};
    /// assert!(IbvsPlant::new(IbvsParams::<f64>::standard()).is_ok());
    /// ```
    pub fn standard() -> Self {
        let p = Self {
            target: [
                Vector3::new(c(-0.25), c(-0.2), T::zero()),
                Vector3::new(c(0.25), c(-0.2), T::zero()),
                Vector3::new(T::zero(), c(0.25), T::zero()),
            ],
            target_velocity: Vector3::zeros(),
            desired_position: Vector3::new(T::zero(), T::zero(), -T::one()),
            desired_rotation: UnitQuaternion::identity(),
            initial_position: Vector3::new(T::zero(), T::zero(), -T::one()),
            initial_rotation: UnitQuaternion::identity(),
            image_lower: Vector2::new(c(-0.5), c(-0.4)),
            image_upper: Vector2::new(c(0.5), c(0.4)),
            lose_outside_box: true,
        };
        p.with_initial_offset(
            Vector3::new(c(0.03), c(-0.02), c(-0.1)),
            Vector3::new(c(0.04), c(-0.03), c(0.2)),
        )
    }

    /// The same with the initial camera displaced from the desired one by `translation` and
    /// rotated by the rotation vector `rotation`, both in the desired camera's frame:
    /// `p0 = p* + R* dp`, `R0 = R* exp([dr]x)`.
    pub fn with_initial_offset(mut self, translation: Vector3<T>, rotation: Vector3<T>) -> Self {
        self.initial_position =
            self.desired_position + self.desired_rotation.transform_vector(&translation);
        self.initial_rotation = self.desired_rotation * UnitQuaternion::from_scaled_axis(rotation);
        self
    }

    /// The same with a target moving at `velocity` (world frame, m/s).
    pub fn with_target_velocity(mut self, velocity: Vector3<T>) -> Self {
        self.target_velocity = velocity;
        self
    }
}

/// The visual-servoing plant: a camera with pose `(p, R)` driven by its twist `u = [v; omega]`
/// in the camera frame (`p' = R v`, `R' = R [omega]x`), observing three target points.
///
/// Output: `x = s - s*`, `s = [x_1, y_1, x_2, y_2, x_3, y_3]` the normalised image points, so
/// that, in the form (1),
///
/// ```text
/// x' = alpha(x, t) + Phi(s, Z) u,   Phi = [L_1; L_2; L_3]  (stacked point interaction matrices)
/// alpha_i = (1/Z_i) [[1, 0, -x_i], [0, 1, -y_i]] R^T V_target   (the target's motion)
/// ```
///
/// with `beta = 1` (the twist is executed exactly). Lost when a point is behind the camera or,
/// by default, when a feature leaves the image box.
#[derive(Debug, Clone)]
pub struct IbvsPlant<T: Real> {
    params: IbvsParams<T>,
    s_star: Vector6<T>,
    z_star: Vector3<T>,
    depths: DepthFeed<T>,
}

fn pose_error(name: &str, e: IbvsError) -> ParamError {
    ParamError::new(
        name,
        e,
        "a pose that sees all three points in front of the camera, inside the image box, not \
         collinear, with a well-conditioned interaction matrix",
    )
}

impl<T: Real> IbvsPlant<T> {
    /// A plant from `params`, checked: every number finite, the image box non-empty, and both
    /// the desired and the initial pose see every point in front of the camera, strictly
    /// inside the image box, with a non-singular interaction matrix ([`check_interaction`]).
    ///
    /// ```
    /// use asmc_plants::ibvs::{IbvsParams, IbvsPlant};
    /// use nalgebra::Vector3;
    /// // Turned away from the target: refused with the reason.
    /// let p = IbvsParams::<f64>::standard().with_initial_offset(Vector3::zeros(), Vector3::new(0.0, 3.0, 0.0));
    /// let e = IbvsPlant::new(p).unwrap_err();
    /// assert_eq!(e.name, "initial pose");
    /// ```
    pub fn new(params: IbvsParams<T>) -> Result<Self, ParamError> {
        let p = &params;
        let vecs: [(&str, &[T]); 6] = [
            ("target[0]", p.target[0].as_slice()),
            ("target[1]", p.target[1].as_slice()),
            ("target[2]", p.target[2].as_slice()),
            ("target_velocity", p.target_velocity.as_slice()),
            ("desired_position", p.desired_position.as_slice()),
            ("initial_position", p.initial_position.as_slice()),
        ];
        for (name, v) in vecs {
            for (k, x) in v.iter().enumerate() {
                asmc_core::validate::finite(&format!("{name}[{k}]"), *x)?;
            }
        }
        for (name, q) in [
            ("desired_rotation", &p.desired_rotation),
            ("initial_rotation", &p.initial_rotation),
        ] {
            for (k, x) in q.coords.iter().enumerate() {
                asmc_core::validate::finite(&format!("{name}[{k}]"), *x)?;
            }
        }
        for k in 0..2 {
            asmc_core::validate::finite(&format!("image_lower[{k}]"), p.image_lower[k])?;
            asmc_core::validate::finite(&format!("image_upper[{k}]"), p.image_upper[k])?;
            if !super::geometry::exceeds(p.image_upper[k], p.image_lower[k]) {
                return Err(ParamError::new(
                    format!("image_upper[{k}]"),
                    asmc_core::real::to_f64(p.image_upper[k]),
                    format_args!(
                        "> image_lower[{k}] = {}",
                        asmc_core::real::to_f64(p.image_lower[k])
                    ),
                ));
            }
        }
        let desired = CameraState::at_rest(p.desired_position, p.desired_rotation);
        let (s_star, z_star) =
            features_at(p, T::zero(), &desired).map_err(|e| pose_error("desired pose", e))?;
        check_pose(p, &s_star, &z_star).map_err(|e| pose_error("desired pose", e))?;
        let initial = CameraState::at_rest(p.initial_position, p.initial_rotation);
        let (s0, z0) =
            features_at(p, T::zero(), &initial).map_err(|e| pose_error("initial pose", e))?;
        check_pose(p, &s0, &z0).map_err(|e| pose_error("initial pose", e))?;
        Ok(Self {
            params,
            s_star,
            z_star,
            depths: DepthFeed::new(z0),
        })
    }

    /// The standard set-up ([`IbvsParams::standard`]).
    pub fn standard() -> Self {
        Self::new(IbvsParams::standard()).expect("the standard set-up is valid")
    }

    /// The parameters.
    pub fn params(&self) -> &IbvsParams<T> {
        &self.params
    }

    /// The initial state: the initial pose, at rest.
    pub fn initial_state(&self) -> CameraState<T> {
        CameraState::at_rest(self.params.initial_position, self.params.initial_rotation)
    }

    /// The desired features `s*`.
    pub fn desired_features(&self) -> Vector6<T> {
        self.s_star
    }

    /// The desired depths `Z*`.
    pub fn desired_depths(&self) -> Vector3<T> {
        self.z_star
    }

    /// The feed on which this plant's output publishes the points' depths (a clone shares it).
    pub fn depth_feed(&self) -> DepthFeed<T> {
        self.depths.clone()
    }

    /// The lower corner of the box on `x = s - s*` (for the constraint map).
    pub fn box_lower(&self) -> Vector6<T> {
        super::geometry::stacked_box(&self.params.image_lower) - self.s_star
    }

    /// The upper corner of the box on `x = s - s*` (for the constraint map).
    pub fn box_upper(&self) -> Vector6<T> {
        super::geometry::stacked_box(&self.params.image_upper) - self.s_star
    }

    /// The target points in the world frame at `t`.
    pub fn target_at(&self, t: T) -> [Vector3<T>; POINTS] {
        target_at(&self.params, t)
    }

    /// The features `s` and depths `Z` at `t` in state `state`, or why there are none.
    pub fn features(
        &self,
        t: T,
        state: &CameraState<T>,
    ) -> Result<(Vector6<T>, Vector3<T>), IbvsError> {
        features_at(&self.params, t, state)
    }

    /// The drift `alpha(x, t)` of the features caused by the target's motion (zero for a static
    /// target), given the features `s` and depths `z` at `state`.
    pub fn target_drift(
        &self,
        state: &CameraState<T>,
        s: &Vector6<T>,
        z: &Vector3<T>,
    ) -> Vector6<T> {
        let vc = state
            .rotation()
            .inverse_transform_vector(&self.params.target_velocity);
        let mut a = Vector6::zeros();
        for i in 0..POINTS {
            let (x, y) = (s[2 * i], s[2 * i + 1]);
            a[2 * i] = (vc[0] - x * vc[2]) / z[i];
            a[2 * i + 1] = (vc[1] - y * vc[2]) / z[i];
        }
        a
    }
}

fn target_at<T: Real>(p: &IbvsParams<T>, t: T) -> [Vector3<T>; POINTS] {
    let shift = p.target_velocity * t;
    [
        p.target[0] + shift,
        p.target[1] + shift,
        p.target[2] + shift,
    ]
}

fn features_at<T: Real>(
    p: &IbvsParams<T>,
    t: T,
    state: &CameraState<T>,
) -> Result<(Vector6<T>, Vector3<T>), IbvsError> {
    let pts = target_at(p, t);
    let mut s = Vector6::zeros();
    let mut z = Vector3::zeros();
    for (i, pt) in pts.iter().enumerate() {
        let xc = state.to_camera(pt);
        let im = project(i, &xc)?;
        s[2 * i] = im[0];
        s[2 * i + 1] = im[1];
        z[i] = xc[2];
    }
    Ok((s, z))
}

fn check_pose<T: Real>(p: &IbvsParams<T>, s: &Vector6<T>, z: &Vector3<T>) -> Result<(), IbvsError> {
    check_in_image(s, &p.image_lower, &p.image_upper)?;
    check_interaction(s, z, COLLINEAR_AREA_MIN, RCOND_MIN)?;
    Ok(())
}

impl<T: Real> Plant<T, 6> for IbvsPlant<T> {
    type State = CameraState<T>;

    fn derivative(&self, _t: T, s: &CameraState<T>) -> CameraState<T> {
        let q = s.rotation();
        let v = Vector3::new(s.twist[0], s.twist[1], s.twist[2]);
        let w = Vector3::new(s.twist[3], s.twist[4], s.twist[5]);
        let q_dot = q.into_inner() * Quaternion::from_imag(w) * c::<T>(0.5);
        CameraState {
            position: q.transform_vector(&v),
            attitude: q_dot,
            twist: Vector6::zeros(),
        }
    }

    fn apply_command(&self, _t: T, s: &CameraState<T>, u: &Vector6<T>) -> CameraState<T> {
        CameraState {
            position: s.position,
            attitude: s.rotation().into_inner(),
            twist: *u,
        }
    }

    fn output(&self, t: T, s: &CameraState<T>) -> Result<Vector6<T>, OutputLost> {
        if !asmc_core::StateSpace::is_finite(s) || !is_finite(t) {
            return Err(OutputLost {
                reason: "camera pose is not finite",
            });
        }
        let (feat, z) = features_at(&self.params, t, s).map_err(|_| OutputLost {
            reason: "a target point is behind the camera (Z <= 0)",
        })?;
        self.depths.set(&z);
        if self.params.lose_outside_box
            && check_in_image(&feat, &self.params.image_lower, &self.params.image_upper).is_err()
        {
            return Err(OutputLost {
                reason: "a feature left the image box",
            });
        }
        Ok(feat - self.s_star)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use asmc_core::StateSpace;

    #[test]
    fn the_plant_moves_the_features_as_phi_says() {
        // x' = Phi(s, Z) u for a static target: one small Euler step of the pose against
        // the interaction matrix.
        let plant = IbvsPlant::<f64>::standard();
        let s0 = plant.initial_state();
        let x0 = plant.output(0.0, &s0).unwrap();
        let (s, z) = plant.features(0.0, &s0).unwrap();
        assert_eq!(plant.depth_feed().get(), z);
        let u = Vector6::new(0.1, -0.05, 0.2, 0.03, -0.02, 0.1);
        let st = plant.apply_command(0.0, &s0, &u);
        let h = 1e-6;
        let next = st.axpy(h, &plant.derivative(0.0, &st));
        let x1 = plant.output(h, &next).unwrap();
        let l = super::super::geometry::stacked_interaction(&s, &z).unwrap();
        let predicted = l * u;
        let numeric = (x1 - x0) / h;
        assert!(
            (predicted - numeric).norm() < 1e-5,
            "{predicted} vs {numeric}"
        );
    }

    #[test]
    fn a_moving_target_adds_its_drift() {
        let plant = IbvsPlant::new(
            IbvsParams::<f64>::standard().with_target_velocity(Vector3::new(0.05, 0.02, -0.03)),
        )
        .unwrap();
        let s0 = plant.initial_state();
        let x0 = plant.output(0.0, &s0).unwrap();
        let (s, z) = plant.features(0.0, &s0).unwrap();
        let h = 1e-6;
        let x1 = plant.output(h, &s0).unwrap(); // camera at rest
        let drift = plant.target_drift(&s0, &s, &z);
        assert!(((x1 - x0) / h - drift).norm() < 1e-5);
    }

    #[test]
    fn bad_set_ups_are_refused_by_name() {
        let mut p = IbvsParams::<f64>::standard();
        p.image_upper[1] = -0.5;
        assert_eq!(IbvsPlant::new(p).unwrap_err().name, "image_upper[1]");
        let mut p = IbvsParams::<f64>::standard();
        p.target_velocity[2] = f64::NAN;
        assert_eq!(IbvsPlant::new(p).unwrap_err().name, "target_velocity[2]");
        // Three collinear target points: a singular interaction matrix at every pose.
        let mut p = IbvsParams::<f64>::standard();
        p.target[2] = Vector3::new(0.0, -0.2, 0.0);
        assert_eq!(IbvsPlant::new(p).unwrap_err().name, "desired pose");
        // Behind the camera.
        let p = IbvsParams::<f64>::standard()
            .with_initial_offset(Vector3::new(0.0, 0.0, 1.5), Vector3::zeros());
        let e = IbvsPlant::new(p).unwrap_err();
        assert_eq!(e.name, "initial pose");
        assert!(e.value.contains("behind the camera"), "{e}");
    }

    #[test]
    fn the_attitude_is_renormalised_when_a_command_is_latched() {
        let plant = IbvsPlant::<f64>::standard();
        let mut s = plant.initial_state();
        s.attitude *= 1.1;
        let n = plant.apply_command(0.0, &s, &Vector6::zeros());
        assert!((n.attitude.norm() - 1.0).abs() < 1e-15);
        assert_eq!(plant.output(0.0, &s), plant.output(0.0, &n));
    }
}
