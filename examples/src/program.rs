//! The two programs' work after argument parsing: one formation run ([`formation`]) and the
//! Table 1 reproduction ([`table1`]), shared by the cargo examples and the `asmc` binary.
//! Each returns a [`ProgramError`] that says how to exit ([`ProgramError::report`]).

use crate::atomic::{check_output_dir, check_output_file};
use crate::cli::{FormationArgs, FormationFormat, IbvsArgs, Table1Args, TableFormat};
use crate::designs::run_design_recording;
use crate::output::{formation_json, formation_text, write_trace_csv};
use crate::progress::{CampaignSize, Progress, StderrPolicy};
use crate::run::Recording;
use crate::scenario::{figure_stem, GainsFile, ScenarioFile};
use crate::shard::{merge_files, ShardLine, ShardSpec};
use crate::table::{markdown, write_table_figures, Campaign};
use crate::{Design, GainOverrides, RunSpec};
use asmc_plants::formation::ActuatorMode;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// Why a program stopped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ProgramError {
    /// Bad arguments, files or settings: printed with the usage line, exit status 2.
    Usage(String),
    /// An output could not be written: exit status 1.
    Output(String),
}

impl ProgramError {
    /// Prints the error (a usage error with `cmd`'s usage line) and gives the exit status.
    pub fn report(&self, cmd: &mut clap::Command) -> ExitCode {
        match self {
            ProgramError::Usage(msg) => {
                let _ = cmd
                    .error(clap::error::ErrorKind::ValueValidation, msg)
                    .print();
                ExitCode::from(2)
            }
            ProgramError::Output(msg) => {
                eprintln!("error: {msg}");
                ExitCode::from(1)
            }
        }
    }
}

/// The exit status of a program's result, printing its error with the usage line of the
/// command `cmd` builds. The command is built only for an error: building a clap command costs
/// more than a short run's whole report.
pub fn exit_code(
    result: Result<(), ProgramError>,
    cmd: impl FnOnce() -> clap::Command,
) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(&mut cmd()),
    }
}

fn usage(e: impl ToString) -> ProgramError {
    ProgramError::Usage(e.to_string())
}

/// Writes a program's report on stdout: an error writing it (a full disk, a closed pipe) is an
/// [`ProgramError::Output`], exit status 1, where `print!` would panic. Every program's report
/// goes through it.
pub(crate) fn report(text: &str) -> Result<(), ProgramError> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| ProgramError::Output(format!("cannot write the report to stdout: {e}")))
}

/// One run as the `formation` options choose it.
#[derive(Debug, Clone)]
pub struct FormationRun {
    /// The configuration.
    pub design: Design,
    /// The gains file's overrides, then `--gain`'s.
    pub gains: GainOverrides,
    /// The scenario, with `--actuator` and `--limits` applied.
    pub scenario: ScenarioFile,
    /// The run's settings, with `--seed`, `--noise`, `--t-end` and `--fs` applied.
    pub spec: RunSpec,
}

impl FormationRun {
    /// Reads the files and checks the options; every error names the option.
    pub fn from_args(a: &FormationArgs) -> Result<Self, String> {
        let design = a.design()?;
        let file_gains = match &a.gains_file {
            Some(path) => GainsFile::load(path)
                .map_err(|e| format!("--gains-file {}: {e}", path.display()))?,
            None => GainsFile::default(),
        };
        let gains = file_gains.overrides_then(&design, &a.gain_overrides());
        let mut scenario = match (&a.scenario_file, a.scenario) {
            (Some(path), _) => ScenarioFile::load(path)
                .map_err(|e| format!("--scenario-file {}: {e}", path.display()))?,
            (None, name) => ScenarioFile::named(name.map_or("constant", |n| n.name()))
                .map_err(|e| format!("--scenario: {e}"))?,
        };
        if let Some(m) = a.actuator {
            scenario = scenario.with_actuator(m.into());
        }
        if let Some(l) = a.limits {
            scenario = scenario.with_limits(l.b_max, l.w_max);
        }
        let mut spec = scenario.spec(a.seed);
        if let Some(noise) = a.noise {
            spec.noise = noise == crate::cli::OnOff::On;
        }
        spec.t_end = a.t_end.unwrap_or(spec.t_end);
        spec.fs = a.fs.unwrap_or(spec.fs);
        if let Some(n) = a.steps_per_hold {
            let n = crate::run::check_steps_per_hold(n)
                .map_err(|e| format!("--steps-per-hold: {e}"))?;
            spec.steps_per_hold = Some(n);
        }
        if let Some(m) = a.integrator {
            spec.integrator = m.into();
        }
        spec.validate()
            .map_err(|e| format!("run settings (--t-end, --fs or the scenario's `run`): {e}"))?;
        Ok(Self {
            design,
            gains,
            scenario,
            spec,
        })
    }
}

