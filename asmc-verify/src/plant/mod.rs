//! Random plants of the form (1), built from parameters that satisfy the paper's assumptions by
//! construction.
//!
//! Every object here is a pure function of a serde-serializable parameter value: a plant is
//! rebuilt exactly from its parameters, so a counterexample is replayed from its JSON, and a
//! shrunk parameter value is still an admissible plant (the assumptions are properties of the
//! construction, not of the numbers).
//!
//! This module holds what ties the pieces together: [`PlantParams`] (everything that defines a
//! plant), the [`Assumptions`] a certificate reads off them and the controller's
//! [`KnownModel`]. (What the checker needs of any plant, the rate of its output, is
//! `asmc_core::Plant::output_rate`.) The pieces live in their own
//! files and are re-exported here: the constraint box ([`BoxParams`]), the perturbation and
//! input gain of Assumption 1 ([`PerturbationParams`], [`Sinusoid`], [`InputGainParams`]), the
//! regressor ([`RegressorParams`]) and the plant's vector field ([`RandomPlant`]).

use asmc_core::Model;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

mod constraint_box;
mod perturbation;
mod random_plant;
mod regressor;
mod sine;

pub use constraint_box::BoxParams;
pub use perturbation::{InputGainParams, PerturbationParams, Sinusoid};
pub use random_plant::RandomPlant;
pub use regressor::RegressorParams;

/// Everything that defines a random plant (1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlantParams<const N: usize> {
    /// The known shape `alpha0(x) = alpha0_gain ||x||` of Assumption 1.
    pub alpha0_gain: f64,
    /// The perturbation.
    pub perturbation: PerturbationParams<N>,
    /// The input gain.
    pub input_gain: InputGainParams,
    /// The regressor.
    pub regressor: RegressorParams<N>,
}

impl<const N: usize> PlantParams<N> {
    /// `alpha0(x)`.
    #[inline]
    pub fn alpha0(&self, x: &SVector<f64, N>) -> f64 {
        self.alpha0_gain * x.norm()
    }
    /// What a controller may know: `Phi`, `alpha0`, `beta_lo`.
    pub fn model(&self) -> KnownModel<N> {
        KnownModel {
            alpha0_gain: self.alpha0_gain,
            beta_lo: self.input_gain.beta_lo,
            regressor: self.regressor,
        }
    }
    /// The plant.
    pub fn plant(&self) -> RandomPlant<N> {
        RandomPlant { params: *self }
    }
    /// The constants of Assumption 1 and the input-gain bounds, as a certificate needs them.
    pub fn assumptions(&self) -> Assumptions {
        Assumptions {
            alpha_bar: self.perturbation.alpha_bar,
            beta_lo: self.input_gain.beta_lo,
            beta_hi: self.input_gain.beta_hi,
        }
    }
}

/// The constants of the paper's assumptions: `alpha_bar` (Assumption 1) and `beta_lo <= beta <= beta_hi`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Assumptions {
    /// Perturbation bound of Assumption 1.
    pub alpha_bar: f64,
    /// Known lower bound of the input gain.
    pub beta_lo: f64,
    /// Upper bound of the input gain.
    pub beta_hi: f64,
}

impl Assumptions {
    /// `q* = alpha* + beta_hi/beta_lo - 1` (reading 3 of `docs/readings.md`) with
    /// `alpha* = s alpha_bar`, `s` the map's
    /// [`PerturbationScale`](crate::certificate::PerturbationScale) (`||Lambda^{-1}||` for the
    /// logistic box, 1 for the identity).
    pub fn q_star(&self, perturbation_scale: f64) -> f64 {
        perturbation_scale * self.alpha_bar + self.beta_hi / self.beta_lo - 1.0
    }
}

/// The controller's knowledge of a [`RandomPlant`]: `Phi(x)`, `alpha0(x)`, `beta_lo`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KnownModel<const N: usize> {
    /// `alpha0(x) = alpha0_gain ||x||`.
    pub alpha0_gain: f64,
    /// `beta_lo`.
    pub beta_lo: f64,
    /// `Phi(x)`.
    pub regressor: RegressorParams<N>,
}

impl<const N: usize> Model<f64, N> for KnownModel<N> {
    #[inline]
    fn regressor(&self, x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.regressor.eval(x)
    }
    #[inline]
    fn alpha0(&self, x: &SVector<f64, N>) -> f64 {
        self.alpha0_gain * x.norm()
    }
    #[inline]
    fn beta_lo(&self) -> f64 {
        self.beta_lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    fn regressor(shift: f64) -> RegressorParams<2> {
        RegressorParams {
            scale: Vector2::new(1.3, 0.8),
            r: 0.4,
            coupling: Matrix2::new(1.1, 0.7, 0.3, 1.9),
            phase: Matrix2::new(0.2 + shift, 4.5, 4.1, 0.1),
        }
    }

    /// The memo returns exactly the computed value, for the caller's own parameters only.
    #[test]
    fn memoised_phi_is_exact_and_keyed_on_the_parameters() {
        let (a, b) = (regressor(0.0), regressor(1e-15));
        let x = Vector2::new(0.3, -0.2);
        let pa = a.eval(&x);
        assert_eq!(pa, a.eval_uncached(&x));
        // Same x, other parameters (a model that is not the truth): its own Phi, not a's.
        let pb = b.eval(&x);
        assert_eq!(pb, b.eval_uncached(&x));
        assert_ne!(pa, pb);
        assert_eq!(a.eval(&x), pa);
        // -0.0 and 0.0 are different keys.
        let z = a.eval(&Vector2::new(0.0, 0.0));
        assert_eq!(z, a.eval_uncached(&Vector2::new(0.0, 0.0)));
        assert_eq!(
            a.eval(&Vector2::new(-0.0, 0.0)).map(f64::to_bits),
            a.eval_uncached(&Vector2::new(-0.0, 0.0)).map(f64::to_bits)
        );
    }

    #[test]
    fn velocity_is_the_composition_of_its_terms() {
        let p = PlantParams {
            alpha0_gain: 1.5,
            perturbation: PerturbationParams {
                alpha_bar: 0.4,
                level_before: 0.5,
                level_after: 1.0,
                step_time: 1.0,
                terms: [Sinusoid {
                    amp: Vector2::new(0.3, -0.7),
                    freq: 1.3,
                    phase: Vector2::new(0.1, 2.0),
                    coupling: 0.9,
                }; 3],
            },
            input_gain: InputGainParams {
                beta_lo: 0.5,
                beta_hi: 1.2,
                freq: 0.7,
                phase: 0.3,
                coupling: 1.1,
            },
            regressor: regressor(0.0),
        };
        let mut q = p;
        q.input_gain.beta_hi = 1.3;
        let (x, u) = (Vector2::new(0.2, -0.1), Vector2::new(1.0, 2.0));
        let direct = |p: &PlantParams<2>, t: f64| {
            let h = p.alpha0(&x).max(1.0);
            p.perturbation.eval(&x, t, h)
                + p.regressor.eval_uncached(&x) * u * p.input_gain.eval(&x, t)
        };
        for t in [0.5, 0.5, 1.0] {
            assert_eq!(p.plant().velocity(t, &x, &u), direct(&p, t));
            assert_eq!(q.plant().velocity(t, &x, &u), direct(&q, t));
        }
        assert_ne!(direct(&p, 1.0), direct(&q, 1.0));
    }
}
