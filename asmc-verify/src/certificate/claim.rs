//! Claims: their specification ([`ClaimSpec`], with the [`Coverage`] a claim expects) and what
//! a trajectory showed of each ([`ClaimOutcome`], [`ClaimReport`]); the sink that accumulates
//! them along a trajectory is in `sink.rs` ([`ClaimSink`](super::ClaimSink)).
//!
//! A claim's outcome is three-valued: it held at every one of `evaluations` points, it was
//! violated at some, or it was never evaluated. A claim that was never evaluated is not
//! established: [`ClaimReport::holds`] is `true` only when the claim was not violated *and*
//! was evaluated at least as often as its [`Coverage`] demands, so a conditional claim whose
//! condition never arises cannot pass silently unless its spec says it may.

use serde::{Deserialize, Serialize};

/// How often a claim must be evaluated along a trajectory for a pass to count.
///
/// An unconditional claim ([`Coverage::Unconditional`], the default) applies at every point
/// the certificate checks, so a trajectory on which it was never evaluated has not shown it:
/// it must be evaluated at least once. The requirement is "at least once" rather than "at
/// every checked point" because the sink does not own the sampling: the checker adds points of
/// its own (the exit point, for `invariance` only; the stop, for `horizon` only), and a
/// certificate may skip a point by design where the claim is an identity (an envelope at
/// `t = t0`); a count of "every point" would have to be defined per claim, and is asserted by
/// the tests where it is meant (e.g. `T2.barrier` at every record of a completed run).
///
/// A conditional claim ([`Coverage::Conditional`], [`ClaimSpec::conditional`]) applies only
/// under a condition (outside the boundary layer, after `Tc`, above a threshold) and declares
/// how many evaluations a trajectory must give it: `min_evaluations = 0` allows a trajectory on
/// which the condition never arises (the claim is then [`ClaimOutcome::NotEvaluated`] and does
/// not fail the strict verdict).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Coverage {
    /// Applies everywhere the certificate checks it: at least one evaluation is required.
    #[default]
    Unconditional,
    /// Applies only under a condition; at least `min_evaluations` evaluations are required.
    Conditional {
        /// The fewest evaluations for which a trajectory establishes the claim (0: it may
        /// never apply).
        min_evaluations: usize,
    },
}

impl Coverage {
    /// The fewest evaluations a trajectory must give the claim: 1 for an unconditional claim,
    /// `min_evaluations` for a conditional one.
    ///
    /// ```
    /// use asmc_verify::certificate::Coverage;
    /// assert_eq!(Coverage::Unconditional.min_evaluations(), 1);
    /// assert_eq!(Coverage::Conditional { min_evaluations: 0 }.min_evaluations(), 0);
    /// ```
    pub const fn min_evaluations(self) -> usize {
        match self {
            Coverage::Unconditional => 1,
            Coverage::Conditional { min_evaluations } => min_evaluations,
        }
    }
    /// Whether the claim is conditional.
    pub const fn is_conditional(self) -> bool {
        matches!(self, Coverage::Conditional { .. })
    }
}

/// What one trajectory showed of a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ClaimOutcome {
    /// Evaluated at `evaluations >= 1` points and held at every one.
    Held {
        /// Points at which it was evaluated.
        evaluations: usize,
    },
    /// Failed at `violations >= 1` of the `evaluations` points at which it was evaluated.
    Violated {
        /// Points at which it failed.
        violations: usize,
        /// Points at which it was evaluated.
        evaluations: usize,
    },
    /// Never evaluated: the trajectory says nothing about the claim.
    NotEvaluated,
}

impl ClaimOutcome {
    /// The outcome of `evaluations` evaluations of which `violations` failed
    /// (`violations <= evaluations`; a larger `violations` is taken as `evaluations`).
    ///
    /// ```
    /// use asmc_verify::certificate::ClaimOutcome;
    /// assert_eq!(ClaimOutcome::from_counts(0, 0), ClaimOutcome::NotEvaluated);
    /// assert_eq!(ClaimOutcome::from_counts(3, 0), ClaimOutcome::Held { evaluations: 3 });
    /// assert_eq!(
    ///     ClaimOutcome::from_counts(3, 1),
    ///     ClaimOutcome::Violated { violations: 1, evaluations: 3 }
    /// );
    /// ```
    pub const fn from_counts(evaluations: usize, violations: usize) -> Self {
        if evaluations == 0 {
            ClaimOutcome::NotEvaluated
        } else if violations == 0 {
            ClaimOutcome::Held { evaluations }
        } else {
            ClaimOutcome::Violated {
                violations: if violations < evaluations {
                    violations
                } else {
                    evaluations
                },
                evaluations,
            }
        }
    }
    /// Points at which the claim was evaluated (0 when not evaluated).
    pub const fn evaluations(&self) -> usize {
        match *self {
            ClaimOutcome::Held { evaluations } | ClaimOutcome::Violated { evaluations, .. } => {
                evaluations
            }
            ClaimOutcome::NotEvaluated => 0,
        }
    }
    /// Points at which the claim failed (0 unless violated).
    pub const fn violations(&self) -> usize {
        match *self {
            ClaimOutcome::Violated { violations, .. } => violations,
            _ => 0,
        }
    }
    /// Whether it was violated at some point.
    pub const fn is_violated(&self) -> bool {
        matches!(self, ClaimOutcome::Violated { .. })
    }
    /// Whether it was never evaluated.
    pub const fn is_not_evaluated(&self) -> bool {
        matches!(self, ClaimOutcome::NotEvaluated)
    }
    /// Whether this outcome establishes a claim of coverage `c`: not violated, and evaluated at
    /// least `c.min_evaluations()` times.
    pub const fn establishes(&self, c: Coverage) -> bool {
        !self.is_violated() && self.evaluations() >= c.min_evaluations()
    }
}

