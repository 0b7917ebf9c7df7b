//! The Table 1 reproduction: every configuration, both scenarios, several noise seeds, run in
//! parallel with results independent of the job count.

use crate::designs::run_design;
use crate::designs::PaperEntry;
use crate::{Design, GainOverrides, RunResult, RunSpec};
use asmc_plants::formation::{ActuatorMode, Scenario};
use serde::Serialize;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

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

/// Runs `designs` x `scenarios` x `seeds` on `jobs` threads. Each run depends only on its own
/// inputs, so the result is the same whatever `jobs` is.
pub fn run_table(
    designs: &[Design],
    scenarios: &[Scenario],
    seeds: &[u64],
    actuator: ActuatorMode,
    jobs: usize,
) -> Vec<Row> {
    let work: Vec<(usize, usize, usize)> = (0..designs.len())
        .flat_map(|d| {
            (0..scenarios.len()).flat_map(move |s| (0..seeds.len()).map(move |k| (d, s, k)))
        })
        .collect();
    let results: Mutex<Vec<Option<RunResult>>> = Mutex::new(vec![None; work.len()]);
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(&(d, s, k)) = work.get(i) else { break };
                let spec = RunSpec::paper(scenarios[s], actuator, seeds[k]);
                let r = run_design::<f64>(&designs[d], &GainOverrides::default(), &spec)
                    .expect("the paper's gains are valid");
                results
                    .lock()
                    .expect("no worker panics while holding the lock")[i] = Some(r);
            });
        }
    });
    let mut results = results.into_inner().expect("workers finished").into_iter();
    let mut rows = Vec::new();
    for d in designs {
        for s in scenarios {
            let runs: Vec<RunResult> = (0..seeds.len())
                .map(|_| results.next().flatten().expect("every run was done"))
                .collect();
            rows.push(Row {
                design: d.label(),
                scenario: scenario_name(*s).into(),
                runs,
                paper: d.paper_values()[usize::from(matches!(s, Scenario::Varying))],
            });
        }
    }
    rows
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
