//! Typed errors: invalid parameters at construction, and runtime conditions in the control step.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A parameter rejected at construction: its name, its value and what is allowed.
///
/// With the `std` feature the three parts are public `String` fields (and the error is
/// serialisable with `serde`). Without it there is no allocator: they are held in fixed buffers
/// of [`ParamError::NAME_CAPACITY`], [`ParamError::VALUE_CAPACITY`] and
/// [`ParamError::RULE_CAPACITY`] bytes (a longer text is cut at a character boundary) and read
/// through [`name`](ParamError::name), [`value`](ParamError::value) and
/// [`allowed`](ParamError::allowed), which exist in both builds; code meant for both reads those.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[cfg_attr(
    all(feature = "std", feature = "serde"),
    derive(serde::Serialize, serde::Deserialize)
)]
#[error("invalid parameter `{name}` = {value}: must be {allowed}")]
pub struct ParamError {
    /// The parameter's name as the paper writes it (`mu`, `eps`, `delta1[0]`, ...).
    #[cfg(feature = "std")]
    pub name: String,
    /// The rejected value, formatted.
    #[cfg(feature = "std")]
    pub value: String,
    /// The admissible range or rule, in words.
    #[cfg(feature = "std")]
    pub allowed: String,
    #[cfg(not(feature = "std"))]
    name: InlineText<{ ParamError::NAME_CAPACITY }>,
    #[cfg(not(feature = "std"))]
    value: InlineText<{ ParamError::VALUE_CAPACITY }>,
    #[cfg(not(feature = "std"))]
    allowed: InlineText<{ ParamError::RULE_CAPACITY }>,
}

impl ParamError {
    /// Bytes kept of the name without `std`.
    pub const NAME_CAPACITY: usize = 48;
    /// Bytes kept of the formatted value without `std`.
    pub const VALUE_CAPACITY: usize = 64;
    /// Bytes kept of the rule without `std`.
    pub const RULE_CAPACITY: usize = 112;

    /// Builds an error for parameter `name` with value `value` and rule `allowed`, each taken
    /// as it displays (`format_args!` builds a composed one without allocating), with any
    /// number that its magnitude makes longer than 20 characters written in scientific
    /// notation (`1e308`, `5e-324`).
    ///
    /// ```
    /// let e = asmc_core::ParamError::new("mu", 1.5, "in (0, 1]");
    /// assert_eq!(e.to_string(), "invalid parameter `mu` = 1.5: must be in (0, 1]");
    /// assert_eq!((e.name(), e.value(), e.allowed()), ("mu", "1.5", "in (0, 1]"));
    /// // A long number is written short, in the value and in the rule:
    /// let e = asmc_core::ParamError::new("mu", 1e308, format_args!("<= {}", f64::MAX));
    /// assert_eq!(e.to_string(), "invalid parameter `mu` = 1e308: must be <= 1.7976931348623157e308");
    /// ```
    pub fn new(
        name: impl core::fmt::Display,
        value: impl core::fmt::Display,
        allowed: impl core::fmt::Display,
    ) -> Self {
        #[cfg(feature = "std")]
        let e = Self {
            name: name.to_string(),
            value: short_numbers(&value.to_string()),
            allowed: short_numbers(&allowed.to_string()),
        };
        #[cfg(not(feature = "std"))]
        let e = Self {
            name: InlineText::from_display(name),
            value: InlineText::from_display(ShortNumbers(
                InlineText::<{ SHORTEN_CAPACITY }>::from_display(value).as_str(),
            )),
            allowed: InlineText::from_display(ShortNumbers(
                InlineText::<{ SHORTEN_CAPACITY }>::from_display(allowed).as_str(),
            )),
        };
        e
    }

    /// The parameter's name (`mu`, `delta1[0]`, ...).
    pub fn name(&self) -> &str {
        self.name.as_str()
    }

    /// The rejected value, formatted.
    pub fn value(&self) -> &str {
        self.value.as_str()
    }

