//! Certification: the design is attacked by the falsifier ([`asmc_verify::falsify::minimize`],
//! Nelder-Mead with restarts over the unit cube) over a neighbourhood of the scenarios. Each
//! [`Dimension`] maps `[0, 1]` linearly onto its range; the [`Attack`] runs the case a point
//! names and returns its robustness margin (negative: a constraint was violated). A point with
//! a negative margin is a counterexample, and the design is not certified.

use crate::error::TuneError;
use asmc_verify::falsify::{minimize, SearchConfig};
use serde::{Deserialize, Serialize};

/// One parameter of the neighbourhood: `[lo, hi]` with the nominal value inside. Read from
/// JSON through [`Dimension::new`] (and [`Dimension::whole`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DimensionSpec")]
pub struct Dimension {
    /// Its name (in the report and the counterexample).
    pub name: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// The nominal value (the scenario's), where the search starts.
    pub nominal: f64,
    /// Whether the parameter takes whole values only (a noise seed): [`Dimension::at`] rounds.
    #[serde(default)]
    pub integer: bool,
}

impl Dimension {
    /// `lo <= nominal <= hi`, all finite.
    ///
    /// ```
    /// use asmc_tune::Dimension;
    /// let d = Dimension::new("delay", 0.0, 0.2, 0.05)?;
    /// assert_eq!((d.at(0.5), d.nominal_z()), (0.1, 0.25));
    /// assert!(Dimension::new("tau", 0.2, 0.1, 0.15).is_err());
    /// # Ok::<(), asmc_tune::TuneError>(())
    /// ```
    pub fn new(name: impl Into<String>, lo: f64, hi: f64, nominal: f64) -> Result<Self, TuneError> {
        let name = name.into();
        if !(lo.is_finite()
            && hi.is_finite()
            && nominal.is_finite()
            && lo <= nominal
            && nominal <= hi)
        {
            return Err(TuneError::invalid(
                format!("{name} range"),
                format!("[{lo}, {hi}]"),
                format!("finite, lo <= hi, holding the nominal value {nominal}"),
            ));
        }
        Ok(Self {
            name,
            lo,
            hi,
            nominal,
            integer: false,
        })
    }

    /// The same parameter taking whole values only (its ends and nominal value must be whole).
    ///
    /// ```
    /// use asmc_tune::Dimension;
    /// let seed = Dimension::new("seed", 1000.0, 1999.0, 1000.0)?.whole()?;
    /// assert_eq!(seed.at(0.5), 1500.0);
    /// assert!(Dimension::new("seed", 0.5, 2.0, 1.0)?.whole().is_err());
    /// # Ok::<(), asmc_tune::TuneError>(())
    /// ```
    pub fn whole(mut self) -> Result<Self, TuneError> {
        if [self.lo, self.hi, self.nominal]
            .iter()
            .any(|v| v.fract() != 0.0)
        {
            return Err(TuneError::invalid(
                format!("{} range", self.name),
                format!("[{}, {}]", self.lo, self.hi),
                "whole numbers",
            ));
        }
        self.integer = true;
        Ok(self)
    }

    /// The value at `z` in `[0, 1]` (clamped; rounded for a whole-valued parameter).
    pub fn at(&self, z: f64) -> f64 {
        let v = self.lo + z.clamp(0.0, 1.0) * (self.hi - self.lo);
        if self.integer {
            v.round().clamp(self.lo, self.hi)
        } else {
            v
        }
    }

    /// The point of `[0, 1]` of the nominal value (0.5 for a degenerate range).
    pub fn nominal_z(&self) -> f64 {
        if self.hi > self.lo {
            (self.nominal - self.lo) / (self.hi - self.lo)
        } else {
            0.5
        }
    }
}

/// [`Dimension`] as JSON writes it, before the checks.
#[derive(Deserialize)]
struct DimensionSpec {
    name: String,
    lo: f64,
    hi: f64,
    nominal: f64,
    #[serde(default)]
    integer: bool,
}

impl TryFrom<DimensionSpec> for Dimension {
    type Error = TuneError;
    fn try_from(s: DimensionSpec) -> Result<Self, TuneError> {
        let d = Dimension::new(s.name, s.lo, s.hi, s.nominal)?;
        if s.integer {
            d.whole()
        } else {
            Ok(d)
        }
    }
}

/// The neighbourhood: the parameters the falsifier varies. Read from JSON through
/// [`Neighbourhood::new`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NeighbourhoodSpec")]
pub struct Neighbourhood {
    /// The parameters, in the cube's order.
    pub dims: Vec<Dimension>,
}

impl Neighbourhood {
    /// At least one parameter.
    pub fn new(dims: Vec<Dimension>) -> Result<Self, TuneError> {
        if dims.is_empty() {
            return Err(TuneError::invalid(
                "neighbourhood",
                "[]",
                "at least one parameter",
            ));
        }
        Ok(Self { dims })
    }

    /// The named parameters at the cube point `z`.
    pub fn point(&self, z: &[f64]) -> Vec<(String, f64)> {
        self.dims
            .iter()
            .zip(z)
            .map(|(d, &v)| (d.name.clone(), d.at(v)))
            .collect()
    }

