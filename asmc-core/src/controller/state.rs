//! The composed controller's state: the surface's, the reference's and the gain's.

use crate::gain::GainLaw;
use crate::real::Real;
use crate::reference::Reference;
use crate::state::StateSpace;
use crate::surface::SlidingSurface;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The controller's state: the surface's integral, the reference's state and the gain's state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct ControllerState<SS, RS, GS> {
    /// The sliding surface's state.
    pub surface: SS,
    /// The reference's state.
    pub reference: RS,
    /// The gain law's state.
    pub gain: GS,
}

impl<T: Real, SS: StateSpace<T>, RS: StateSpace<T>, GS: StateSpace<T>> StateSpace<T>
    for ControllerState<SS, RS, GS>
{
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        Self {
            surface: self.surface.axpy(h, &d.surface),
            reference: self.reference.axpy(h, &d.reference),
            gain: self.gain.axpy(h, &d.gain),
        }
    }
    #[inline]
    fn axpy_assign(&mut self, h: T, d: &Self) {
        self.surface.axpy_assign(h, &d.surface);
        self.reference.axpy_assign(h, &d.reference);
        self.gain.axpy_assign(h, &d.gain);
    }
    #[inline]
    fn set_axpy(&mut self, base: &Self, h: T, d: &Self) {
        self.surface.set_axpy(&base.surface, h, &d.surface);
        self.reference.set_axpy(&base.reference, h, &d.reference);
        self.gain.set_axpy(&base.gain, h, &d.gain);
    }
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        self.surface
            .accumulate_error(&err.surface, &other.surface, atol, rtol, acc);
        self.reference
            .accumulate_error(&err.reference, &other.reference, atol, rtol, acc);
        self.gain
            .accumulate_error(&err.gain, &other.gain, atol, rtol, acc);
    }
    fn is_finite(&self) -> bool {
        self.surface.is_finite() && self.reference.is_finite() && self.gain.is_finite()
    }
}

/// The state of a composed controller with surface `S`, reference `R` and gain law `G`.
pub type StateOf<S, R, G, T, const N: usize> = ControllerState<
    <S as SlidingSurface<T, N>>::State,
    <R as Reference<T, N>>::State,
    <G as GainLaw<T, N>>::State,
>;
