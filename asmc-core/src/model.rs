//! What the controller knows about the plant: eq. (1) and Assumption 1.

use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// The controller's model of `xdot = alpha(x,t) + beta(x,t) Phi(x) u`, eq. (1):
/// the known regressor `Phi(x)`, the known shape `alpha0(x)` of the perturbation bound
/// `||alpha|| <= max(alpha0(x), 1) alpha_bar` (Assumption 1), and the known lower bound
/// `beta_lo` of the input gain. The truth (`alpha`, `beta`) belongs to a plant, not here.
pub trait Model<T: Real, const N: usize> {
    /// The regressor `Phi(x)` of (1); must be invertible where the controller runs.
    fn regressor(&self, x: &SVector<T, N>) -> SMatrix<T, N, N>;
    /// The known perturbation shape `alpha0(x) >= 0` of Assumption 1.
    fn alpha0(&self, x: &SVector<T, N>) -> T;
    /// The known lower bound `beta_lo > 0` of the input gain.
    fn beta_lo(&self) -> T;
    /// The known part `a_k(x, t)` of the drift, in `x` coordinates: the plant is then
    /// `xdot = a_k(x,t) + alpha(x,t) + beta(x,t) Phi(x) u` with `alpha` the unknown rest that
    /// Assumption 1 bounds. The composed [`Controller`](crate::Controller) cancels it where it
    /// enters (`u = c Phi^{-1} (J v + partial_t x - a_k)`); the funnel PI laws of \[1\] and
    /// \[31\] ([`FunnelPi`](crate::FunnelPi)) do not (they are printed without one). Default: zero
    /// (no known drift, the paper's model (1)); [`WithKnownDrift`](crate::WithKnownDrift) adds
    /// one to any model.
    #[inline]
    fn known_drift(&self, x: &SVector<T, N>, t: T) -> SVector<T, N> {
        let _ = (x, t);
        SVector::zeros()
    }
}

impl<T: Real, const N: usize, M: Model<T, N> + ?Sized> Model<T, N> for &M {
    fn regressor(&self, x: &SVector<T, N>) -> SMatrix<T, N, N> {
        (**self).regressor(x)
    }
    fn alpha0(&self, x: &SVector<T, N>) -> T {
        (**self).alpha0(x)
    }
    fn beta_lo(&self) -> T {
        (**self).beta_lo()
    }
    fn known_drift(&self, x: &SVector<T, N>, t: T) -> SVector<T, N> {
        (**self).known_drift(x, t)
    }
}

/// A model built from closures: `Phi(x)`, `alpha0(x)` and `beta_lo`.
///
/// ```
/// use asmc_core::{FnModel, Model};
/// use nalgebra::{Matrix2, Vector2};
/// let m = FnModel::new(|_x: &Vector2<f64>| Matrix2::identity(), |x: &Vector2<f64>| x.norm(), 0.5).unwrap();
/// assert_eq!(m.beta_lo(), 0.5);
/// ```
#[derive(Clone, Copy)]
pub struct FnModel<T, P, A> {
    phi: P,
    alpha0: A,
    beta_lo: T,
}

impl<T: Real, P, A> FnModel<T, P, A> {
    /// A model from `Phi`, `alpha0` and `beta_lo > 0`.
    pub fn new(phi: P, alpha0: A, beta_lo: T) -> Result<Self, crate::ParamError> {
        let beta_lo = crate::validate::positive("beta_lo", beta_lo)?;
        Ok(Self {
            phi,
            alpha0,
            beta_lo,
        })
    }
}

impl<T, P, A> core::fmt::Debug for FnModel<T, P, A> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("FnModel").finish_non_exhaustive()
    }
}

impl<T: Real, const N: usize, P, A> Model<T, N> for FnModel<T, P, A>
where
    P: Fn(&SVector<T, N>) -> SMatrix<T, N, N>,
    A: Fn(&SVector<T, N>) -> T,
{
    fn regressor(&self, x: &SVector<T, N>) -> SMatrix<T, N, N> {
        (self.phi)(x)
    }
    fn alpha0(&self, x: &SVector<T, N>) -> T {
        (self.alpha0)(x)
    }
    fn beta_lo(&self) -> T {
        self.beta_lo
    }
}

