//! The crate's typed errors: every one names the parameter, its value and the rule.

/// A refused setting or a failed step of the tuning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TuneError {
    /// A setting outside its rule.
    #[error("invalid {name} = {value}: {rule}")]
    Invalid {
        /// The setting's name (an option or a field).
        name: String,
        /// Its value, as given.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// The optimiser could not run (argmin's error, in words).
    #[error("the optimiser failed: {0}")]
    Optimiser(String),
    /// The thread pool could not be built.
    #[error("invalid jobs = {jobs}: a thread count the system allows ({message})")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// The system's reason.
        message: String,
    },
}

impl TuneError {
    /// A setting `name` with value `value` that breaks `rule`.
    ///
    /// ```
    /// use asmc_tune::TuneError;
    /// let e = TuneError::invalid("effort_weight", -1.0, "must be >= 0");
    /// assert_eq!(e.to_string(), "invalid effort_weight = -1: must be >= 0");
    /// ```
    pub fn invalid(name: impl Into<String>, value: impl ToString, rule: impl Into<String>) -> Self {
        TuneError::Invalid {
            name: name.into(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }
}

/// `x` if it is finite and `> 0`, else an error naming `name`.
pub(crate) fn positive(name: &str, x: f64) -> Result<f64, TuneError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(TuneError::invalid(name, x, "must be finite and > 0"))
    }
}

/// `x` if it is finite and `>= 0`, else an error naming `name`.
pub(crate) fn non_negative(name: &str, x: f64) -> Result<f64, TuneError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(TuneError::invalid(name, x, "must be finite and >= 0"))
    }
}