    /// The nominal point of the cube.
    pub fn nominal_z(&self) -> Vec<f64> {
        self.dims.iter().map(Dimension::nominal_z).collect()
    }
}

/// [`Neighbourhood`] as JSON writes it, before the checks.
#[derive(Deserialize)]
struct NeighbourhoodSpec {
    dims: Vec<Dimension>,
}

impl TryFrom<NeighbourhoodSpec> for Neighbourhood {
    type Error = TuneError;
    fn try_from(s: NeighbourhoodSpec) -> Result<Self, TuneError> {
        Neighbourhood::new(s.dims)
    }
}

/// What one attacked case gave: its robustness margin (`< 0`: violated) and, if violated,
/// what.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// The smallest normalised slack of the constraints (negative once one is violated).
    pub margin: f64,
    /// The violated constraint, in words.
    pub violated: Option<String>,
}

/// Runs the case a point of the neighbourhood names.
pub trait Attack {
    /// The verdict on the case with `params` (named as the [`Neighbourhood`] names them).
    fn verdict(&mut self, params: &[(String, f64)]) -> Verdict;
}

/// A case that broke the design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Counterexample {
    /// The case's parameters.
    pub params: Vec<(String, f64)>,
    /// Its margin: negative, or NaN when the case gave no number (written as JSON `null`,
    /// read back as NaN).
    #[serde(deserialize_with = "nan_if_null")]
    pub margin: f64,
    /// What was violated.
    pub violated: String,
    /// The 1-based index of the falsifier's evaluation that found it.
    pub evaluation: usize,
}

/// JSON has no NaN: serde_json writes it as `null`, read back here as NaN.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The certification's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "result", rename_all = "snake_case")]
pub enum Certification {
    /// No violation found within the budget.
    Certified {
        /// Cases run.
        evaluations: usize,
        /// The smallest margin met.
        worst_margin: f64,
        /// Where.
        worst_params: Vec<(String, f64)>,
    },
    /// A violation was found.
    NotCertified {
        /// Cases run (the search stops at the first violation).
        evaluations: usize,
        /// The case.
        counterexample: Counterexample,
    },
}

impl Certification {
    /// Whether no violation was found.
    pub fn is_certified(&self) -> bool {
        matches!(self, Certification::Certified { .. })
    }
}

/// Attacks with the falsifier: [`minimize`] over the neighbourhood's cube from the nominal
/// point, `budget` cases, restarts seeded by `seed`, stopping at the first negative margin.
/// A NaN margin is a counterexample too (the case could not be judged), reported as
/// "the margin is not a number (NaN)"; `+inf` is a case the design does not answer for.
///
/// ```
/// use asmc_tune::certify::{certify, Attack, Dimension, Neighbourhood, Verdict};
/// struct Wall;
/// impl Attack for Wall {
///     fn verdict(&mut self, p: &[(String, f64)]) -> Verdict {
///         let margin = 0.9 - p[0].1; // violated past 0.9
///         Verdict { margin, violated: (margin < 0.0).then(|| "past the wall".into()) }
///     }
/// }
/// let n = Neighbourhood::new(vec![Dimension::new("x", 0.0, 1.0, 0.5)?])?;
/// assert!(!certify(&n, &mut Wall, 50, 1)?.is_certified());
/// # Ok::<(), asmc_tune::TuneError>(())
/// ```
pub fn certify(
    neighbourhood: &Neighbourhood,
    attack: &mut impl Attack,
    budget: usize,
    seed: u64,
) -> Result<Certification, TuneError> {
    if budget == 0 {
        return Err(TuneError::invalid(
            "certification budget",
            0,
            "must be >= 1",
        ));
    }
    let mut evaluations = 0usize;
    let mut first: Option<Counterexample> = None;
    let mut worst: Option<(f64, Vec<(String, f64)>)> = None;
    let cfg = SearchConfig::new(budget, seed).until_below(0.0);
    minimize(
        &neighbourhood.nominal_z(),
        |z| {
            evaluations += 1;
            let params = neighbourhood.point(z);
            let v = attack.verdict(&params);
            let unjudged = v.margin.is_nan();
            if !unjudged && worst.as_ref().is_none_or(|(m, _)| v.margin < *m) {
                worst = Some((v.margin, params.clone()));
            }
            if first.is_none() && (unjudged || v.margin < 0.0) {
                let violated = match (unjudged, v.violated) {
                    (true, Some(what)) => format!("the margin is not a number (NaN); {what}"),
                    (true, None) => "the margin is not a number (NaN)".into(),
                    (false, Some(what)) => what,
                    (false, None) => "a constraint".into(),
                };
                first = Some(Counterexample {
                    params,
                    margin: v.margin,
                    violated,
                    evaluation: evaluations,
                });
            }
            // The falsifier reads NaN as safe; a NaN case is a counterexample and ends the search.
            if unjudged {
                f64::NEG_INFINITY
            } else {
                v.margin
            }
        },
        &cfg,
    );
    Ok(match first {
        Some(counterexample) => Certification::NotCertified {
            evaluations,
            counterexample,
        },
        None => {
            let (worst_margin, worst_params) = worst.unwrap_or((f64::INFINITY, Vec::new()));
            Certification::Certified {
                evaluations,
                worst_margin,
                worst_params,
            }
        }
    })
}
