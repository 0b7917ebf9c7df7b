//! The stated objective and the constraints, as penalties.
//!
//! Over a set of runs (scenarios x seeds), with Table 1's measures of each run:
//!
//! `J = mean(RMSE_mm) + w (mean(effort_b) + mean(effort_w))`,
//!
//! the means over the runs (Table 1 shows the same means per row). The constraints, on every
//! run: the feature kept for the whole run; the image error inside the box with a margin
//! `min_i min(x_i - lo_i, hi_i - x_i) / (hi_i - lo_i) >= box_margin` at every sample; the
//! commands within `|b_cmd| <= (1 - m) B`, `|w_cmd| <= (1 - m) W` (`m` the command margin); the sampling pre-flight passed; the gains
//! accepted by the law. They are **penalties**: an infeasible point costs
//! [`ObjectiveSpec::penalty`] plus its total violation (normalised shortfalls, one per failed
//! run for the yes/no constraints), so that every feasible point beats every infeasible one and
//! infeasible points are ordered by how far they are from feasibility.

use crate::error::{non_negative, positive, TuneError};
use serde::{Deserialize, Serialize};

/// One run's measures: Table 1's metrics over the final window, and what the constraints
/// need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMeasure {
    /// RMSE (mm) over the window; `None` if the run stopped early or was not run.
    pub rmse_mm: Option<f64>,
    /// Euclidean norm of the `b_cmd` samples held in the window (Table 1's `‖b_cmd‖`).
    pub effort_b: Option<f64>,
    /// Euclidean norm of the `w_cmd` samples held in the window (Table 1's `‖w_cmd‖`).
    pub effort_w: Option<f64>,
    /// Whether the feature was kept (the run completed).
    pub feature_kept: bool,
    /// The smallest distance of the image error to a wall of the box over the run, as a
    /// fraction of the box's width (negative once it left).
    pub box_margin: f64,
    /// The largest `|b_cmd|` and `|w_cmd|` over the run.
    pub max_command: [f64; 2],
    /// Whether the sampling pre-flight passed.
    pub preflight_passed: bool,
    /// Why the run could not be made (the law refused the gains), if so.
    pub refused: Option<String>,
}

impl RunMeasure {
    /// A run that could not be made: the law refused the gains (`why`).
    pub fn refused(why: impl Into<String>) -> Self {
        Self {
            rmse_mm: None,
            effort_b: None,
            effort_w: None,
            feature_kept: false,
            box_margin: f64::NEG_INFINITY,
            max_command: [f64::INFINITY; 2],
            preflight_passed: false,
            refused: Some(why.into()),
        }
    }
}

/// The objective's weight and the constraints' limits. Read from JSON through
/// [`ObjectiveSpec::new`], [`ObjectiveSpec::with_command_margin`] and
/// [`ObjectiveSpec::with_penalty`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ObjectiveSpecSpec")]
pub struct ObjectiveSpec {
    /// `w`: mm of RMSE per unit of effort, `>= 0`.
    pub effort_weight: f64,
    /// The box margin every run must keep, as a fraction of the box's width, in `[0, 0.5)`.
    pub box_margin: f64,
    /// `[B, W]`: the bounds on `|b_cmd|` (m/s) and `|w_cmd|` (rad/s), `> 0`.
    pub command_bound: [f64; 2],
    /// The fraction of the command bounds the runs keep free, in `[0, 1)`: every run must
    /// keep `|b_cmd| <= (1 - command_margin) B` (likewise `W`), a margin for the
    /// certification, which checks the bounds themselves.
    #[serde(default)]
    pub command_margin: f64,
    /// The cost of an infeasible point before its violation is added, `> 0`.
    pub penalty: f64,
}

