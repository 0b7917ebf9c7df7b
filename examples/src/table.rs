//! The Table 1 reproduction: every configuration, both scenarios, several noise seeds, run in
//! parallel (rayon) with results independent of the job count.

use crate::designs::run_design_recording;
use crate::designs::PaperEntry;
use crate::run::Recording;
use crate::scenario::{figure_stem, image_box, GainsFile, ScenarioFile};
use crate::{Design, RunResult};
use asmc_core::ParamError;
use asmc_plants::formation::{ActuatorMode, Scenario};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One row of the table: a design in a scenario, over seeds.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Design label.
    pub design: String,
    /// Scenario.
    pub scenario: String,
    /// The runs, one per seed, in seed order.
    pub runs: Vec<RunResult>,
    /// What the paper reports for this configuration.
    pub paper: PaperEntry,
}

/// Mean and (sample) standard deviation.
pub fn mean_sd(v: &[f64]) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    Some((m, sd))
}

/// Runs `designs` x `scenarios` x `seeds` on `jobs` threads with the paper's gains, each
/// scenario being the built-in one (its shipped file). Each run depends only on its own
/// inputs, so the result is the same whatever `jobs` is.
pub fn run_table(
    designs: &[Design],
    scenarios: &[Scenario],
    seeds: &[u64],
    actuator: ActuatorMode,
    jobs: usize,
) -> Vec<Row> {
    let files: Vec<ScenarioFile> = scenarios
        .iter()
        .map(|s| ScenarioFile::builtin(*s))
        .collect();
    run_table_files(
        designs,
        &files,
        seeds,
        Some(actuator),
        &GainsFile::default(),
        jobs,
    )
    .expect("the paper's gains are valid")
}

/// A run of the table that could not start.
#[derive(Debug, Clone, PartialEq)]
pub struct RunError {
    /// Design label.
    pub design: String,
    /// Scenario name.
    pub scenario: String,
    /// What was rejected.
    pub error: ParamError,
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} on {}: {}", self.design, self.scenario, self.error)
    }
}

impl std::error::Error for RunError {}

/// Runs `designs` x `scenarios` x `seeds` on `jobs` threads (at most one per run): each scenario's plant and run
/// settings, the actuator mode `actuator` (or each file's own), and `gains` on top of the
/// paper's. Each run depends only on its own inputs, so the result (or the first error, in
/// table order) is the same whatever `jobs` is. Rows show the paper's values only for a
/// scenario that is the paper's ([`ScenarioFile::paper_scenario`]).
pub fn run_table_files(
    designs: &[Design],
    scenarios: &[ScenarioFile],
    seeds: &[u64],
    actuator: Option<ActuatorMode>,
    gains: &GainsFile,
    jobs: usize,
) -> Result<Vec<Row>, RunError> {
    let campaign = Campaign::new(designs, scenarios, seeds, actuator, gains);
    let runs = campaign.run(|_| true, jobs)?;
    Ok(campaign.rows(runs.into_iter().map(|(_, r)| r)))
}

/// The runs of a table, numbered: run `index` is design `index / (S k)`, scenario
/// `(index / k) % S`, seed `index % k` (`S` scenarios, `k` seeds), the order of the table's
/// rows and of the runs in a row. A shard of a campaign ([`crate::shard`]) is a subset of
/// these indices.
#[derive(Debug, Clone)]
pub struct Campaign<'a> {
    designs: &'a [Design],
    /// The scenarios with the actuator mode applied.
    scenarios: Vec<ScenarioFile>,
    seeds: &'a [u64],
    gains: &'a GainsFile,
    /// The seed whose runs keep their trace; every run's when `None` (see
    /// [`Campaign::with_traces_of_seed`]).
    traces_of: Option<Option<u64>>,
}

impl<'a> Campaign<'a> {
    /// `designs` x `scenarios` x `seeds`, with `actuator` (or each file's own) and `gains` on top
    /// of the paper's.
    pub fn new(
        designs: &'a [Design],
        scenarios: &[ScenarioFile],
        seeds: &'a [u64],
        actuator: Option<ActuatorMode>,
        gains: &'a GainsFile,
    ) -> Self {
        let scenarios = scenarios
            .iter()
            .map(|s| match actuator {
                Some(m) => s.clone().with_actuator(m),
                None => s.clone(),
            })
            .collect();
        Self {
            designs,
            scenarios,
            seeds,
            gains,
            traces_of: None,
        }
    }