/// A named claim.
///
/// Build one with [`ClaimSpec::new`] and the flags [`ClaimSpec::bound`], [`ClaimSpec::strict`],
/// [`ClaimSpec::a_posteriori`], [`ClaimSpec::pointwise`] and [`ClaimSpec::conditional`] (all
/// `const`, so a certificate's claims can be a `const` array).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClaimSpec {
    /// Short identifier.
    pub name: &'static str,
    /// The inequality in words.
    pub statement: &'static str,
    /// Whether it is a bound `0 <= lhs <= rhs` whose tightness `lhs/rhs` is meaningful.
    pub is_bound: bool,
    /// Whether the inequality is strict, `lhs < rhs`, checked with zero tolerance (a point
    /// with `lhs = rhs`, or `lhs` above `rhs` by any amount, fails). Otherwise `lhs <= rhs`
    /// within the sink's tolerances.
    pub is_strict: bool,
    /// Whether the claim's right-hand side is built from the same trajectory it is checked on
    /// (a trajectory-dependent, a posteriori bound) rather than stated before the run from the
    /// case's parameters. Such a claim is weaker than a theorem's a priori bound: it is
    /// reported as such ([`ClaimReport::a_posteriori`]).
    pub is_a_posteriori: bool,
    /// Whether the claim is an inequality on the vector field at the evaluated state (such as
    /// `Vdot <= -omega1 V + c` at `(x, Kbar)`), not on the trajectory's history: a violation
    /// is a counterexample at that state however accurately the trajectory reached it, so it
    /// fails the verdict even on an inconclusive trajectory ([`crate::check::Verdict`]).
    #[serde(default)]
    pub is_pointwise: bool,
    /// How often a trajectory must evaluate the claim for a pass to count.
    #[serde(default)]
    pub coverage: Coverage,
}

impl ClaimSpec {
    /// A non-strict, a priori, unconditional claim `lhs <= rhs` that is not a bound.
    ///
    /// ```
    /// use asmc_verify::certificate::{ClaimSpec, Coverage};
    /// const C: ClaimSpec = ClaimSpec::new("c", "lhs <= rhs").bound();
    /// assert!(C.is_bound && !C.is_strict && C.coverage == Coverage::Unconditional);
    /// ```
    pub const fn new(name: &'static str, statement: &'static str) -> Self {
        Self {
            name,
            statement,
            is_bound: false,
            is_strict: false,
            is_a_posteriori: false,
            is_pointwise: false,
            coverage: Coverage::Unconditional,
        }
    }
    /// Marks it pointwise: an inequality at the evaluated state, whose violation does not
    /// depend on the trajectory's accuracy ([`ClaimSpec::is_pointwise`]).
    pub const fn pointwise(mut self) -> Self {
        self.is_pointwise = true;
        self
    }
    /// Marks it a bound (tightness reported).
    pub const fn bound(mut self) -> Self {
        self.is_bound = true;
        self
    }
    /// Marks it strict: `lhs < rhs`, zero tolerance.
    pub const fn strict(mut self) -> Self {
        self.is_strict = true;
        self
    }
    /// Marks it trajectory-dependent (a posteriori).
    pub const fn a_posteriori(mut self) -> Self {
        self.is_a_posteriori = true;
        self
    }
    /// Marks it conditional: it applies only under a condition, and a trajectory establishes
    /// it with at least `min_evaluations` evaluations (0: the condition may never arise).
    ///
    /// ```
    /// use asmc_verify::certificate::{ClaimSpec, Coverage};
    /// const C: ClaimSpec = ClaimSpec::new("c", "lhs <= rhs where ...").conditional(0);
    /// assert_eq!(C.coverage, Coverage::Conditional { min_evaluations: 0 });
    /// ```
    pub const fn conditional(mut self, min_evaluations: usize) -> Self {
        self.coverage = Coverage::Conditional { min_evaluations };
        self
    }
}