impl ObjectiveSpec {
    /// The spec, checked; the penalty is [`ObjectiveSpec::PENALTY`].
    ///
    /// ```
    /// use asmc_tune::ObjectiveSpec;
    /// let spec = ObjectiveSpec::new(1.0, 0.05, [0.3, 0.6])?;
    /// assert_eq!(spec.penalty, ObjectiveSpec::PENALTY);
    /// assert!(ObjectiveSpec::new(1.0, 0.5, [0.3, 0.6]).is_err());
    /// # Ok::<(), asmc_tune::TuneError>(())
    /// ```
    pub fn new(
        effort_weight: f64,
        box_margin: f64,
        command_bound: [f64; 2],
    ) -> Result<Self, TuneError> {
        non_negative("effort weight", effort_weight)?;
        non_negative("box margin", box_margin)?;
        if box_margin >= 0.5 {
            return Err(TuneError::invalid(
                "box margin",
                box_margin,
                "must be < 0.5 (a fraction of the box's width on each side)",
            ));
        }
        positive("command bound B", command_bound[0])?;
        positive("command bound W", command_bound[1])?;
        Ok(Self {
            effort_weight,
            box_margin,
            command_bound,
            command_margin: 0.0,
            penalty: Self::PENALTY,
        })
    }

    /// The same, keeping the fraction `margin` in `[0, 1)` of the command bounds free.
    ///
    /// ```
    /// use asmc_tune::ObjectiveSpec;
    /// let spec = ObjectiveSpec::new(1.0, 0.05, [0.3, 0.6])?.with_command_margin(0.1)?;
    /// assert!((spec.command_limit()[0] - 0.27).abs() < 1e-15);
    /// assert!(spec.with_command_margin(1.0).is_err());
    /// # Ok::<(), asmc_tune::TuneError>(())
    /// ```
    pub fn with_command_margin(mut self, margin: f64) -> Result<Self, TuneError> {
        if !(margin.is_finite() && (0.0..1.0).contains(&margin)) {
            return Err(TuneError::invalid(
                "command margin",
                margin,
                "must be in [0, 1)",
            ));
        }
        self.command_margin = margin;
        Ok(self)
    }

    /// The same with the cost `penalty` (finite, `> 0`) of an infeasible point before its
    /// violation is added.
    ///
    /// ```
    /// use asmc_tune::ObjectiveSpec;
    /// let spec = ObjectiveSpec::new(1.0, 0.05, [0.3, 0.6])?;
    /// assert_eq!(spec.with_penalty(1e3)?.penalty, 1e3);
    /// assert!(spec.with_penalty(0.0).is_err() && spec.with_penalty(f64::NAN).is_err());
    /// # Ok::<(), asmc_tune::TuneError>(())
    /// ```
    pub fn with_penalty(mut self, penalty: f64) -> Result<Self, TuneError> {
        self.penalty = positive("penalty", penalty)?;
        Ok(self)
    }

    /// The limits the runs must keep: `(1 - command_margin) [B, W]`.
    pub fn command_limit(&self) -> [f64; 2] {
        self.command_bound.map(|b| (1.0 - self.command_margin) * b)
    }

    /// The default penalty: far above any objective of a run that holds the formation.
    pub const PENALTY: f64 = 1e6;
}

/// [`ObjectiveSpec`] as JSON writes it, before the checks.
#[derive(Deserialize)]
struct ObjectiveSpecSpec {
    effort_weight: f64,
    box_margin: f64,
    command_bound: [f64; 2],
    #[serde(default)]
    command_margin: f64,
    penalty: f64,
}

impl TryFrom<ObjectiveSpecSpec> for ObjectiveSpec {
    type Error = TuneError;
    fn try_from(s: ObjectiveSpecSpec) -> Result<Self, TuneError> {
        ObjectiveSpec::new(s.effort_weight, s.box_margin, s.command_bound)?
            .with_command_margin(s.command_margin)?
            .with_penalty(s.penalty)
    }
}

/// The objective and the constraints over a set of runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Assessment {
    /// Runs assessed.
    pub runs: usize,
    /// Mean RMSE (mm) over the runs that completed (`None` if none did).
    pub rmse_mm: Option<f64>,
    /// Mean `‖b_cmd‖`.
    pub effort_b: Option<f64>,
    /// Mean `‖w_cmd‖`.
    pub effort_w: Option<f64>,
    /// `J` (when every run completed).
    pub objective: Option<f64>,
    /// What the optimiser minimises: `J` if feasible, else the penalty plus the violation.
    pub cost: f64,
    /// Whether every constraint held on every run.
    pub feasible: bool,
    /// The smallest box margin over the runs minus the required one (`>= 0`: kept).
    pub box_margin_slack: f64,
    /// The limits ([`ObjectiveSpec::command_limit`]) minus `max |b_cmd|` and `max |w_cmd|` over
    /// the runs (`>= 0`: kept).
    pub command_slack: [f64; 2],
    /// Runs that kept the feature.
    pub feature_kept: usize,
    /// Runs whose pre-flight passed.
    pub preflight_passed: usize,
    /// The constraints that failed, in words.
    pub violations: Vec<String>,
}

