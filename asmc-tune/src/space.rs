//! The gains tuned and their bounds, in the log-parameterisation the optimiser works in:
//! `theta_i = ln(g_i / g_i^paper)`, so `theta = 0` is the paper's design, every `theta` gives
//! positive gains, and a step in `theta` is a relative change of the gain.

use crate::error::{positive, TuneError};
use serde::{Deserialize, Serialize};

/// One positive gain: its name, the paper's value and the bounds `0 < lo <= paper <= hi`.
/// Read from JSON through [`GainBound::new`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GainBoundSpec")]
pub struct GainBound {
    /// The gain's name, as the gains file names it.
    pub name: String,
    /// The paper's value (the start of the search, `theta = 0`).
    pub paper: f64,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl GainBound {
    /// A gain with bounds `0 < lo <= paper <= hi` (all finite).
    ///
    /// ```
    /// use asmc_tune::GainBound;
    /// assert!(GainBound::new("rho", 500.0, 50.0, 5000.0).is_ok());
    /// assert!(GainBound::new("rho", 500.0, 600.0, 5000.0).is_err());
    /// ```
    pub fn new(name: impl Into<String>, paper: f64, lo: f64, hi: f64) -> Result<Self, TuneError> {
        let name = name.into();
        positive(&format!("{name} (paper value)"), paper)?;
        positive(&format!("{name} (lower bound)"), lo)?;
        positive(&format!("{name} (upper bound)"), hi)?;
        if !(lo <= paper && paper <= hi) {
            return Err(TuneError::invalid(
                format!("{name} bounds"),
                format!("[{lo}, {hi}]"),
                format!("must hold the paper's value {paper}"),
            ));
        }
        Ok(Self {
            name,
            paper,
            lo,
            hi,
        })
    }

    /// The gain within a factor `factor > 1` of the paper's value: `[paper / factor, paper
    /// factor]`.
    ///
    /// ```
    /// use asmc_tune::GainBound;
    /// let g = GainBound::around("eta", 0.025, 10.0).unwrap();
    /// assert!((g.lo - 0.0025).abs() < 1e-15 && (g.hi - 0.25).abs() < 1e-15);
    /// assert!(GainBound::around("eta", 0.025, 1.0).is_err());
    /// ```
    pub fn around(name: impl Into<String>, paper: f64, factor: f64) -> Result<Self, TuneError> {
        if !(factor.is_finite() && factor > 1.0) {
            return Err(TuneError::invalid(
                "gain range factor",
                factor,
                "must be finite and > 1",
            ));
        }
        Self::new(name, paper, paper / factor, paper * factor)
    }

    /// `ln(lo / paper) <= 0`, the lower bound of `theta`.
    pub fn theta_lo(&self) -> f64 {
        (self.lo / self.paper).ln()
    }

    /// `ln(hi / paper) >= 0`, the upper bound of `theta`.
    pub fn theta_hi(&self) -> f64 {
        (self.hi / self.paper).ln()
    }
}

/// [`GainBound`] as JSON writes it, before the checks.
#[derive(Deserialize)]
struct GainBoundSpec {
    name: String,
    paper: f64,
    lo: f64,
    hi: f64,
}

impl TryFrom<GainBoundSpec> for GainBound {
    type Error = TuneError;
    fn try_from(s: GainBoundSpec) -> Result<Self, TuneError> {
        Self::new(s.name, s.paper, s.lo, s.hi)
    }
}

/// The gains tuned, in order. Read from JSON through [`GainSpace::new`] (each bound through
/// [`GainBound::new`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GainSpaceSpec")]
pub struct GainSpace {
    bounds: Vec<GainBound>,
}

impl GainSpace {
    /// At least one gain, names distinct.
    ///
    /// ```
    /// use asmc_tune::{GainBound, GainSpace};
    /// let space = GainSpace::new(vec![GainBound::around("rho", 500.0, 10.0)?])?;
    /// assert_eq!(space.gains(&[0.0]), vec![500.0]);
    /// # Ok::<(), asmc_tune::TuneError>(())
    /// ```
    pub fn new(bounds: Vec<GainBound>) -> Result<Self, TuneError> {
        if bounds.is_empty() {
            return Err(TuneError::invalid(
                "gains",
                "[]",
                "at least one gain to tune",
            ));
        }
        for (i, b) in bounds.iter().enumerate() {
            if bounds[..i].iter().any(|a| a.name == b.name) {
                return Err(TuneError::invalid("gains", &b.name, "each gain once"));
            }
        }
        Ok(Self { bounds })
    }