/// The `formation` program: one run, its report on stdout, the CSV trace and the figure.
pub fn formation(a: &FormationArgs) -> Result<(), ProgramError> {
    let o = FormationRun::from_args(a).map_err(usage)?;
    // Outputs that cannot be written are refused before the run, not after it.
    if let Some(path) = &a.csv {
        check_output_file("--csv", Path::new(path)).map_err(usage)?;
    }
    if let Some(dir) = &a.plots {
        check_output_dir("--plots", dir).map_err(usage)?;
    }
    // The reports print the metrics alone: the trace is kept only for the CSV and the figures.
    let recording = if a.csv.is_some() || a.plots.is_some() {
        Recording::Trace
    } else {
        Recording::Metrics
    };
    let r = run_design_recording::<f64>(&o.design, &o.gains, &o.spec, recording).map_err(usage)?;
    if let Some(path) = &a.csv {
        write_trace_csv(Path::new(path), &r.trace)
            .map_err(|e| ProgramError::Output(format!("cannot write {path}: {e}")))?;
    }
    if let Some(dir) = &a.plots {
        let (lo, hi) = o.scenario.image_box();
        let stem = figure_stem(&r.design, &o.scenario.name, o.spec.seed);
        let paths = crate::plots::write_run_figures(&r, lo, hi, dir, &stem).map_err(|e| {
            let dir = dir.display();
            ProgramError::Output(format!("cannot write figures into {dir}: {e}"))
        })?;
        if StderrPolicy::detect(a.quiet).shows_notes() {
            for p in paths {
                eprintln!("wrote {}", p.display());
            }
        }
    }
    match a.format {
        FormationFormat::Json => report(&format!(
            "{}\n",
            formation_json(&r, &o.scenario.name, &o.spec)
        )),
        FormationFormat::Text => report(&formation_text(&r, &o.scenario.name, &o.spec)),
    }
}

/// The `asmc ibvs` program: one visual-servoing run, its report on stdout (Markdown or
/// JSON) and, with `--plots DIR`, its figure.
pub fn ibvs(a: &IbvsArgs) -> Result<(), ProgramError> {
    use crate::cli::{DepthArg, IbvsFormat, IbvsLawArg, OnOff};
    use crate::ibvs::{report_markdown, simulate_ibvs, DepthChoice, IbvsLaw, IbvsSpec};
    let spec = IbvsSpec {
        law: match a.law {
            IbvsLawArg::Law9 => IbvsLaw::Law9,
            IbvsLawArg::Law21 => IbvsLaw::Law21,
        },
        depth: match a.depth {
            DepthArg::Known => DepthChoice::Known,
            DepthArg::Desired => DepthChoice::Desired,
        },
        target_velocity: a.target_velocity,
        initial_offset: a.initial,
        noise: a.noise == OnOff::On,
        seed: a.seed,
        t_end: a.t_end,
        fs: a.fs,
    };
    if let Some(dir) = &a.plots {
        check_output_dir("--plots", dir).map_err(usage)?;
    }
    let run = simulate_ibvs(&spec).map_err(usage)?;
    if let Some(dir) = &a.plots {
        let path = crate::ibvs_plots::write_ibvs_figure(&run, dir).map_err(|e| {
            let dir = dir.display();
            ProgramError::Output(format!("cannot write figures into {dir}: {e}"))
        })?;
        if StderrPolicy::detect(a.quiet).shows_notes() {
            eprintln!("wrote {}", path.display());
        }
    }
    match a.format {
        IbvsFormat::Json => report(&format!(
            "{}\n",
            serde_json::to_string_pretty(&run.report).expect("a report serialises")
        )),
        IbvsFormat::Markdown => report(&report_markdown(&run.report)),
    }
}

/// The item if every item is the same.
fn common(items: impl IntoIterator<Item = String>) -> Option<String> {
    let v: Vec<String> = items.into_iter().collect();
    v.first().filter(|f| v.iter().all(|x| x == *f)).cloned()
}

/// The scenarios of `table1`: `--scenario` names, then `--scenario-file`s, with `--limits`;
/// with neither option both built-ins.
pub fn table_scenarios(a: &Table1Args) -> Result<Vec<ScenarioFile>, String> {
    let mut scenarios = Vec::new();
    for name in &a.scenario {
        scenarios.push(ScenarioFile::named(name.name()).map_err(|e| format!("--scenario: {e}"))?);
    }
    for path in &a.scenario_file {
        let p = path.display();
        scenarios.push(ScenarioFile::load(path).map_err(|e| format!("--scenario-file {p}: {e}"))?);
    }
    if scenarios.is_empty() {
        for name in ["constant", "varying"] {
            scenarios.push(ScenarioFile::named(name).map_err(|e| e.to_string())?);
        }
    }
    if let Some(l) = a.limits {
        scenarios = scenarios
            .into_iter()
            .map(|s| s.with_limits(l.b_max, l.w_max))
            .collect();
    }
    Ok(scenarios)
}