fn mean(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let v: Vec<f64> = values.flatten().collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The [`Assessment`] of `runs` under `spec` (in the runs' order, so the same runs give the
/// same numbers bit for bit).
///
/// ```
/// use asmc_tune::{assess, ObjectiveSpec, RunMeasure};
/// let run = RunMeasure {
///     rmse_mm: Some(10.0), effort_b: Some(1.0), effort_w: Some(2.0), feature_kept: true,
///     box_margin: 0.1, max_command: [0.1, 0.2], preflight_passed: true, refused: None,
/// };
/// let a = assess(&ObjectiveSpec::new(0.5, 0.05, [0.3, 0.6])?, &[run]);
/// assert_eq!(a.objective, Some(11.5));
/// assert!(a.feasible && a.cost == 11.5);
/// # Ok::<(), asmc_tune::TuneError>(())
/// ```
pub fn assess(spec: &ObjectiveSpec, runs: &[RunMeasure]) -> Assessment {
    let rmse_mm = mean(runs.iter().map(|r| r.rmse_mm));
    let effort_b = mean(runs.iter().map(|r| r.effort_b));
    let effort_w = mean(runs.iter().map(|r| r.effort_w));
    let complete = runs.iter().all(|r| r.rmse_mm.is_some());
    let objective = match (complete, rmse_mm, effort_b, effort_w) {
        (true, Some(r), Some(b), Some(w)) => Some(r + spec.effort_weight * (b + w)),
        _ => None,
    };
    let min_margin = runs
        .iter()
        .map(|r| r.box_margin)
        .fold(f64::INFINITY, f64::min);
    let max_b = runs.iter().map(|r| r.max_command[0]).fold(0.0, f64::max);
    let max_w = runs.iter().map(|r| r.max_command[1]).fold(0.0, f64::max);
    let feature_kept = runs.iter().filter(|r| r.feature_kept).count();
    let preflight_passed = runs.iter().filter(|r| r.preflight_passed).count();
    let refused: Vec<&str> = runs.iter().filter_map(|r| r.refused.as_deref()).collect();
    let box_margin_slack = min_margin - spec.box_margin;
    let limit = spec.command_limit();
    let command_slack = [limit[0] - max_b, limit[1] - max_w];
    let mut violations = Vec::new();
    let mut violation = 0.0;
    if let Some(why) = refused.first() {
        violations.push(format!("gains refused in {} runs: {why}", refused.len()));
        violation += refused.len() as f64;
    }
    let lost = runs.len() - feature_kept;
    if lost > 0 {
        violations.push(format!("feature lost in {lost} of {} runs", runs.len()));
        violation += lost as f64;
    }
    if box_margin_slack < 0.0 {
        violations.push(format!(
            "box margin {min_margin:.4} below the required {}",
            spec.box_margin
        ));
        violation += (-box_margin_slack).min(1.0);
    }
    for (k, name) in ["b_cmd", "w_cmd"].iter().enumerate() {
        if command_slack[k] < 0.0 {
            violations.push(format!(
                "max |{name}| {:.4} above the limit {}",
                limit[k] - command_slack[k],
                limit[k]
            ));
            violation += (-command_slack[k] / limit[k]).min(1e3);
        }
    }
    let failed_preflight = runs.len() - preflight_passed;
    if failed_preflight > 0 {
        violations.push(format!(
            "pre-flight refused in {failed_preflight} of {} runs",
            runs.len()
        ));
        violation += failed_preflight as f64;
    }
    let feasible = violations.is_empty() && objective.is_some();
    let cost = match objective {
        Some(j) if feasible => j,
        _ => spec.penalty + violation,
    };
    Assessment {
        runs: runs.len(),
        rmse_mm,
        effort_b,
        effort_w,
        objective,
        cost,
        feasible,
        box_margin_slack,
        command_slack,
        feature_kept,
        preflight_passed,
        violations,
    }
}
