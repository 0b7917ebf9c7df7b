//! The seeds the tuning sees and the held-out seeds the validation reports on.

use crate::error::TuneError;
use serde::{Deserialize, Serialize};

/// Tuning seeds and validation seeds: both non-empty, without repeats, and disjoint, so that
/// the validation figures come from runs the optimiser never saw.
/// Read from JSON through [`SeedSplit::new`]: overlapping or repeated seeds are refused.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "SeedSplitSpec")]
pub struct SeedSplit {
    tuning: Vec<u64>,
    validation: Vec<u64>,
}

impl SeedSplit {
    /// The split, checked.
    ///
    /// ```
    /// use asmc_tune::SeedSplit;
    /// assert!(SeedSplit::new(vec![1, 2, 3], vec![101, 102]).is_ok());
    /// let e = SeedSplit::new(vec![1, 2], vec![2, 3]).unwrap_err();
    /// assert!(e.to_string().contains("validation seeds"));
    /// ```
    pub fn new(tuning: Vec<u64>, validation: Vec<u64>) -> Result<Self, TuneError> {
        for (name, seeds) in [("tuning seeds", &tuning), ("validation seeds", &validation)] {
            if seeds.is_empty() {
                return Err(TuneError::invalid(name, "[]", "at least one seed"));
            }
            for (i, s) in seeds.iter().enumerate() {
                if seeds[..i].contains(s) {
                    return Err(TuneError::invalid(name, s, "each seed once"));
                }
            }
        }
        if let Some(s) = validation.iter().find(|s| tuning.contains(s)) {
            return Err(TuneError::invalid(
                "validation seeds",
                s,
                "disjoint from the tuning seeds (held out)",
            ));
        }
        Ok(Self { tuning, validation })
    }

    /// The seeds the optimiser sees.
    ///
    /// ```
    /// use asmc_tune::SeedSplit;
    /// let overlapping = r#"{"tuning": [1, 2], "validation": [2, 3]}"#;
    /// assert!(serde_json::from_str::<SeedSplit>(overlapping).is_err());
    /// ```
    pub fn tuning(&self) -> &[u64] {
        &self.tuning
    }

    /// The held-out seeds.
    pub fn validation(&self) -> &[u64] {
        &self.validation
    }
}

/// [`SeedSplit`] as JSON writes it, before the checks.
#[derive(Deserialize)]
struct SeedSplitSpec {
    tuning: Vec<u64>,
    validation: Vec<u64>,
}

impl TryFrom<SeedSplitSpec> for SeedSplit {
    type Error = TuneError;
    fn try_from(s: SeedSplitSpec) -> Result<Self, TuneError> {
        Self::new(s.tuning, s.validation)
    }
}
