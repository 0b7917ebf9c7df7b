//! Constraint maps: the invertible transformation between the constrained state `x` and the
//! unconstrained `zeta` (Sec. III.A). Implementations live in `asmc-constraints`.

use crate::error::ControlError;
use crate::real::Real;
use nalgebra::SVector;

/// A componentwise, possibly time-varying, diffeomorphism from an open box-like set of `x` onto
/// `R^N`: `x = Xi(zeta, t)`, eq. (4), and its inverse `zeta = Psi^{-1}(x, t)`, eq. (5).
///
/// Componentwise means `x_k` depends on `zeta_k` only, so the Jacobian is diagonal and returned
/// as a vector. Every map of the paper and its comparison designs has this form (the logistic
/// box, the identity, prescribed-performance funnels); it keeps the control step free of matrix
/// inversions beyond `Phi`.
pub trait ConstraintMap<T: Real, const N: usize> {
    /// `zeta = Psi^{-1}(x, t)`, eq. (5). A state on or outside the set is an error
    /// ([`ControlError::OutsideConstraint`]), never a clamp.
    fn to_unconstrained(&self, x: &SVector<T, N>, t: T) -> Result<SVector<T, N>, ControlError>;

    /// `x = Xi(zeta, t)`, eq. (4).
    fn to_constrained(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N>;

    /// Diagonal of `dx/dzeta` at fixed `t`; for the logistic box, `Lambda Psi_zeta` of (6).
    fn jacobian(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N>;

    /// Diagonal of the coefficient `g(zeta)` that multiplies the normalised perturbation in
    /// the `zeta` dynamics (6): for the logistic box `g = Psi_zeta^{-1}` (the `Lambda^{-1}` goes
    /// into `alpha~`), for the identity `g = I`. It enters the gain through `||f||`.
    fn uncertainty_gain(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N>;

    /// Both diagonals at once, `(jacobian, uncertainty_gain)`, for a map where they share work
    /// (the logistic box: one `exp` per component for both). The default calls
    /// [`ConstraintMap::jacobian`] and [`ConstraintMap::uncertainty_gain`].
    #[inline]
    fn jacobian_and_gain(&self, zeta: &SVector<T, N>, t: T) -> (SVector<T, N>, SVector<T, N>) {
        (self.jacobian(zeta, t), self.uncertainty_gain(zeta, t))
    }

    /// `partial x / partial t` at fixed `zeta`: zero for a static map.
    fn time_derivative(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        let _ = (zeta, t);
        SVector::zeros()
    }

    /// `zeta0(t)`, the image of `x = 0` (after (5)); `chi = zeta - zeta0`.
    fn origin(&self, t: T) -> SVector<T, N>;

    /// Whether `x` lies strictly inside the set at time `t`.
    fn contains(&self, x: &SVector<T, N>, t: T) -> bool {
        self.to_unconstrained(x, t).is_ok()
    }

    /// The open box `(lower, upper)` the map keeps `x` in at time `t`, if it is a box (the
    /// identity keeps nothing: `None`, the default). For reports and figures.
    fn bounds(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        let _ = t;
        None
    }
}

impl<T: Real, const N: usize, M: ConstraintMap<T, N> + ?Sized> ConstraintMap<T, N> for &M {
    fn to_unconstrained(&self, x: &SVector<T, N>, t: T) -> Result<SVector<T, N>, ControlError> {
        (**self).to_unconstrained(x, t)
    }
    fn to_constrained(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        (**self).to_constrained(zeta, t)
    }
    fn jacobian(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        (**self).jacobian(zeta, t)
    }
    fn uncertainty_gain(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        (**self).uncertainty_gain(zeta, t)
    }
    fn jacobian_and_gain(&self, zeta: &SVector<T, N>, t: T) -> (SVector<T, N>, SVector<T, N>) {
        (**self).jacobian_and_gain(zeta, t)
    }
    fn time_derivative(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        (**self).time_derivative(zeta, t)
    }
    fn origin(&self, t: T) -> SVector<T, N> {
        (**self).origin(t)
    }
    fn contains(&self, x: &SVector<T, N>, t: T) -> bool {
        (**self).contains(x, t)
    }
    fn bounds(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        (**self).bounds(t)
    }
}
