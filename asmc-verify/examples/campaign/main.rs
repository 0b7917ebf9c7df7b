//! Verification and falsification campaigns that shard deterministically (issue 11 item 7):
//!
//! ```text
//! campaign verify  [--law 9|21] [--cases 2000] [--seed S] [--rtol 1e-7] [--atol RTOL/100]
//!                  [--record-dt 0.02] [--max-step RECORD_DT] [--points dense|segments]
//!                  [--threads T] [--shard K/N | --merge FILE...]
//! campaign falsify [--family narrow_barrier|strong_leakage|slow_sampling]
//!                  [--method falsifier|random] [--searches 50] [--seed 0] [--budget 300]
//!                  [--threads T] [--shard K/N | --merge FILE...]
//! campaign compare REFERENCE OTHER      # two `verify` outputs of the same cases
//! ```
//!
//! `verify` draws cases as `tests/theorem1.rs` (law (9), Theorem 1) or `tests/theorem2.rs`
//! (law (21), Theorem 2) draw them with `PROPTEST_RNG_SEED=S`, checks every claim of the
//! theorem's certificate, the box and the horizon on each (Dopri5 at `--rtol`/`--atol`, claims
//! every `--record-dt`), and prints one JSON line per case (its index, verdict and every
//! claim's outcome and worst margin), then a summary line. `falsify` runs `--searches`
//! independent searches on a planted failure of `examples/falsify_bench` (search `i` with
//! seed `S + i`), one line per search (simulations to the first violation and its point),
//! then a summary line.
//!
//! `--shard K/N` runs only the items `i` with `i % N == K` and prints them as shard lines (the
//! campaign's fingerprint and settings, `K`, `N`, the index and the result line); `--merge
//! FILE...` (any order) prints exactly what the unsharded run prints, byte for byte, and
//! refuses, with status 2 and the file and line, a line of another campaign or split, an item
//! given twice or missing. The output does not depend on `--threads`. The wall time and the
//! cases per second go to stderr only. `compare` prints how far a run's worst margins are from
//! a reference run's of the same cases (e.g. at `--rtol 1e-11 --atol 1e-13`).
#[allow(dead_code)]
#[path = "../falsify_bench/planted.rs"]
mod planted;

mod falsify;
mod lines;
mod verify;

use asmc_verify::shard::ShardSpec;
use clap::{Args, Parser, Subcommand};
use lines::{merge_files, ShardLine};
use serde::{de::DeserializeOwned, Serialize};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Sharded verification and falsification campaigns (see the file's documentation).
#[derive(Debug, Parser)]
#[command(version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Theorem 1 / Theorem 2 checks over random admissible cases.
    Verify(VerifyArgs),
    /// Independent falsification searches on a planted failure.
    Falsify(FalsifyArgs),
    /// How far OTHER's worst margins are from REFERENCE's (two `verify` outputs).
    Compare {
        /// The reference run's output (e.g. at rtol 1e-11).
        reference: PathBuf,
        /// The run to compare.
        other: PathBuf,
    },
}

#[derive(Debug, Args)]
struct Sharding {
    /// Run shard K of N (the items i with i % N == K) and print shard lines.
    #[arg(long, value_name = "K/N", value_parser = clap::value_parser!(ShardSpec))]
    shard: Option<ShardSpec>,
    /// Merge shard files into the unsharded run's output.
    #[arg(long, value_name = "FILE", num_args = 1.., conflicts_with = "shard")]
    merge: Option<Vec<PathBuf>>,
    /// Worker threads, 1 to 1024 (the output does not depend on it); default: the available cores.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
    threads: Option<u16>,
}

#[derive(Debug, Args)]
struct VerifyArgs {
    /// 9 (Theorem 1) or 21 (Theorem 2).
    #[arg(long, default_value = "9", conflicts_with = "merge")]
    law: String,
    /// Cases.
    #[arg(long, default_value_t = 2000, conflicts_with = "merge")]
    cases: usize,
    /// The proptest RNG seed the cases are drawn with (as PROPTEST_RNG_SEED).
    #[arg(long, default_value_t = 20261212, conflicts_with = "merge")]
    seed: u64,
    /// Dopri5's relative tolerance.
    #[arg(long, default_value_t = 1e-7, conflicts_with = "merge")]
    rtol: f64,
    /// Dopri5's absolute tolerance; default rtol/100.
    #[arg(long, conflicts_with = "merge")]
    atol: Option<f64>,
    /// Spacing of the checked points (s).
    #[arg(long, default_value_t = 0.02, conflicts_with = "merge")]
    record_dt: f64,
    /// Dopri5's largest step (s); default: the spacing of the checked points.
    #[arg(long, conflicts_with = "merge")]
    max_step: Option<f64>,
    /// How the checked points are reached: dense (interpolated inside Dopri5's steps by its
    /// continuous extension) or segments (a step ends at each); default: CheckConfig::new's.
    #[arg(long, value_parser = ["dense", "segments"], conflicts_with = "merge")]
    points: Option<String>,
    #[command(flatten)]
    sharding: Sharding,
}

#[derive(Debug, Args)]
struct FalsifyArgs {
    /// The planted failure.
    #[arg(long, default_value = "narrow_barrier", conflicts_with = "merge")]
    family: String,
    /// falsifier (Nelder-Mead from the base case, then (1+1)-ES restarts) or random (uniform).
    #[arg(long, default_value = "falsifier", conflicts_with = "merge")]
    method: String,
    /// Independent searches (`--restarts`, the first name, is an alias).
    #[arg(
        long,
        alias = "restarts",
        default_value_t = 50,
        conflicts_with = "merge"
    )]
    searches: usize,
    /// Search i runs with seed SEED + i.
    #[arg(long, default_value_t = 0, conflicts_with = "merge")]
    seed: u64,
    /// Simulations per search.
    #[arg(long, default_value_t = 300, conflicts_with = "merge")]
    budget: usize,
    #[command(flatten)]
    sharding: Sharding,
}

