//! A model with a known part of the drift: [`WithKnownDrift`].

use crate::model::Model;
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// Any [`Model`] with a known drift `a_k(x, t)` added:
///
/// ```text
/// xdot = a_k(x, t) + alpha(x, t) + beta(x, t) Phi(x) u
/// ```
///
/// `Phi`, `alpha0` and `beta_lo` are the inner model's; [`Model::known_drift`] is `a_k`. The
/// composed [`Controller`](crate::Controller) cancels `a_k` in `x` coordinates, before the
/// regressor is inverted: `u = c Phi^{-1} (J v + partial_t x - a_k(x, t))`, so that with
/// `beta = beta_lo` the map's coordinates see `zeta_dot = v + J^{-1} alpha` as without a known
/// drift (the equivalent control of a design such as PLASMC). Assumption 1 then bounds only the
/// unknown rest `alpha`. A known drift that depends on signals outside `x` is given at each
/// evaluation instead, through [`ExternalDrift`](crate::ExternalDrift).
///
/// ```
/// use asmc_core::{FnModel, Model, WithKnownDrift};
/// use nalgebra::{Matrix2, Vector2};
/// let base = FnModel::new(|_x: &Vector2<f64>| Matrix2::identity(), |x: &Vector2<f64>| x.norm(), 0.5)?;
/// // A known linear drift a_k = -x + (0, t).
/// let m = WithKnownDrift::new(base, |x: &Vector2<f64>, t: f64| -x + Vector2::new(0.0, t));
/// assert_eq!(m.known_drift(&Vector2::new(1.0, 2.0), 3.0), Vector2::new(-1.0, 1.0));
/// assert_eq!(m.beta_lo(), 0.5);
/// # Ok::<(), asmc_core::ParamError>(())
/// ```
#[derive(Clone, Copy)]
pub struct WithKnownDrift<M, D> {
    model: M,
    drift: D,
}

impl<M, D> WithKnownDrift<M, D> {
    /// `model` with the known drift `drift(x, t)`. Nothing to validate: the drift is checked
    /// for finiteness at every evaluation (a non-finite one is
    /// [`ControlError::NonFinite`](crate::ControlError::NonFinite)).
    pub fn new(model: M, drift: D) -> Self {
        Self { model, drift }
    }
    /// The model without the known drift.
    pub fn inner(&self) -> &M {
        &self.model
    }
}

impl<M: core::fmt::Debug, D> core::fmt::Debug for WithKnownDrift<M, D> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("WithKnownDrift")
            .field("model", &self.model)
            .finish_non_exhaustive()
    }
}

impl<T: Real, const N: usize, M, D> Model<T, N> for WithKnownDrift<M, D>
where
    M: Model<T, N>,
    D: Fn(&SVector<T, N>, T) -> SVector<T, N>,
{
    #[inline]
    fn regressor(&self, x: &SVector<T, N>) -> SMatrix<T, N, N> {
        self.model.regressor(x)
    }
    #[inline]
    fn alpha0(&self, x: &SVector<T, N>) -> T {
        self.model.alpha0(x)
    }
    #[inline]
    fn beta_lo(&self) -> T {
        self.model.beta_lo()
    }
    #[inline]
    fn known_drift(&self, x: &SVector<T, N>, t: T) -> SVector<T, N> {
        (self.drift)(x, t)
    }
}