/// What one trajectory showed of a claim, and where it was worst.
///
/// The verdict is [`ClaimReport::holds`], computed from the [`ClaimOutcome`] and the claim's
/// [`Coverage`]; the serialized report carries it as `holds` too (for readers of the JSON),
/// and deserialization rejects a `holds` that disagrees with the outcome and coverage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ClaimReportWire", into = "ClaimReportWire")]
pub struct ClaimReport {
    /// Identifier.
    pub name: String,
    /// The inequality in words.
    pub statement: String,
    /// Whether the claim is strict (`lhs < rhs`, zero tolerance).
    pub strict: bool,
    /// Whether the claim is a trajectory-dependent (a posteriori) bound: its right-hand side
    /// was built from the trajectory it was checked on ([`ClaimSpec::is_a_posteriori`]).
    pub a_posteriori: bool,
    /// The coverage the claim's spec demands.
    pub coverage: Coverage,
    /// Whether the claim is pointwise ([`ClaimSpec::is_pointwise`]).
    pub pointwise: bool,
    /// The time of its first violation (`None` unless violated).
    pub first_violation_t: Option<f64>,
    /// Held (with the number of evaluations), violated (with the counts) or not evaluated.
    pub outcome: ClaimOutcome,
    /// The smallest `rhs - lhs` (negative: violated; `+inf` when not evaluated).
    pub worst_margin: f64,
    /// Time of the worst margin.
    pub worst_t: f64,
    /// State at the worst margin (every component).
    pub worst_x: Vec<f64>,
    /// `lhs` at the worst margin.
    pub worst_lhs: f64,
    /// `rhs` at the worst margin.
    pub worst_rhs: f64,
    /// For bounds: the largest `lhs/rhs` (observed worst over guaranteed), else `None`.
    pub tightness: Option<f64>,
}

impl ClaimReport {
    /// Whether the claim is established on this trajectory: never violated (`lhs < rhs`
    /// exactly for a strict claim, `lhs <= rhs` within the checker's tolerance otherwise) *and*
    /// evaluated at least [`Coverage::min_evaluations`] times. A claim that was never evaluated
    /// does not hold unless its spec is [`ClaimSpec::conditional`] with `min_evaluations = 0`.
    pub fn holds(&self) -> bool {
        self.outcome.establishes(self.coverage)
    }
    /// Whether it was evaluated often enough for its coverage (violated or not).
    pub fn covered(&self) -> bool {
        self.evaluations() >= self.coverage.min_evaluations()
    }
    /// Points at which it was evaluated.
    pub fn evaluations(&self) -> usize {
        self.outcome.evaluations()
    }
    /// Points at which it failed.
    pub fn violations(&self) -> usize {
        self.outcome.violations()
    }
}

/// The serialized form of a [`ClaimReport`]: its fields plus the verdict `holds`, non-finite
/// floats as `null` (and back as NaN), so every report round-trips.
#[derive(Serialize, Deserialize)]
struct ClaimReportWire {
    name: String,
    statement: String,
    holds: bool,
    #[serde(default)]
    strict: bool,
    #[serde(default)]
    a_posteriori: bool,
    coverage: Coverage,
    #[serde(default)]
    pointwise: bool,
    #[serde(default)]
    first_violation_t: Option<f64>,
    outcome: ClaimOutcome,
    #[serde(with = "nullable")]
    worst_margin: f64,
    #[serde(with = "nullable")]
    worst_t: f64,
    worst_x: Vec<f64>,
    #[serde(with = "nullable")]
    worst_lhs: f64,
    #[serde(with = "nullable")]
    worst_rhs: f64,
    tightness: Option<f64>,
}

impl From<ClaimReport> for ClaimReportWire {
    fn from(r: ClaimReport) -> Self {
        Self {
            holds: r.holds(),
            name: r.name,
            statement: r.statement,
            strict: r.strict,
            a_posteriori: r.a_posteriori,
            coverage: r.coverage,
            pointwise: r.pointwise,
            first_violation_t: r.first_violation_t,
            outcome: r.outcome,
            worst_margin: r.worst_margin,
            worst_t: r.worst_t,
            worst_x: r.worst_x,
            worst_lhs: r.worst_lhs,
            worst_rhs: r.worst_rhs,
            tightness: r.tightness,
        }
    }
}

impl TryFrom<ClaimReportWire> for ClaimReport {
    type Error = String;
    fn try_from(w: ClaimReportWire) -> Result<Self, String> {
        let r = ClaimReport {
            name: w.name,
            statement: w.statement,
            strict: w.strict,
            a_posteriori: w.a_posteriori,
            coverage: w.coverage,
            pointwise: w.pointwise,
            first_violation_t: w.first_violation_t,
            outcome: w.outcome,
            worst_margin: w.worst_margin,
            worst_t: w.worst_t,
            worst_x: w.worst_x,
            worst_lhs: w.worst_lhs,
            worst_rhs: w.worst_rhs,
            tightness: w.tightness,
        };
        if r.holds() != w.holds {
            return Err(format!(
                "claim {}: holds = {} disagrees with outcome {:?} under coverage {:?} (which give {})",
                r.name,
                w.holds,
                r.outcome,
                r.coverage,
                r.holds()
            ));
        }
        Ok(r)
    }
}

/// Non-finite floats as JSON `null` (and back as NaN), so every report round-trips.
mod nullable {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}
