//! The random plant's vector field `xdot = alpha(x,t) + beta(x,t) Phi(x) u` (1) as an
//! `asmc_core::Plant` with a latched command, and its exact output rate (`Plant::output_rate`).

use super::PlantParams;
use asmc_core::{OutputLost, OutputRateError, Plant};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// The random plant `xdot = alpha(x,t) + beta(x,t) Phi(x) u` (1) with a memoryless input.
/// Its state is `(x, u)`: the latched command is part of the state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RandomPlant<const N: usize> {
    /// The parameters.
    pub params: PlantParams<N>,
}

impl<const N: usize> RandomPlant<N> {
    /// `xdot` at `(t, x)` under command `u`: the closed-loop vector field a certificate's
    /// derivative is evaluated on.
    #[inline]
    pub fn velocity(&self, t: f64, x: &SVector<f64, N>, u: &SVector<f64, N>) -> SVector<f64, N> {
        let (alpha, beta) = self.forcing(t, x);
        alpha + self.params.regressor.eval(x) * u * beta
    }
    /// `(alpha(x, t), beta(x, t))`, computed at every call: unlike `Phi` (which the
    /// controller's model and the plant evaluate at the same `x` in every stage), these are
    /// evaluated once per integrator stage, and a memo of their 31-float key cost more than its
    /// hits saved (with dense output it never hits; without, once per record instant).
    #[inline]
    fn forcing(&self, t: f64, x: &SVector<f64, N>) -> (SVector<f64, N>, f64) {
        let p = &self.params;
        let h = p.alpha0(x).max(1.0);
        (p.perturbation.eval(x, t, h), p.input_gain.eval(x, t))
    }
    /// The initial plant state at `x0` (zero command).
    pub fn state(&self, x0: SVector<f64, N>) -> (SVector<f64, N>, SVector<f64, N>) {
        (x0, SVector::zeros())
    }
}

impl<const N: usize> Plant<f64, N> for RandomPlant<N> {
    type State = (SVector<f64, N>, SVector<f64, N>);
    #[inline]
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        (self.velocity(t, &s.0, &s.1), SVector::zeros())
    }
    #[inline]
    fn apply_command(&self, _t: f64, s: &Self::State, u: &SVector<f64, N>) -> Self::State {
        (s.0, *u)
    }
    #[inline]
    fn output(&self, _t: f64, s: &Self::State) -> Result<SVector<f64, N>, OutputLost> {
        Ok(s.0)
    }
    #[inline]
    fn output_rate(&self, t: f64, s: &Self::State) -> Result<SVector<f64, N>, OutputRateError> {
        Ok(self.velocity(t, &s.0, &s.1))
    }
}
