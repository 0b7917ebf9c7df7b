//! The controller's model of the formation: (30) in the error coordinates `x = pi - pi_d`.

use super::kinematics;
use super::params::CameraParams;
use asmc_core::{Model, ParamError, Real};
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// What the controller knows (Sec. V.A): the regressor `Phi` of (30) and
/// `alpha0(pi) = |v| sqrt(1 + u^2 + v^2)`, both evaluated at `pi = x + pi_d`, and `beta_lo`.
///
/// `det Phi = v^2 / z_i`, so `Phi` is invertible for `v != 0`; note that the paper's box
/// admits `v <= 0` (`v > 0.17 - 0.47`), where the feature is behind the camera and the plant's
/// output is lost first.
///
/// Serialised as its [`FormationModelSpec`]: deserialising goes through
/// [`FormationModel::new`]'s checks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "FormationModelSpec<T>", into = "FormationModelSpec<T>")]
#[serde(bound(
    serialize = "T: Real + Serialize",
    deserialize = "T: Real + Deserialize<'de>"
))]
pub struct FormationModel<T: Real> {
    z_i: T,
    pi_d: Vector2<T>,
    beta_lo: T,
}

/// The serialised form of a [`FormationModel`]: its constructor's arguments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "T: Real + Serialize",
    deserialize = "T: Real + Deserialize<'de>"
))]
pub struct FormationModelSpec<T: Real> {
    /// Feature height `z_i > 0`.
    pub z_i: T,
    /// Desired image point `pi_d`.
    pub pi_d: Vector2<T>,
    /// `beta_lo > 0`.
    pub beta_lo: T,
}

impl<T: Real> TryFrom<FormationModelSpec<T>> for FormationModel<T> {
    type Error = ParamError;
    fn try_from(s: FormationModelSpec<T>) -> Result<Self, ParamError> {
        FormationModel::new(s.z_i, s.pi_d, s.beta_lo)
    }
}

impl<T: Real> From<FormationModel<T>> for FormationModelSpec<T> {
    fn from(m: FormationModel<T>) -> Self {
        Self {
            z_i: m.z_i,
            pi_d: m.pi_d,
            beta_lo: m.beta_lo,
        }
    }
}

impl<T: Real> FormationModel<T> {
    /// A model for feature height `z_i > 0`, desired image point `pi_d` and `beta_lo > 0`.
    ///
    /// ```
    /// use asmc_core::Model;
    /// use asmc_plants::FormationModel;
    /// use nalgebra::Vector2;
    /// let m = FormationModel::new(0.25, Vector2::new(-0.016, 0.17), 0.5).unwrap();
    /// let phi = m.regressor(&Vector2::zeros()); // at pi = pi_d
    /// assert!((phi.determinant() - 0.17f64.powi(2) / 0.25).abs() < 1e-12);
    /// assert!(FormationModel::new(0.25, Vector2::new(-0.016, 0.17), 0.0).is_err());
    /// ```
    pub fn new(z_i: T, pi_d: Vector2<T>, beta_lo: T) -> Result<Self, ParamError> {
        let z_i = asmc_core::validate::positive("z_i", z_i)?;
        let pi_d = Vector2::new(
            asmc_core::validate::finite("pi_d[0]", pi_d[0])?,
            asmc_core::validate::finite("pi_d[1]", pi_d[1])?,
        );
        let beta_lo = asmc_core::validate::positive("beta_lo", beta_lo)?;
        Ok(Self { z_i, pi_d, beta_lo })
    }

    /// The model for a camera's `z_i` and `pi_d`.
    pub fn from_camera(cam: &CameraParams<T>, beta_lo: T) -> Result<Self, ParamError> {
        Self::new(cam.z_i, cam.pi_d, beta_lo)
    }

    /// The paper's model: `z_i = 0.25`, `pi_d = [-0.016, 0.17]`, `beta_lo = 0.5`.
    pub fn paper() -> Self {
        Self::from_camera(&CameraParams::paper(), asmc_core::real::c(0.5))
            .expect("the paper's values are valid")
    }

    /// The same model with another `beta_lo > 0`.
    pub fn with_beta_lo(self, beta_lo: T) -> Result<Self, ParamError> {
        Self::new(self.z_i, self.pi_d, beta_lo)
    }

    /// `z_i`.
    pub fn z_i(&self) -> T {
        self.z_i
    }

    /// `pi_d`.
    pub fn pi_d(&self) -> Vector2<T> {
        self.pi_d
    }

    /// `pi = x + pi_d`.
    pub fn image_point(&self, x: &Vector2<T>) -> Vector2<T> {
        x + self.pi_d
    }
}

impl<T: Real> Model<T, 2> for FormationModel<T> {
    fn regressor(&self, x: &Vector2<T>) -> Matrix2<T> {
        kinematics::regressor(self.z_i, &self.image_point(x))
    }

    fn alpha0(&self, x: &Vector2<T>) -> T {
        kinematics::alpha0(&self.image_point(x))
    }

    fn beta_lo(&self) -> T {
        self.beta_lo
    }
}