    /// Keeps the trace of the runs with seed `seed` only (`None`: of no run); the others record
    /// only the samples their metrics read ([`Recording::Metrics`]). The metrics are the same
    /// (they are computed in the run), and a table of many runs then holds a few traces
    /// instead of all of them (720 runs of 3,601 samples are 340 MB, whose first-touch page
    /// faults serialise the runs' threads). Every run keeps its trace by default.
    pub fn with_traces_of_seed(mut self, seed: Option<u64>) -> Self {
        self.traces_of = Some(seed);
        self
    }

    /// The number of runs.
    pub fn len(&self) -> usize {
        self.designs.len() * self.scenarios.len() * self.seeds.len()
    }

    /// Whether there is no run.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The number of seeds (runs per row).
    pub fn seeds(&self) -> usize {
        self.seeds.len()
    }

    /// The scenarios, with the actuator mode applied.
    pub fn scenarios(&self) -> &[ScenarioFile] {
        &self.scenarios
    }

    /// The campaign's fingerprint ([`crate::shard::fingerprint`]) over the crate version,
    /// the designs, the scenarios (plant and run settings), the seeds and every design's gains:
    /// what a run of the campaign depends on.
    pub fn fingerprint(&self) -> String {
        let gains: Vec<_> = self
            .designs
            .iter()
            .map(|d| self.gains.overrides(d))
            .collect();
        let canonical = serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            "designs": self.designs,
            "scenarios": self.scenarios,
            "seeds": self.seeds,
            "gains": gains,
        });
        crate::shard::fingerprint(&canonical.to_string())
    }

    /// `(design, scenario, seed)` of run `index`, as indices into the campaign's lists.
    fn parts(&self, index: usize) -> (usize, usize, usize) {
        let (s, k) = (self.scenarios.len(), self.seeds.len());
        (index / (s * k), (index / k) % s, index % k)
    }

    /// Design label, scenario name and the paper's values of the row of run `index`.
    pub fn row_of(&self, index: usize) -> (String, String, PaperEntry) {
        let (d, s, _) = self.parts(index);
        let (d, s) = (&self.designs[d], &self.scenarios[s]);
        let paper = match s.paper_scenario() {
            Some(p) => d.paper_values()[usize::from(matches!(p, Scenario::Varying))],
            None => PaperEntry::NotReported,
        };
        (d.label(), s.name.clone(), paper)
    }

    /// Runs the indices `select` accepts on `jobs` threads (at most one per run), in index
    /// order; the first error in index order, if any. Each run depends only on its own inputs,
    /// so the result is the same whatever `jobs` is.
    pub fn run(
        &self,
        select: impl Fn(usize) -> bool,
        jobs: usize,
    ) -> Result<Vec<(usize, RunResult)>, RunError> {
        self.run_observed(select, jobs, || ())
    }

    /// [`Campaign::run`], calling `run_done` from the worker thread after each run (in
    /// whatever order the threads finish them): a progress bar's hook
    /// ([`crate::progress::Progress::inc`]). It sees no result, so it cannot change them or
    /// their order.
    pub fn run_observed(
        &self,
        select: impl Fn(usize) -> bool,
        jobs: usize,
        run_done: impl Fn() + Sync,
    ) -> Result<Vec<(usize, RunResult)>, RunError> {
        let work: Vec<usize> = (0..self.len()).filter(|&i| select(i)).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs.clamp(1, work.len().max(1)))
            .build()
            .map_err(|e| RunError {
                design: "(all)".into(),
                scenario: "(all)".into(),
                error: ParamError::new(
                    "jobs",
                    jobs as f64,
                    format!("a thread count the system allows ({e})"),
                ),
            })?;
        // `collect` keeps the input order whatever thread ran each run.
        let results: Vec<Result<RunResult, ParamError>> = pool.install(|| {
            // One run per rayon task: runs differ in cost by an order of magnitude and the
            // costly designs sit together in index order, so larger pieces left one thread
            // running alone at the end (1.55x on 2 jobs instead of 2x).
            work.par_iter()
                .with_max_len(1)
                .map(|&i| {
                    let (d, s, k) = self.parts(i);
                    let spec = self.scenarios[s].spec(self.seeds[k]);
                    let design = &self.designs[d];
                    let recording = match self.traces_of {
                        Some(keep) if keep != Some(spec.seed) => Recording::Metrics,
                        _ => Recording::Trace,
                    };
                    let gains = self.gains.overrides(design);
                    let result = run_design_recording::<f64>(design, &gains, &spec, recording);
                    run_done();
                    result
                })
                .collect()
        });
        work.into_iter()
            .zip(results)
            .map(|(i, r)| {
                r.map(|r| (i, r)).map_err(|error| {
                    let (design, scenario, _) = self.row_of(i);
                    RunError {
                        design,
                        scenario,
                        error,
                    }
                })
            })
            .collect()
    }

    /// The rows of the table from all its runs in index order.
    pub fn rows(&self, runs: impl IntoIterator<Item = RunResult>) -> Vec<Row> {
        rows_from_runs(self.seeds.len(), runs.into_iter().enumerate(), |i| {
            self.row_of(i)
        })
    }
}

