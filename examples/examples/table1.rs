//! The Table 1 reproduction: `cargo run --release --example table1 -- ARGS`.
//!
//! ```text
//! --seeds N             noise seeds per configuration (default 5: seeds 1..=N)
//! --jobs N              parallel runs (default: available cores); results do not depend on it
//! --actuator lag|gain|lag+beta  actuator model (default lag)
//! --format markdown|json        output (default markdown)
//! ```

use asmc_examples::cli::Args;
use asmc_examples::table::{markdown, run_table};
use asmc_examples::Design;
use asmc_plants::formation::{ActuatorMode, Scenario};
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str =
    "usage: table1 [--seeds N] [--jobs N] [--actuator lag|gain|lag+beta] [--format markdown|json]";

fn main() -> ExitCode {
    let run = || -> Result<(), String> {
        let a = Args::parse(std::env::args().skip(1), &[])?;
        a.only(&["seeds", "jobs", "actuator", "format"])?;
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
        let actuator: ActuatorMode = a
            .get("actuator")
            .unwrap_or("lag")
            .parse()
            .map_err(|e| format!("--actuator: {e}"))?;
        let json = match a.get("format").unwrap_or("markdown") {
            "json" => true,
            "markdown" => false,
            s => return Err(format!("--format: expected markdown or json, got `{s}`")),
        };
        let seeds: Vec<u64> = (1..=n_seeds).collect();
        let started = Instant::now();
        let rows = run_table(
            &Design::all(),
            &[Scenario::Constant, Scenario::Varying],
            &seeds,
            actuator,
            jobs,
        );
        let wall = started.elapsed().as_secs_f64();
        if json {
            println!(
                "{}",
                serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?
            );
        } else {
            println!("{}", markdown(&rows));
            println!(
                "{} runs ({} configurations x 2 scenarios x {} seeds), actuator {}, 120 s at 30 Hz each; metrics over the last 20 s; wall time {:.2} s on {} jobs.",
                rows.iter().map(|r| r.runs.len()).sum::<usize>(),
                rows.len() / 2,
                n_seeds,
                actuator.name(),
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
