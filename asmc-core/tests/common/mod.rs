//! A small perturbed first-order plant for the core's tests: `xdot = a(t) + beta(t) u`.
#![allow(dead_code)]

use asmc_core::{OutputLost, Plant};
use nalgebra::Vector2;

/// `xdot = alpha(t) + beta(t) Phi u` with `Phi = I`, latched command in the state.
#[derive(Debug, Clone, Copy)]
pub struct TestPlant {
    pub amp: f64,
    pub beta_min: f64,
}

impl Plant<f64, 2> for TestPlant {
    type State = (Vector2<f64>, Vector2<f64>);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        let alpha = Vector2::new(self.amp * (0.7 * t).sin(), -self.amp * (0.3 * t).cos());
        let beta = self.beta_min + 0.5 * (1.0 + (0.9 * t).sin());
        (alpha + s.1 * beta, Vector2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &Vector2<f64>) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<Vector2<f64>, OutputLost> {
        Ok(s.0)
    }
}
