//! The Table 1 reproduction: `cargo run --release --example table1 -- ARGS`.
//!
//! ```text
//! --seeds N             noise seeds per configuration (default 5: seeds 1..=N)
//! --jobs N              parallel runs (default: available cores); results do not depend on it
//! --actuator lag|gain|lag+beta  actuator model (default: each scenario's, lag)
//! --scenario NAME       a built-in scenario, constant or varying (repeatable)
//! --scenario-file FILE  a scenario file (repeatable, after the built-ins); with neither: constant, varying
//! --gains-file FILE     gains file (e.g. examples/gains/paper.json)
//! --limits B,W          velocity limits of the follower's drive (m/s, rad/s); default none
//! --plots DIR           write the figure (SVG) of seed 1 of every configuration and scenario
//! --format markdown|json        output (default markdown)
//! ```

use asmc_examples::cli::Args;
use asmc_examples::scenario::{GainsFile, ScenarioFile};
use asmc_examples::table::{markdown, run_table_files, write_table_figures};
use asmc_examples::Design;
use asmc_plants::formation::ActuatorMode;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage: table1 [--seeds N] [--jobs N] [--actuator lag|gain|lag+beta] \
[--scenario constant|varying]... [--scenario-file FILE]... [--gains-file FILE] [--limits B,W] [--plots DIR] [--format markdown|json]";

/// The item if every item is the same.
fn common(items: impl IntoIterator<Item = String>) -> Option<String> {
    let v: Vec<String> = items.into_iter().collect();
    v.first().filter(|f| v.iter().all(|x| x == *f)).cloned()
}

fn main() -> ExitCode {
    let run = || -> Result<(), String> {
        let a = Args::parse(std::env::args().skip(1), &[])?;
        a.only(&[
            "seeds",
            "jobs",
            "actuator",
            "scenario",
            "scenario-file",
            "gains-file",
            "limits",
            "plots",
            "format",
        ])?;
        let n_seeds: u64 = a.parse_or("seeds", 5)?;
        if n_seeds == 0 {
            return Err("--seeds must be at least 1".into());
        }
        let default_jobs = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        let jobs: usize = a.parse_or("jobs", default_jobs)?;
        if jobs == 0 {
            return Err("--jobs must be at least 1".into());
        }
        let actuator: Option<ActuatorMode> = a
            .get("actuator")
            .map(|m| m.parse().map_err(|e| format!("--actuator: {e}")))
            .transpose()?;
        let mut scenarios = Vec::new();
        for name in a.all("scenario") {
            scenarios.push(ScenarioFile::named(name).map_err(|e| format!("--scenario: {e}"))?);
        }
        for path in a.all("scenario-file") {
            scenarios.push(
                ScenarioFile::load(path).map_err(|e| format!("--scenario-file {path}: {e}"))?,
            );
        }
        if scenarios.is_empty() {
            for name in ["constant", "varying"] {
                scenarios.push(ScenarioFile::named(name).map_err(|e| e.to_string())?);
            }
        }
        let gains = match a.get("gains-file") {
            Some(path) => GainsFile::load(path).map_err(|e| format!("--gains-file {path}: {e}"))?,
            None => GainsFile::default(),
        };
        let json = match a.get("format").unwrap_or("markdown") {
            "json" => true,
            "markdown" => false,
            s => return Err(format!("--format: expected markdown or json, got `{s}`")),
        };
        if let Some(l) = a.get("limits") {
            let (b, w) = asmc_examples::cli::parse_limits(l)?;
            scenarios = scenarios.into_iter().map(|s| s.with_limits(b, w)).collect();
        }
        let seeds: Vec<u64> = (1..=n_seeds).collect();
        let started = Instant::now();
        let rows = run_table_files(&Design::all(), &scenarios, &seeds, actuator, &gains, jobs)
            .map_err(|e| e.to_string())?;
        let wall = started.elapsed().as_secs_f64();
        if let Some(dir) = a.get("plots") {
            let written = write_table_figures(&rows, 1, Path::new(dir))
                .map_err(|e| format!("--plots {dir}: {e}"))?;
            eprintln!("wrote {} figures into {dir}", written.len());
        }
        if json {
            println!(
                "{}",
                serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?
            );
        } else {
            println!("{}", markdown(&rows));
            let mode = match actuator {
                Some(m) => m.name().to_string(),
                None => common(
                    scenarios
                        .iter()
                        .map(|s| s.plant.actuator.mode.name().into()),
                )
                .unwrap_or_else(|| "per scenario".into()),
            };
            let timing = common(scenarios.iter().map(|s| {
                format!(
                    "{} s at {} Hz each; metrics over the last {} s",
                    s.run.t_end, s.run.fs, s.run.window
                )
            }))
            .unwrap_or_else(|| "timing per scenario".into());
            println!(
                "{} runs ({} configurations x {} scenarios x {} seeds), actuator {}, {}; wall time {:.2} s on {} jobs.",
                rows.iter().map(|r| r.runs.len()).sum::<usize>(),
                rows.len() / scenarios.len(),
                scenarios.len(),
                n_seeds,
                mode,
                timing,
                wall,
                jobs
            );
        }
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}\n{USAGE}");
            ExitCode::from(2)
        }
    }
}
