//! A box checked after every integrator step: [`BoxMonitor`].

use super::stop::Stop;
use crate::error::ParamError;
use crate::plant::Plant;
use crate::real::{to_f64, Real};
use crate::state::StateSpace;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// An open box `lower < x < upper` checked after every integrator step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct BoxMonitor<T: Real, const N: usize> {
    /// Lower bounds.
    pub lower: SVector<T, N>,
    /// Upper bounds.
    pub upper: SVector<T, N>,
}

impl<T: Real, const N: usize> BoxMonitor<T, N> {
    /// A monitor for the open box `(lower, upper)`; requires `lower < upper` componentwise.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// let m = asmc_core::sim::BoxMonitor::new(Vector2::new(-1.0, -1.0), Vector2::new(1.0, 2.0)).unwrap();
    /// assert!(m.violation(0.0, &Vector2::new(0.0, 0.0)).is_none());
    /// assert!(m.violation(0.0, &Vector2::new(0.0, 2.0)).is_some());
    /// ```
    pub fn new(lower: SVector<T, N>, upper: SVector<T, N>) -> Result<Self, ParamError> {
        for i in 0..N {
            if !(lower[i] < upper[i]) {
                return Err(ParamError::new(
                    format!("upper[{i}]"),
                    to_f64(upper[i]),
                    format!("> lower[{i}] = {}", to_f64(lower[i])),
                ));
            }
        }
        Ok(Self { lower, upper })
    }
    /// The first violated component, as a stop reason.
    pub fn violation(&self, t: T, x: &SVector<T, N>) -> Option<Stop> {
        (0..N)
            .find(|&i| !(x[i] > self.lower[i] && x[i] < self.upper[i]))
            .map(|i| Stop::ConstraintViolated {
                t: to_f64(t),
                component: i,
                value: to_f64(x[i]),
                lower: to_f64(self.lower[i]),
                upper: to_f64(self.upper[i]),
            })
    }
}

pub(crate) fn output_checked<T: Real, const N: usize, P: Plant<T, N>>(
    plant: &P,
    monitor: &Option<BoxMonitor<T, N>>,
    t: T,
    ps: &P::State,
) -> Result<SVector<T, N>, Stop> {
    if !ps.is_finite() {
        return Err(Stop::NonFinite {
            t: to_f64(t),
            what: "plant state",
        });
    }
    let x = plant.output(t, ps).map_err(|e| Stop::OutputLost {
        t: to_f64(t),
        reason: e.reason,
    })?;
    if let Some(m) = monitor {
        if let Some(stop) = m.violation(t, &x) {
            return Err(stop);
        }
    }
    Ok(x)
}