/// Groups `runs` (index, result), in index order and complete, into rows of `seeds` runs; `row_of`
/// gives a row's design label, scenario name and paper values from the index of its first run.
pub fn rows_from_runs(
    seeds: usize,
    runs: impl IntoIterator<Item = (usize, RunResult)>,
    row_of: impl Fn(usize) -> (String, String, PaperEntry),
) -> Vec<Row> {
    let mut rows: Vec<Row> = Vec::new();
    for (i, r) in runs {
        if i % seeds == 0 {
            let (design, scenario, paper) = row_of(i);
            rows.push(Row {
                design,
                scenario,
                runs: Vec::with_capacity(seeds),
                paper,
            });
        }
        rows.last_mut()
            .expect("a row starts at index 0")
            .runs
            .push(r);
    }
    rows
}

/// Writes the figures ([`crate::plots::write_run_figures`]) of the run with seed `seed` of
/// every row into `dir`, named by [`figure_stem`]; rows without that seed are skipped.
pub fn write_table_figures(rows: &[Row], seed: u64, dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for row in rows {
        for r in row.runs.iter().filter(|r| r.spec.seed == seed) {
            let (lo, hi) = image_box(&r.spec);
            let stem = figure_stem(&row.design, &row.scenario, seed);
            written.extend(crate::plots::write_run_figures(r, lo, hi, dir, &stem)?);
        }
    }
    Ok(written)
}

/// `constant` or `varying`.
pub fn scenario_name(s: Scenario) -> &'static str {
    match s {
        Scenario::Constant => "constant",
        Scenario::Varying => "varying",
    }
}

fn fmt_ms(v: Option<(f64, f64)>, digits: usize) -> String {
    match v {
        Some((m, s)) => format!("{m:.digits$} ± {s:.digits$}"),
        None => "—".into(),
    }
}

/// The table as Markdown.
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::new();
    out.push_str("| design | leader | RMSE (mm) | MAPE (%) | ‖b_cmd‖ | ‖w_cmd‖ | paper RMSE / MAPE | formation |\n");
    out.push_str("|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let ms: Vec<_> = r.runs.iter().filter_map(|x| x.metrics).collect();
        let col = |f: fn(&crate::Metrics) -> f64| mean_sd(&ms.iter().map(f).collect::<Vec<_>>());
        let held = r.runs.iter().filter(|x| x.held()).count();
        let status = if held == r.runs.len() {
            format!("held ({held}/{})", r.runs.len())
        } else {
            let lost: Vec<String> = r
                .runs
                .iter()
                .filter(|x| !x.held())
                .map(|x| {
                    format!(
                        "{:.1} s {}",
                        x.feature_lost_at.unwrap_or(f64::NAN),
                        x.stop_reason
                    )
                })
                .collect();
            format!(
                "lost in {}/{}: {}",
                r.runs.len() - held,
                r.runs.len(),
                lost.join("; ")
            )
        };
        let paper = match r.paper {
            PaperEntry::Value(a, b) => format!("{a:.2} / {b:.2}"),
            PaperEntry::Lost => "lost".into(),
            PaperEntry::NotReported => "—".into(),
        };
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.design,
            r.scenario,
            fmt_ms(col(|m| m.rmse_mm), 2),
            fmt_ms(col(|m| m.mape_pct), 2),
            fmt_ms(col(|m| m.effort_b), 3),
            fmt_ms(col(|m| m.effort_w), 3),
            paper,
            status
        ));
    }
    out
}
