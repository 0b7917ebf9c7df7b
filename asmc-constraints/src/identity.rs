use asmc_core::{ConstraintMap, ControlError, Real};
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The identity map `zeta = x`: no constraint. With it the leakage law is law (19).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct IdentityMap;

impl<T: Real, const N: usize> ConstraintMap<T, N> for IdentityMap {
    #[inline]
    fn to_unconstrained(&self, x: &SVector<T, N>, _t: T) -> Result<SVector<T, N>, ControlError> {
        Ok(*x)
    }
    #[inline]
    fn to_constrained(&self, zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        *zeta
    }
    #[inline]
    fn jacobian(&self, _zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        SVector::repeat(T::one())
    }
    #[inline]
    fn uncertainty_gain(&self, _zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        SVector::repeat(T::one())
    }
    #[inline]
    fn origin(&self, _t: T) -> SVector<T, N> {
        SVector::zeros()
    }
    /// The identity does not move (`time_derivative` is the default zero).
    #[inline]
    fn is_static(&self) -> bool {
        true
    }
}