    /// The admissible range or rule, in words.
    pub fn allowed(&self) -> &str {
        self.allowed.as_str()
    }
}

/// A number in an error's text longer than this many characters is written in scientific
/// notation if its magnitude made it long (`1e308`, not the 309 digits `f64`'s `Display`
/// prints).
const LONG_NUMBER: usize = 20;

/// Bytes a value's or a rule's text may take before its long numbers are shortened, without
/// `std` (the longest `f64` `Display`, `-4.9e-324` written out, is 327 bytes).
#[cfg(not(feature = "std"))]
const SHORTEN_CAPACITY: usize = 400;

/// `text` with every number longer than [`LONG_NUMBER`] characters in scientific notation.
#[cfg(feature = "std")]
fn short_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(64));
    // Writing to a String never fails.
    let _ = core::fmt::Write::write_fmt(&mut out, format_args!("{}", ShortNumbers(text)));
    out
}

/// Displays a text with its long numbers (runs of digits, `.`, `-`, `+`, `e` that parse as
/// an `f64`, are longer than [`LONG_NUMBER`] characters and at least `1e16` or below `1e-5`
/// in magnitude, so that their length is zeros) in scientific notation; `-0.050000000000000044`
/// is kept as it is.
struct ShortNumbers<'a>(&'a str);

impl core::fmt::Display for ShortNumbers<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let numeric = |c: char| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E');
        let mut rest = self.0;
        while let Some(start) = rest.find(numeric) {
            f.write_str(&rest[..start])?;
            let run = &rest[start..];
            let len = run.find(|c: char| !numeric(c)).unwrap_or(run.len());
            let token = &run[..len];
            match token.parse::<f64>() {
                // Long because of its magnitude (many zeros), not its digits: `1e308`, `5e-324`.
                Ok(x) if token.len() > LONG_NUMBER && (x.abs() >= 1e16 || x.abs() < 1e-5) => {
                    write!(f, "{x:e}")?
                }
                _ => f.write_str(token)?,
            }
            rest = &run[len..];
        }
        f.write_str(rest)
    }
}

#[cfg(not(feature = "std"))]
pub(crate) use inline::InlineText;

/// Text in a fixed buffer, for the no-std (no allocator) build.
#[cfg(not(feature = "std"))]
mod inline {
    use core::fmt;

    /// At most `CAP` bytes of UTF-8, written through [`fmt::Write`]; what does not fit is cut
    /// at a character boundary.
    #[derive(Clone, Copy, PartialEq, Eq)]
    pub(crate) struct InlineText<const CAP: usize> {
        bytes: [u8; CAP],
        len: usize,
    }

    impl<const CAP: usize> InlineText<CAP> {
        /// `x` as it displays, cut to `CAP` bytes.
        pub(crate) fn from_display(x: impl fmt::Display) -> Self {
            let mut t = Self {
                bytes: [0; CAP],
                len: 0,
            };
            // The writer never fails (it cuts instead), so neither does the formatting.
            let _ = fmt::write(&mut t, format_args!("{x}"));
            t
        }

        /// The text.
        pub(crate) fn as_str(&self) -> &str {
            // Only whole characters are ever copied in (see `write_str`).
            core::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
        }
    }

    impl<const CAP: usize> fmt::Write for InlineText<CAP> {
        fn write_str(&mut self, s: &str) -> fmt::Result {
            let room = CAP - self.len;
            let mut take = s.len().min(room);
            while !s.is_char_boundary(take) {
                take -= 1;
            }
            self.bytes[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
            self.len += take;
            Ok(())
        }
    }

    impl<const CAP: usize> fmt::Display for InlineText<CAP> {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str(self.as_str())
        }
    }

    impl<const CAP: usize> fmt::Debug for InlineText<CAP> {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            fmt::Debug::fmt(self.as_str(), f)
        }
    }
}