/// Inverts the regressor `Phi` at time `t`, refusing a singular or ill-conditioned one: the
/// reciprocal condition estimate `1/(||Phi||_F ||Phi^{-1}||_F)` must be at least `rcond_min`.
/// Allocation-free; the one place every law inverts `Phi`.
///
/// Always inlined (the refusal is out of line): called once per control step, and out of line
/// `Phi` and its inverse went through memory.
#[inline(always)]
pub fn invert_regressor<T: Real, const N: usize>(
    t: T,
    phi: &SMatrix<T, N, N>,
    rcond_min: T,
) -> Result<SMatrix<T, N, N>, crate::ControlError> {
    let (inv, rcond) = if N == 2 {
        match inverse_2x2(phi) {
            Some(at) => at,
            None => return Err(singular_regressor(t, phi, T::zero(), rcond_min)),
        }
    } else {
        let Some(inv) = phi.try_inverse() else {
            return Err(singular_regressor(t, phi, T::zero(), rcond_min));
        };
        let rcond = T::one() / (phi.norm() * inv.norm());
        (inv, rcond)
    };
    // `!(>=)` also rejects a NaN condition estimate.
    if !(rcond >= rcond_min) {
        return Err(singular_regressor(t, phi, rcond, rcond_min));
    }
    Ok(inv)
}

/// The refusal of [`invert_regressor`], with the determinant for the message.
#[cold]
#[inline(never)]
fn singular_regressor<T: Real, const N: usize>(
    t: T,
    phi: &SMatrix<T, N, N>,
    rcond: T,
    rcond_min: T,
) -> crate::ControlError {
    use crate::real::to_f64;
    crate::ControlError::SingularRegressor {
        t: to_f64(t),
        det: to_f64(crate::real::determinant(phi)),
        rcond: to_f64(rcond),
        rcond_min: to_f64(rcond_min),
    }
}

/// The closed-form inverse of a 2 x 2 `Phi = [[a, b], [c, d]]`, `adj(Phi) / det` with
/// `adj = [[d, -b], [-c, a]]`, and the reciprocal condition estimate of [`invert_regressor`]
/// without square roots: `||adj||_F = ||Phi||_F`, so `1/(||Phi||_F ||Phi^{-1}||_F) =
/// |det| / ||Phi||_F^2`. `None` for `det = 0` (as `try_inverse`). Only called with `N = 2`.
#[inline(always)]
fn inverse_2x2<T: Real, const N: usize>(phi: &SMatrix<T, N, N>) -> Option<(SMatrix<T, N, N>, T)> {
    let (a, b, c, d) = (phi[(0, 0)], phi[(0, 1)], phi[(1, 0)], phi[(1, 1)]);
    let det = a * d - b * c;
    if det == T::zero() {
        return None;
    }
    let mut inv = SMatrix::<T, N, N>::zeros();
    inv[(0, 0)] = d / det;
    inv[(0, 1)] = -b / det;
    inv[(1, 0)] = -c / det;
    inv[(1, 1)] = a / det;
    let rcond = det.abs() / (a * a + b * b + c * c + d * d);
    Some((inv, rcond))
}

/// `Ok` if `t` and every component of `v` are finite, else [`crate::ControlError::NonFinite`]
/// naming `what`.
#[inline]
pub fn check_finite<T: Real, const N: usize>(
    t: T,
    v: &SVector<T, N>,
    what: &'static str,
) -> Result<(), crate::ControlError> {
    if crate::real::is_finite(t) && v.iter().all(|c| crate::real::is_finite(*c)) {
        Ok(())
    } else {
        Err(crate::ControlError::NonFinite {
            t: crate::real::to_f64(t),
            what,
        })
    }
}

/// `alpha0` if it is finite, else [`crate::ControlError::NonFinite`] (`max(NaN, 1)` would read
/// a NaN `alpha0(x)` as `h = 1`).
#[inline]
pub(crate) fn finite_alpha0<T: Real>(t: T, alpha0: T) -> Result<T, crate::ControlError> {
    if crate::real::is_finite(alpha0) {
        Ok(alpha0)
    } else {
        Err(crate::ControlError::NonFinite {
            t: crate::real::to_f64(t),
            what: "model alpha0(x)",
        })
    }
}