/// The summary line under the Markdown table, without its wall time: runs, configurations,
/// scenarios and seeds, the actuator and the timing.
fn table_summary_head(
    runs: usize,
    configurations: usize,
    scenarios: &[ScenarioFile],
    a: &Table1Args,
) -> String {
    let mode = match a.actuator {
        Some(m) => ActuatorMode::from(m).name().to_string(),
        None => common(
            scenarios
                .iter()
                .map(|s| s.plant.actuator.mode.name().into()),
        )
        .unwrap_or_else(|| "per scenario".into()),
    };
    let timing = common(scenarios.iter().map(|s| {
        let r = &s.run;
        format!(
            "{} s at {} Hz each; metrics over the last {} s",
            r.t_end, r.fs, r.window
        )
    }))
    .unwrap_or_else(|| "timing per scenario".into());
    format!(
        "{runs} runs ({configurations} configurations x {} scenarios x {} seeds), actuator {mode}, {timing}",
        scenarios.len(),
        a.seeds,
    )
}

/// The `table1` program: every configuration on every scenario and seed, as Markdown or JSON,
/// and the figures of seed 1; with `--shard K/N` one shard's runs as JSON lines, with
/// `--merge FILE...` the table from the shards' lines ([`crate::shard`]).
pub fn table1(a: &Table1Args) -> Result<(), ProgramError> {
    if !a.merge.is_empty() {
        return table1_merge(a);
    }
    let scenarios = table_scenarios(a).map_err(usage)?;
    let gains = match &a.gains_file {
        Some(path) => GainsFile::load(path)
            .map_err(|e| usage(format!("--gains-file {}: {e}", path.display())))?,
        None => GainsFile::default(),
    };
    if let Some(dir) = &a.plots {
        check_output_dir("--plots", dir).map_err(usage)?;
    }
    let available = std::thread::available_parallelism().map_or(1, |n| n.get());
    let requested = a
        .jobs
        .map_or(available, |j| usize::try_from(j).unwrap_or(usize::MAX));
    let designs = Design::all();
    let seeds: Vec<u64> = (1..=a.seeds).collect();
    let actuator = a.actuator.map(ActuatorMode::from);
    // The figures read seed 1's traces (write_table_figures below); no other output reads one.
    let campaign = Campaign::new(&designs, &scenarios, &seeds, actuator, &gains)
        .with_traces_of_seed(a.plots.as_ref().map(|_| 1));
    let head = table_summary_head(campaign.len(), designs.len(), &scenarios, a);
    let shard = a.shard.unwrap_or(ShardSpec::whole());
    let selected = (0..campaign.len()).filter(|&i| shard.holds(i)).count();
    let jobs = requested.min(selected).max(1);
    let size = CampaignSize {
        designs: designs.len(),
        scenarios: scenarios.len(),
        seeds: seeds.len(),
        jobs,
        shard: a.shard.map(|s| (s, selected)),
    };
    let policy = StderrPolicy::detect(a.quiet);
    if policy.shows_progress() {
        eprintln!("{size}");
    }
    let progress = Progress::on_stderr(selected, policy);
    let started = Instant::now();
    let runs = campaign.run_observed(|i| shard.holds(i), jobs, || progress.inc());
    progress.finish();
    let runs = runs.map_err(usage)?;
    let wall = started.elapsed().as_secs_f64();
    if a.shard.is_some() {
        let id = campaign.fingerprint();
        let mut out = String::new();
        for (index, run) in runs {
            let (design, scenario, paper) = campaign.row_of(index);
            let line = ShardLine {
                campaign: id.clone(),
                runs: campaign.len(),
                seeds: campaign.seeds(),
                shards: shard.count,
                shard: shard.index,
                summary: head.clone(),
                index,
                design,
                scenario,
                paper,
                run,
            };
            out.push_str(&serde_json::to_string(&line).map_err(usage)?);
            out.push('\n');
        }
        report(&out)?;
        if policy.shows_notes() {
            eprintln!(
                "shard {shard}: {selected} of {} runs in {wall:.2} s on {jobs} jobs",
                campaign.len()
            );
        }
        return Ok(());
    }
    let rows = campaign.rows(runs.into_iter().map(|(_, r)| r));
    if let Some(dir) = &a.plots {
        let written = write_table_figures(&rows, 1, dir)
            .map_err(|e| usage(format!("--plots {}: {e}", dir.display())))?;
        if policy.shows_notes() {
            eprintln!("wrote {} figures into {}", written.len(), dir.display());
        }
    }
    match a.format {
        TableFormat::Json => report(&format!(
            "{}\n",
            serde_json::to_string_pretty(&rows).map_err(usage)?
        )),
        TableFormat::Markdown => report(&format!(
            "{}\n{head}; wall time {wall:.2} s on {jobs} jobs.\n",
            markdown(&rows)
        )),
    }
}

/// `table1 --merge FILE...`: the table from the shards' JSON lines, as the unsharded run prints
/// it; the Markdown summary says how many shards were merged instead of the wall time.
fn table1_merge(a: &Table1Args) -> Result<(), ProgramError> {
    let merged = merge_files(&a.merge).map_err(|e| usage(format!("--merge: {e}")))?;
    match a.format {
        TableFormat::Json => report(&format!(
            "{}\n",
            serde_json::to_string_pretty(&merged.rows).map_err(usage)?
        )),
        TableFormat::Markdown => report(&format!(
            "{}\n{}; merged from {} shards.\n",
            markdown(&merged.rows),
            merged.summary,
            merged.shards
        )),
    }
}
