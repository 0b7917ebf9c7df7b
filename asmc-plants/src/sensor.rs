//! Measurement noise.

use asmc_core::real::{c, to_f64};
use asmc_core::{ParamError, Real, Sensor};
use nalgebra::SVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Additive zero-mean Gaussian noise with a standard deviation per coordinate, from a seeded
/// ChaCha8 generator: the same seed gives the same sequence, bit for bit, on every platform.
///
/// Samples are drawn in `f64` and converted to `T`, so `f32` and `f64` runs see the same noise.
#[derive(Debug, Clone)]
pub struct GaussianSensor<T: Real, const N: usize = 2> {
    std: SVector<T, N>,
    rng: ChaCha8Rng,
}

impl<T: Real, const N: usize> GaussianSensor<T, N> {
    /// Noise with standard deviation `std[k] >= 0` on coordinate `k`, seeded with `seed`.
    ///
    /// ```
    /// use asmc_core::Sensor;
    /// use asmc_plants::GaussianSensor;
    /// use nalgebra::Vector2;
    /// let mut a = GaussianSensor::new(Vector2::new(1e-3, 1e-3), 7).unwrap();
    /// let mut b = GaussianSensor::new(Vector2::new(1e-3, 1e-3), 7).unwrap();
    /// let x = Vector2::new(0.1f64, 0.2);
    /// assert_eq!(a.measure(0.0, &x), b.measure(0.0, &x));
    /// assert!(GaussianSensor::new(Vector2::new(-1.0f64, 0.0), 7).is_err());
    /// ```
    pub fn new(std: SVector<T, N>, seed: u64) -> Result<Self, ParamError> {
        for k in 0..N {
            asmc_core::validate::non_negative(&format!("noise std[{k}]"), std[k])?;
        }
        Ok(Self {
            std,
            rng: ChaCha8Rng::seed_from_u64(seed),
        })
    }

    /// The same standard deviation `std >= 0` on every coordinate.
    pub fn isotropic(std: T, seed: u64) -> Result<Self, ParamError> {
        Self::new(SVector::repeat(std), seed)
    }

    /// The standard deviations.
    pub fn std(&self) -> SVector<T, N> {
        self.std
    }
}

impl<T: Real> GaussianSensor<T, 2> {
    /// Half a pixel of the experiment's camera on each normalised image coordinate:
    /// `std = 0.5 / 610.5` ([`crate::NOISE_STD`]).
    pub fn paper(seed: u64) -> Self {
        Self::isotropic(c(crate::formation::NOISE_STD), seed).expect("a positive std is valid")
    }
}

impl<T: Real, const N: usize> Sensor<T, N> for GaussianSensor<T, N> {
    fn measure(&mut self, _t: T, x: &SVector<T, N>) -> SVector<T, N> {
        let mut y = *x;
        for k in 0..N {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            y[k] += c::<T>(n * to_f64(self.std[k]));
        }
        y
    }
}