/// Runs, shards or merges one campaign: `run(items, threads)` gives the result lines of the
/// items, `summary` the last line from all of them.
fn campaign<S: Serialize + DeserializeOwned + Clone + PartialEq>(
    what: &str,
    settings: Option<S>,
    items: impl Fn(&S) -> usize,
    sharding: &Sharding,
    run: impl Fn(&S, &[usize], usize) -> Result<Vec<String>, String>,
    summary: impl Fn(&S, &[String]) -> Result<String, String>,
) -> Result<String, String> {
    if let Some(files) = &sharding.merge {
        let merged = merge_files::<S>(files).map_err(|e| e.to_string())?;
        let last = summary(&merged.settings, &merged.lines)?;
        return Ok(merged.lines.join("\n") + "\n" + &last + "\n");
    }
    let s = settings.expect("settings unless merging");
    let n = items(&s);
    let threads = sharding.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let spec = sharding.shard.unwrap_or(ShardSpec::whole());
    let mine: Vec<usize> = (0..n).filter(|&i| spec.holds(i)).collect();
    let t = Instant::now();
    let lines = run(&s, &mine, threads)?;
    let secs = t.elapsed().as_secs_f64();
    eprintln!(
        "{what}: {} items in {secs:.2} s: {:.1} per second on {threads} thread(s)",
        mine.len(),
        mine.len() as f64 / secs.max(1e-9)
    );
    let mut out = String::new();
    if let Some(spec) = sharding.shard {
        let campaign = lines::fingerprint(&s);
        for (i, line) in mine.iter().zip(lines) {
            let l = ShardLine {
                campaign: campaign.clone(),
                settings: s.clone(),
                items: n,
                shards: spec.count,
                shard: spec.index,
                index: *i,
                line,
            };
            out += &serde_json::to_string(&l).expect("a shard line serializes");
            out.push('\n');
        }
    } else {
        let last = summary(&s, &lines)?;
        for l in &lines {
            out += l;
            out.push('\n');
        }
        out += &last;
        out.push('\n');
    }
    Ok(out)
}

/// `v / 100` as its decimal reads (`1e-7` gives `1e-9`, not `9.999999999999999e-10`).
fn hundredth(v: f64) -> f64 {
    let text = format!("{v:e}");
    let (mantissa, exponent) = text.split_once('e').expect("`{:e}` has an exponent");
    let exponent: i32 = exponent.parse().expect("an integer exponent");
    format!("{mantissa}e{}", exponent - 2)
        .parse()
        .unwrap_or(v / 100.0)
}

fn result_lines(path: &PathBuf) -> Result<Vec<String>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    match lines.pop() {
        Some(last) if last.starts_with("{\"summary\"") => Ok(lines),
        _ => Err(format!(
            "{}: not a campaign's output (no summary line at the end)",
            path.display()
        )),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let out = match &cli.command {
        Command::Verify(a) => {
            let merging = a.sharding.merge.is_some();
            let s = (!merging).then(|| verify::VerifySettings {
                law: a.law.clone(),
                cases: a.cases,
                seed: a.seed,
                rtol: a.rtol,
                atol: a.atol.unwrap_or_else(|| hundredth(a.rtol)),
                record_dt: a.record_dt,
                max_step: a.max_step.unwrap_or(a.record_dt),
                dense_output: a.points.as_deref().map_or_else(
                    || asmc_verify::check::CheckConfig::<f64, 2>::new(20.0, 0.1).dense_output,
                    |p| p == "dense",
                ),
            });
            let bad = s.as_ref().and_then(|s| {
                if !(s.rtol > 0.0 && s.atol > 0.0 && s.rtol.is_finite() && s.atol.is_finite()) {
                    Some(format!(
                        "--rtol {} --atol {}: must be finite and > 0",
                        s.rtol, s.atol
                    ))
                } else if !(s.record_dt > 0.0 && s.record_dt.is_finite()) {
                    Some(format!(
                        "--record-dt {}: must be finite and > 0",
                        s.record_dt
                    ))
                } else if !(s.max_step > 0.0 && s.max_step.is_finite()) {
                    Some(format!("--max-step {}: must be finite and > 0", s.max_step))
                } else {
                    None
                }
            });
            match bad {
                Some(e) => Err(e),
                None => campaign(
                    "verify",
                    s,
                    |s| s.cases,
                    &a.sharding,
                    verify::run,
                    verify::summary,
                ),
            }
        }
        Command::Falsify(a) => {
            let merging = a.sharding.merge.is_some();
            let s = (!merging).then(|| falsify::FalsifySettings {
                family: a.family.clone(),
                method: a.method.clone(),
                searches: a.searches,
                seed: a.seed,
                budget: a.budget,
            });
            campaign(
                "falsify",
                s,
                |s| s.searches,
                &a.sharding,
                falsify::run,
                falsify::summary,
            )
        }
        Command::Compare { reference, other } => result_lines(reference).and_then(|r| {
            result_lines(other).and_then(|o| verify::compare(&r, &o).map(|s| s + "\n"))
        }),
    };
    match out {
        Ok(text) => {
            let mut stdout = std::io::stdout().lock();
            if stdout.write_all(text.as_bytes()).is_err() {
                return ExitCode::from(1);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("campaign: {e}");
            ExitCode::from(2)
        }
    }
}