/// A condition met while computing a control action. Carries the time and, where it applies,
/// the offending component and value. Allocation-free, so it can be returned from the control
/// step of a real-time loop.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[non_exhaustive]
pub enum ControlError {
    /// The state is on or outside the constraint set: the map (5) is undefined there.
    #[error("t = {t}: state component {component} = {value} is outside the constraint ({lower}, {upper})")]
    OutsideConstraint {
        /// Time of the evaluation.
        t: f64,
        /// Index of the offending component.
        component: usize,
        /// Its value.
        value: f64,
        /// Lower bound of the open interval.
        lower: f64,
        /// Upper bound of the open interval.
        upper: f64,
    },
    /// The regressor `Phi(x)` is singular or too ill-conditioned to invert.
    #[error("t = {t}: regressor Phi is singular (det = {det}, reciprocal condition {rcond} < {rcond_min})")]
    SingularRegressor {
        /// Time of the evaluation.
        t: f64,
        /// `det Phi`.
        det: f64,
        /// Estimated reciprocal condition number `1/(||Phi||_F ||Phi^-1||_F)` (0 if not invertible).
        rcond: f64,
        /// The smallest accepted reciprocal condition number.
        rcond_min: f64,
    },
    /// A measurement or an internal signal is NaN or infinite.
    #[error("t = {t}: {what} is not finite")]
    NonFinite {
        /// Time of the evaluation.
        t: f64,
        /// Which signal.
        what: &'static str,
    },
    /// A barrier gain was evaluated at or beyond its barrier (`||e|| >= eps_t` in (21), or
    /// `|s_a| >= eps_a` in \[12\]), where the printed gain changes sign.
    #[error("t = {t}: barrier exceeded on channel {channel}: |e| = {norm_e} >= {limit}")]
    BarrierExceeded {
        /// Time of the evaluation.
        t: f64,
        /// The channel (`0` for a norm barrier).
        channel: usize,
        /// The norm (or the channel's absolute value) that reached the barrier.
        norm_e: f64,
        /// The barrier's width.
        limit: f64,
    },
    /// A gain law's own condition (a user's law converts its
    /// [`GainLaw::Error`](crate::GainLaw::Error) into this): which law, which condition, the
    /// value that broke it and the limit. Allocation-free: the texts are `'static`.
    #[error("t = {t}: gain law `{law}`: {condition} ({value} against the limit {limit})")]
    GainLaw {
        /// Time of the evaluation.
        t: f64,
        /// The law's name.
        law: &'static str,
        /// The condition met, in words.
        condition: &'static str,
        /// The offending value.
        value: f64,
        /// The limit it was held against.
        limit: f64,
    },
    /// A discrete controller's step refused before it is taken: `dt` not finite or not `> 0`,
    /// or longer than the controller's [`check_step`](crate::FeedbackController::check_step)
    /// allows (a forward-Euler step that long could turn an adaptive gain negative).
    #[error("t = {t}: step dt = {dt} refused: dt must be {rule}")]
    StepRefused {
        /// Time of the step.
        t: f64,
        /// The refused step length.
        dt: f64,
        /// What is allowed.
        rule: &'static str,
    },
    /// A controller state, or the gain formed from it, outside its admissible set (an adaptive
    /// gain below zero), where the law's proofs and sign conventions no longer hold.
    #[error("t = {t}: {what} = {value} is inadmissible: must be {rule}")]
    InadmissibleState {
        /// Time of the evaluation.
        t: f64,
        /// Which state or signal.
        what: &'static str,
        /// Its value (the first offending component).
        value: f64,
        /// What is allowed.
        rule: &'static str,
    },
}

impl ControlError {
    /// The time at which the condition was met.
    pub fn time(&self) -> f64 {
        match *self {
            ControlError::OutsideConstraint { t, .. }
            | ControlError::SingularRegressor { t, .. }
            | ControlError::NonFinite { t, .. }
            | ControlError::BarrierExceeded { t, .. }
            | ControlError::GainLaw { t, .. }
            | ControlError::StepRefused { t, .. }
            | ControlError::InadmissibleState { t, .. } => t,
        }
    }
}