    /// The number of gains.
    ///
    /// ```
    /// use asmc_tune::GainSpace;
    /// let twice = r#"{"bounds": [{"name": "rho", "paper": 1.0, "lo": 0.5, "hi": 2.0},
    ///                            {"name": "rho", "paper": 1.0, "lo": 0.5, "hi": 2.0}]}"#;
    /// assert!(serde_json::from_str::<GainSpace>(twice).is_err());
    /// ```
    pub fn dim(&self) -> usize {
        self.bounds.len()
    }

    /// The gains and their bounds.
    pub fn bounds(&self) -> &[GainBound] {
        &self.bounds
    }

    /// The paper's values.
    pub fn paper(&self) -> Vec<f64> {
        self.bounds.iter().map(|b| b.paper).collect()
    }

    /// The gains at `theta`: `paper_i exp(theta_i)`.
    pub fn gains(&self, theta: &[f64]) -> Vec<f64> {
        self.bounds
            .iter()
            .zip(theta)
            .map(|(b, t)| b.paper * t.exp())
            .collect()
    }

    /// The gains with their names.
    pub fn named(&self, gains: &[f64]) -> Vec<(String, f64)> {
        self.bounds
            .iter()
            .zip(gains)
            .map(|(b, g)| (b.name.clone(), *g))
            .collect()
    }

    /// How far `theta` lies outside the bounds (the sum of the excesses in `ln` units; 0 inside,
    /// `+inf` for a non-finite `theta`).
    pub fn excess(&self, theta: &[f64]) -> f64 {
        self.bounds
            .iter()
            .zip(theta)
            .map(|(b, &t)| {
                if !t.is_finite() {
                    f64::INFINITY
                } else {
                    (b.theta_lo() - t).max(0.0) + (t - b.theta_hi()).max(0.0)
                }
            })
            .sum()
    }

    /// Whether every gain at `theta` is within its bounds.
    pub fn contains(&self, theta: &[f64]) -> bool {
        theta.len() == self.dim() && self.excess(theta) == 0.0
    }

    /// The initial simplex: the paper's design `theta = 0`, and for each gain `i` the point
    /// with `theta_i = step` (or `-step` where `+step` would leave the bounds, or the bound
    /// itself where both would), the others at the paper's. Deterministic.
    ///
    /// ```
    /// use asmc_tune::{GainBound, GainSpace};
    /// let space = GainSpace::new(vec![
    ///     GainBound::around("a", 1.0, 4.0)?,
    ///     GainBound::new("b", 2.0, 1.0, 2.0)?,
    /// ])?;
    /// let s = space.initial_simplex(0.5)?;
    /// assert_eq!(s, vec![vec![0.0, 0.0], vec![0.5, 0.0], vec![0.0, -0.5]]);
    /// # Ok::<(), asmc_tune::TuneError>(())
    /// ```
    pub fn initial_simplex(&self, step: f64) -> Result<Vec<Vec<f64>>, TuneError> {
        positive("simplex step", step)?;
        let mut simplex = vec![vec![0.0; self.dim()]];
        for (i, b) in self.bounds.iter().enumerate() {
            let t = if step <= b.theta_hi() {
                step
            } else if -step >= b.theta_lo() {
                -step
            } else if b.theta_hi() >= -b.theta_lo() {
                b.theta_hi()
            } else {
                b.theta_lo()
            };
            if t == 0.0 {
                return Err(TuneError::invalid(
                    format!("{} bounds", b.name),
                    format!("[{}, {}]", b.lo, b.hi),
                    "an interval of positive width (a fixed gain is not tuned)",
                ));
            }
            let mut v = vec![0.0; self.dim()];
            v[i] = t;
            simplex.push(v);
        }
        Ok(simplex)
    }
}

/// [`GainSpace`] as JSON writes it, before the checks.
#[derive(Deserialize)]
struct GainSpaceSpec {
    bounds: Vec<GainBound>,
}

impl TryFrom<GainSpaceSpec> for GainSpace {
    type Error = TuneError;
    fn try_from(s: GainSpaceSpec) -> Result<Self, TuneError> {
        Self::new(s.bounds)
    }
}
