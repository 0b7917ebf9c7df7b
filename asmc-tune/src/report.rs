//! The tuning report: what was tuned, the objective and constraint margins of the paper's
//! gains and the result on the tuning seeds and on the held-out seeds, the certification,
//! as JSON (serde) and Markdown ([`TuneReport::markdown`]).

use crate::certify::{Certification, Neighbourhood};
use crate::objective::{Assessment, ObjectiveSpec};
use crate::optimise::{TuneConfig, TuneOutcome};
use crate::split::SeedSplit;
use serde::{Deserialize, Serialize};

/// The outcome in one word.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The search improved on the paper's gains, the result keeps every constraint on the
    /// tuning seeds and it was certified.
    Tuned,
    /// The result breaks a constraint on the tuning seeds (the search only made it less
    /// infeasible, or the paper's gains were kept and break one): no gains file is written.
    Infeasible,
    /// The search did not improve on the paper's gains; they were certified and are kept.
    PaperKept,
    /// The falsifier broke the result: its gains are not reported as tuned.
    NotCertified,
}

impl Status {
    /// The status from the search and the certification: [`Status::Infeasible`] first if the
    /// result breaks a constraint on the tuning seeds (a lower cost alone only means less
    /// infeasible), then [`Status::NotCertified`], then [`Status::Tuned`] if the search improved.
    pub fn of(outcome: &TuneOutcome, certification: &[CertificationRecord]) -> Self {
        let certified = certification.iter().all(|c| c.result.is_certified());
        match (outcome.best.feasible, certified, outcome.improved) {
            (false, _, _) => Status::Infeasible,
            (true, false, _) => Status::NotCertified,
            (true, true, true) => Status::Tuned,
            (true, true, false) => Status::PaperKept,
        }
    }

    /// Whether a gains file may be written: the result is feasible and certified.
    pub fn writes_gains(self) -> bool {
        matches!(self, Status::Tuned | Status::PaperKept)
    }

    /// In words, as the Markdown report says it.
    pub fn words(self) -> &'static str {
        match self {
            Status::Tuned => "tuned and certified",
            Status::PaperKept => "not improved: the paper's gains are kept (certified)",
            Status::Infeasible => "infeasible: the result breaks a constraint on the tuning seeds",
            Status::NotCertified => "not certified: the falsifier found a violation",
        }
    }
}

/// One gain: the paper's value, the result and the bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainRow {
    /// Name.
    pub name: String,
    /// The paper's value.
    pub paper: f64,
    /// The search's result (a candidate only, unless the status is `tuned`).
    pub result: f64,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// The paper's gains and the result on the same runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The seeds of the runs.
    pub seeds: Vec<u64>,
    /// The paper's gains.
    pub paper: Assessment,
    /// The result.
    pub result: Assessment,
}

/// The optimiser's settings and what it did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimiserRecord {
    /// The method.
    pub method: String,
    /// Settings.
    pub config: TuneConfig,
    /// Iterations made.
    pub iterations: u64,
    /// Points assessed.
    pub evaluations: usize,
    /// Why it stopped.
    pub termination: String,
}

/// The certification's settings and result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CertificationRecord {
    /// The scenario whose neighbourhood was attacked.
    pub scenario: String,
    /// Cases the falsifier may run.
    pub budget: usize,
    /// The falsifier's seed.
    pub seed: u64,
    /// The neighbourhood attacked.
    pub neighbourhood: Neighbourhood,
    /// What it found.
    pub result: Certification,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneReport {
    /// The design, as Table 1 labels it.
    pub design: String,
    /// The scenarios and actuator, in words.
    pub setting: String,
    /// The outcome.
    pub status: Status,
    /// The objective's weight and the constraints.
    pub objective: ObjectiveSpec,
    /// Tuning and validation seeds.
    pub seeds: SeedSplit,
    /// The gains.
    pub gains: Vec<GainRow>,
    /// On the tuning seeds.
    pub tuning: Comparison,
    /// On the held-out seeds.
    pub validation: Comparison,
    /// The search.
    pub optimiser: OptimiserRecord,
    /// The certification, one attack per scenario.
    pub certification: Vec<CertificationRecord>,
    /// The same attacks on the paper's gains, for comparison (they do not decide the status).
    pub paper_certification: Vec<CertificationRecord>,
}

