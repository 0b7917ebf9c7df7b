//! The controller's model of the visual-servoing plant: `Phi` as the stacked interaction
//! matrix, with known depth or the desired-depth approximation.

use super::geometry::{reciprocal_condition, stacked_interaction};
use super::plant::{DepthFeed, IbvsPlant};
use asmc_core::{Model, Real};
use nalgebra::{Matrix6, Vector3, Vector6};

/// How the depths `Z_i` enter the model's `Phi(s) = [L_1(s, Z_1); ...]`.
#[derive(Debug, Clone)]
pub enum DepthSource<T: Real> {
    /// Known depth: the true depths at the current sample, read from the plant's
    /// [`DepthFeed`]. The model is exact (`Phi` is the plant's), so the plant is (1) with
    /// `beta = 1` and the only unknown is the target's drift `alpha`.
    Measured(DepthFeed<T>),
    /// The desired-depth approximation `Z_i = Z*_i` (no depth sensor). The plant is then
    /// `x' = alpha + Phi_true u = alpha + G Phi u` with `G = L(s, Z) L(s, Z*)^{-1}`: a full
    /// input matrix, not the scalar `beta(x, t) >= beta_lo` of (1). Theorems 1 and 2 do not
    /// cover it (their proofs use `sigma^T J^{-1} beta J v = beta sigma^T v`); they would for
    /// `G = beta I` (all depths scaled alike, pure translation along the axis), and
    /// [`input_gain_margin`] measures how far a run was from that.
    Desired(Vector3<T>),
}

/// The model of an [`IbvsPlant`]: `Phi(x) = [L_i(s, Z_i)]` at `s = x + s*`, `alpha0 = 0`
/// (Assumption 1 with `h = max(alpha0, 1) = 1`: the target's drift is bounded by a constant,
/// `alpha_bar`, unknown to the controller), `beta_lo = 1` (the twist is executed exactly).
///
/// Where `Phi` cannot be formed (a depth `<= 0`) the regressor is the zero matrix, which the
/// controller refuses with `ControlError::SingularRegressor`; an ill-conditioned `Phi`
/// (collinear image points, the singular cylinder of three points) is refused by the same
/// conditioning check (`ControllerParams::rcond_min`).
#[derive(Debug, Clone)]
pub struct IbvsModel<T: Real> {
    s_star: Vector6<T>,
    depth: DepthSource<T>,
}

impl<T: Real> IbvsModel<T> {
    /// The known-depth model of `plant`: reads the depths its output publishes.
    ///
    /// ```
    /// use asmc_core::{Model, Plant};
    /// use asmc_plants::ibvs::{IbvsModel, IbvsPlant};
    /// let plant = IbvsPlant::<f64>::standard();
    /// let model = IbvsModel::known_depth(&plant);
    /// let x = plant.output(0.0, &plant.initial_state()).unwrap();
    /// assert!(model.regressor(&x).determinant().abs() > 0.0);
    /// ```
    pub fn known_depth(plant: &IbvsPlant<T>) -> Self {
        Self {
            s_star: plant.desired_features(),
            depth: DepthSource::Measured(plant.depth_feed()),
        }
    }

    /// The desired-depth model of `plant`: `Z_i = Z*_i` throughout.
    pub fn desired_depth(plant: &IbvsPlant<T>) -> Self {
        Self {
            s_star: plant.desired_features(),
            depth: DepthSource::Desired(plant.desired_depths()),
        }
    }

    /// The depth source.
    pub fn depth_source(&self) -> &DepthSource<T> {
        &self.depth
    }

    /// The depths the model uses now.
    pub fn depths(&self) -> Vector3<T> {
        match &self.depth {
            DepthSource::Measured(feed) => feed.get(),
            DepthSource::Desired(z) => *z,
        }
    }
}

impl<T: Real> Model<T, 6> for IbvsModel<T> {
    fn regressor(&self, x: &Vector6<T>) -> Matrix6<T> {
        stacked_interaction(&(x + self.s_star), &self.depths()).unwrap_or_else(|_| Matrix6::zeros())
    }

    fn alpha0(&self, _x: &Vector6<T>) -> T {
        T::zero()
    }

    fn beta_lo(&self) -> T {
        T::one()
    }
}

/// The smallest eigenvalue of the symmetric part of `G = L(s, Z) L(s, Z_model)^{-1}`, the
/// input matrix between what the controller commands through its model and what the features
/// do: 1 for a known-depth model, `beta` for `G = beta I`, and `<= 0` when some commanded
/// feature velocity is not even weakly followed. `None` if either matrix cannot be formed or
/// the model's is singular.
///
/// ```
/// use asmc_plants::ibvs::input_gain_margin;
/// use nalgebra::{Vector3, Vector6};
/// let s = Vector6::new(-0.15, -0.1, 0.15, -0.1, 0.0, 0.15);
/// let z = Vector3::new(1.0f64, 1.0, 1.0);
/// assert!((input_gain_margin(&s, &z, &z).unwrap() - 1.0).abs() < 1e-12);
/// // Z = Z* with every true depth doubled: G = L(Z) L(Z*)^-1 is not a multiple of I.
/// assert!(input_gain_margin(&s, &(z * 2.0), &z).unwrap() < 1.0);
/// ```
pub fn input_gain_margin<T: Real>(
    s: &Vector6<T>,
    z_true: &Vector3<T>,
    z_model: &Vector3<T>,
) -> Option<T> {
    let l_true = stacked_interaction(s, z_true).ok()?;
    let l_model = stacked_interaction(s, z_model).ok()?;
    if !super::geometry::exceeds(reciprocal_condition(&l_model), T::zero()) {
        return None;
    }
    let g = l_true * l_model.try_inverse()?;
    let sym = (g + g.transpose()) * asmc_core::real::c::<T>(0.5);
    let eig = sym.symmetric_eigenvalues();
    eig.iter().copied().reduce(|a, b| a.min(b))
}
