//! The sink that accumulates claims along a trajectory ([`ClaimSink`]) and its error for a
//! claim index it does not have ([`ClaimIndexError`]).

use super::{ClaimOutcome, ClaimReport, ClaimSpec};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// A check of a claim index the sink does not have (or may not be used at that point: the
/// checker's generic claims are closed to a certificate).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClaimIndexError {
    /// The index checked.
    pub index: usize,
    /// The number of claims open to the caller (valid indices are `0..claims`).
    pub claims: usize,
}

impl core::fmt::Display for ClaimIndexError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "claim index {} out of range: the certificate has {} claims (indices 0..{})",
            self.index, self.claims, self.claims
        )
    }
}

impl std::error::Error for ClaimIndexError {}

impl From<ClaimIndexError> for asmc_core::ParamError {
    fn from(e: ClaimIndexError) -> Self {
        asmc_core::ParamError::new(
            "claim index",
            e.index,
            format!("< {} (the certificate's number of claims)", e.claims),
        )
    }
}

/// Accumulates claims along a trajectory.
///
/// The state of the current point is kept whole (a `Vec`, reused: it allocates only when the
/// first point is set), so a report's `worst_x` replays for any `N`.
#[derive(Debug, Clone)]
pub struct ClaimSink {
    reports: Vec<ClaimReport>,
    /// Per claim: (evaluations, violations), turned into the outcome by `finish`.
    counts: Vec<(usize, usize)>,
    bound: Vec<bool>,
    strict: Vec<bool>,
    atol: f64,
    rtol: f64,
    t: f64,
    x: Vec<f64>,
    open: usize,
    error: Option<ClaimIndexError>,
}

impl ClaimSink {
    /// A sink for the given claims; a point fails a non-strict claim when
    /// `rhs - lhs < -(atol + rtol max(|lhs|, |rhs|))`, a strict claim when `rhs - lhs <= 0`
    /// (or NaN).
    ///
    /// ```
    /// use asmc_verify::certificate::{ClaimOutcome, ClaimSink, ClaimSpec};
    /// let specs = [ClaimSpec::new("c", "lhs <= rhs")];
    /// let mut sink = ClaimSink::new(&specs, 1e-9, 1e-6);
    /// sink.at(0.0, &nalgebra::Vector1::new(0.0));
    /// sink.check(0, 0.5, 1.0);
    /// let r = sink.finish().unwrap();
    /// assert_eq!(r[0].outcome, ClaimOutcome::Held { evaluations: 1 });
    /// assert!(r[0].holds());
    /// ```
    pub fn new(specs: &[ClaimSpec], atol: f64, rtol: f64) -> Self {
        Self {
            reports: specs
                .iter()
                .map(|s| ClaimReport {
                    name: s.name.to_string(),
                    statement: s.statement.to_string(),
                    strict: s.is_strict,
                    a_posteriori: s.is_a_posteriori,
                    coverage: s.coverage,
                    pointwise: s.is_pointwise,
                    first_violation_t: None,
                    outcome: ClaimOutcome::NotEvaluated,
                    worst_margin: f64::INFINITY,
                    worst_t: f64::NAN,
                    worst_x: Vec::new(),
                    worst_lhs: f64::NAN,
                    worst_rhs: f64::NAN,
                    tightness: None,
                })
                .collect(),
            counts: vec![(0, 0); specs.len()],
            bound: specs.iter().map(|s| s.is_bound).collect(),
            strict: specs.iter().map(|s| s.is_strict).collect(),
            atol,
            rtol,
            t: 0.0,
            x: Vec::new(),
            open: specs.len(),
            error: None,
        }
    }
    /// Sets the point the next checks refer to.
    pub fn at<const N: usize>(&mut self, t: f64, x: &SVector<f64, N>) {
        self.t = t;
        self.x.clear();
        self.x.extend_from_slice(x.as_slice());
    }
    /// Restricts checks to the claims `0..n` (the checker closes its generic claims to a
    /// certificate this way); `n` is capped at the number of claims.
    pub fn open_claims(&mut self, n: usize) {
        self.open = n.min(self.reports.len());
    }
    /// Checks claim `i` at the current point: `lhs <= rhs` (within tolerance), or `lhs < rhs`
    /// exactly for a strict claim. An index outside the open claims is not checked: it is
    /// recorded (the first one is kept, [`ClaimSink::error`]) and [`ClaimSink::finish`]
    /// returns it as an error; [`ClaimSink::try_check`] returns it at once.
    pub fn check(&mut self, i: usize, lhs: f64, rhs: f64) {
        // The error is recorded by `try_check`.
        let _ = self.try_check(i, lhs, rhs);
    }
    /// [`ClaimSink::check`], returning the error for an index outside the open claims (which is
    /// also recorded).
    pub fn try_check(&mut self, i: usize, lhs: f64, rhs: f64) -> Result<(), ClaimIndexError> {
        self.open_index(i)?;
        let margin = rhs - lhs;
        let ok = if self.strict[i] {
            margin > 0.0
        } else {
            let tol = self.atol + self.rtol * lhs.abs().max(rhs.abs());
            margin >= -tol
        };
        self.record(i, ok, lhs, rhs);
        Ok(())
    }
    /// Records claim `i` with the verdict decided by the caller (for claims such as
    /// `horizon`, whose truth is not the sign of `rhs - lhs`); `lhs`, `rhs` and the margin
    /// `rhs - lhs` are reported as for [`ClaimSink::check`].
    pub fn check_verdict(
        &mut self,
        i: usize,
        holds: bool,
        lhs: f64,
        rhs: f64,
    ) -> Result<(), ClaimIndexError> {
        self.open_index(i)?;
        self.record(i, holds, lhs, rhs);
        Ok(())
    }
    /// `Ok` if claim `i` is open; otherwise records (the first) and returns the error.
    fn open_index(&mut self, i: usize) -> Result<(), ClaimIndexError> {
        if i >= self.open {
            let e = ClaimIndexError {
                index: i,
                claims: self.open,
            };
            self.error.get_or_insert(e);
            return Err(e);
        }
        Ok(())
    }
    fn record(&mut self, i: usize, ok: bool, lhs: f64, rhs: f64) {
        let counts = &mut self.counts[i];
        counts.0 += 1;
        let r = &mut self.reports[i];
        if !ok {
            counts.1 += 1;
            r.first_violation_t.get_or_insert(self.t);
        }
        let margin = rhs - lhs;
        if self.bound[i] && rhs > 0.0 && lhs >= 0.0 {
            let q = lhs / rhs;
            r.tightness = Some(r.tightness.map_or(q, |o: f64| o.max(q)));
        }
        // NaN margins count as the worst.
        if !(margin >= r.worst_margin) {
            r.worst_margin = if margin.is_nan() {
                f64::NEG_INFINITY
            } else {
                margin
            };
            r.worst_t = self.t;
            r.worst_x.clear();
            r.worst_x.extend_from_slice(&self.x);
            r.worst_lhs = lhs;
            r.worst_rhs = rhs;
        }
    }
    /// The first out-of-range check, if any.
    pub fn error(&self) -> Option<ClaimIndexError> {
        self.error
    }
    /// The reports (each claim's [`ClaimOutcome`] from its counts), or the first out-of-range
    /// check.
    pub fn finish(self) -> Result<Vec<ClaimReport>, ClaimIndexError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        let mut reports = self.reports;
        for (r, &(evaluations, violations)) in reports.iter_mut().zip(&self.counts) {
            r.outcome = ClaimOutcome::from_counts(evaluations, violations);
        }
        Ok(reports)
    }
}