/// `x` to 12 significant digits, in its shortest form: a bound computed as `0.2 * 0.9` prints
/// as `0.18`, not `0.18000000000000002` (the JSON report keeps the exact value).
fn short(x: f64) -> String {
    match format!("{x:.11e}").parse::<f64>() {
        Ok(r) if r.is_finite() => format!("{r}"),
        _ => format!("{x}"),
    }
}

fn num(x: Option<f64>, digits: usize) -> String {
    match x {
        Some(v) => format!("{v:.digits$}"),
        None => "—".into(),
    }
}

fn assessment_row(label: &str, a: &Assessment) -> String {
    let violations = if a.violations.is_empty() {
        "none".to_string()
    } else {
        a.violations.join("; ")
    };
    format!(
        "| {label} | {} | {} | {} | {} | {:.4} | {:.3} / {:.3} | {}/{} | {}/{} | {violations} |\n",
        num(a.objective, 3),
        num(a.rmse_mm, 3),
        num(a.effort_b, 3),
        num(a.effort_w, 3),
        a.box_margin_slack,
        a.command_slack[0],
        a.command_slack[1],
        a.feature_kept,
        a.runs,
        a.preflight_passed,
        a.runs,
    )
}

fn comparison(title: &str, c: &Comparison, result: &str) -> String {
    let seeds: Vec<String> = c.seeds.iter().map(u64::to_string).collect();
    let mut s = format!("### {title} (seeds {})\n\n", seeds.join(", "));
    s.push_str("| gains | J | RMSE (mm) | ‖b_cmd‖ | ‖w_cmd‖ | box margin slack | command slack b / w | feature kept | pre-flight passed | violations |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    s.push_str(&assessment_row("paper", &c.paper));
    s.push_str(&assessment_row(result, &c.result));
    s.push('\n');
    s
}

impl TuneReport {
    /// What the report calls the result's gains: `tuned` only when the status is
    /// [`Status::Tuned`].
    pub fn result_label(&self) -> &'static str {
        match self.status {
            Status::Tuned => "tuned",
            Status::PaperKept => "result (= paper)",
            Status::Infeasible => "candidate (infeasible)",
            Status::NotCertified => "candidate (not certified)",
        }
    }

    /// The report in Markdown.
    pub fn markdown(&self) -> String {
        let o = &self.objective;
        let result = self.result_label();
        let mut s = format!("# Gain tuning: {} — {}\n\n", self.design, self.setting);
        s.push_str(&format!("**Status: {}.**\n\n", self.status.words()));
        if self.status == Status::Infeasible {
            let broken = &self.tuning.result.violations;
            s.push_str(&format!(
                "Constraints broken on the tuning seeds: {}.\n\n",
                if broken.is_empty() {
                    "a run did not complete".to_string()
                } else {
                    broken.join("; ")
                }
            ));
        }
        s.push_str(&format!(
            "Objective `J = mean RMSE (mm) + {} x (mean ‖b_cmd‖ + mean ‖w_cmd‖)` over the runs \
             (Table 1's measures over the final window). Constraints, as penalties (an \
             infeasible point costs {:e} plus its violation): feature kept, box margin >= {} of \
             the box's width at every sample, |b_cmd| <= {} m/s and |w_cmd| <= {} rad/s ({} of \
             the bounds {} m/s, {} rad/s, which the certification checks), the sampling \
             pre-flight passed, gains within the bounds below.\n\n",
            o.effort_weight,
            o.penalty,
            o.box_margin,
            o.command_limit()[0],
            o.command_limit()[1],
            1.0 - o.command_margin,
            o.command_bound[0],
            o.command_bound[1]
        ));
        s.push_str(&format!(
            "| gain | paper | {result} | lower bound | upper bound |\n"
        ));
        s.push_str("|---|---|---|---|---|\n");
        for g in &self.gains {
            s.push_str(&format!(
                "| {} | {} | {:.6} | {:.6} | {:.6} |\n",
                g.name,
                short(g.paper),
                g.result,
                g.lo,
                g.hi
            ));
        }
        s.push('\n');
        s.push_str(&comparison("Tuning seeds", &self.tuning, result));
        s.push_str(&comparison(
            "Held-out validation seeds (never seen by the search)",
            &self.validation,
            result,
        ));
        let opt = &self.optimiser;
        s.push_str(&format!(
            "### Search\n\n{}: {} of at most {} iterations, {} points assessed (each on every \
             tuning run), stopped: {}.\n\n",
            opt.method, opt.iterations, opt.config.max_iters, opt.evaluations, opt.termination
        ));
        for c in &self.certification {
            s.push_str(&certification_section(c, result));
        }
        s.push_str("### The paper's gains under the same attacks\n\n");
        for c in &self.paper_certification {
            s.push_str(&format!("- {}: {}\n", c.scenario, verdict_line(&c.result)));
        }
        s
    }
}

fn params(p: &[(String, f64)]) -> String {
    p.iter()
        .map(|(n, v)| format!("{n} = {v:.6}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn verdict_line(c: &Certification) -> String {
    match c {
        Certification::Certified {
            evaluations,
            worst_margin,
            ..
        } => format!(
            "certified (no violation in {evaluations} cases, smallest margin {worst_margin:.4})"
        ),
        Certification::NotCertified {
            evaluations,
            counterexample: ce,
        } => format!(
            "not certified (case {} of {evaluations}: {}, margin {:.4}, at {})",
            ce.evaluation,
            ce.violated,
            ce.margin,
            params(&ce.params)
        ),
    }
}

fn certification_section(c: &CertificationRecord, result: &str) -> String {
    let mut s = format!(
        "### Certification on {}\n\nThe {result} gains attacked by the falsifier \
         (`asmc_verify::falsify::minimize`, budget {} cases, seed {}) over:\n\n",
        c.scenario, c.budget, c.seed
    );
    s.push_str("| parameter | from | to | nominal |\n|---|---|---|---|\n");
    for d in &c.neighbourhood.dims {
        s.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            d.name,
            short(d.lo),
            short(d.hi),
            short(d.nominal)
        ));
    }
    s.push('\n');
    match &c.result {
        Certification::Certified {
            evaluations,
            worst_margin,
            worst_params,
        } => s.push_str(&format!(
            "**Certified**: no violation in {evaluations} cases; the smallest margin \
             {worst_margin:.4} at {}.\n\n",
            params(worst_params)
        )),
        Certification::NotCertified {
            evaluations,
            counterexample: ce,
        } => s.push_str(&format!(
            "**Not certified**: case {} of {evaluations} violates it: {} (margin {:.4}) at \
             {}.\n\n",
            ce.evaluation,
            ce.violated,
            ce.margin,
            params(&ce.params)
        )),
    }
    s
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn short_numbers_drop_the_rounding_of_their_computation_only() {
        assert_eq!(short(0.2 * 0.9), "0.18");
        assert_eq!(short(0.2 * 1.1), "0.22");
        assert_eq!(short(1.0 / 3.0), "0.333333333333");
        assert_eq!(short(-1.25e-7), "-0.000000125");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(300.0), "300");
        // 12 significant digits are kept: two bounds that differ there still differ.
        assert_ne!(short(0.180000000001), short(0.18));
        assert_eq!(short(f64::INFINITY), "inf");
    }
}
