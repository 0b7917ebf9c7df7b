//! Sharded campaigns: `table1 --shard K/N` runs the runs of the table whose index `i`
//! ([`crate::table::Campaign`]) has `i % N == K` (round-robin, `K` from 0, so that every shard
//! gets a share of the slow and the fast designs) and prints one [`ShardLine`] per run, as JSON
//! lines; `table1 --merge FILE...` reads the lines of all shards ([`merge_files`]) and prints
//! the table exactly as the unsharded run prints it. A line names its campaign by a fingerprint
//! of everything its runs depend on, so lines of another campaign, a run given twice or a run
//! no file holds are refused ([`MergeError`]) instead of merged. The splitting and the merge's
//! checks are [`asmc_verify::shard`]'s, shared with the `campaign` program; the line and the
//! table made from the merged lines are this module's.

use crate::designs::PaperEntry;
use crate::table::{rows_from_runs, Row};
use crate::RunResult;
pub use asmc_verify::shard::{fingerprint, Location, MergeError, ShardSpec};
use asmc_verify::shard::{merge_files as merge_lines, ShardedLine};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// One run of a sharded campaign: a line of `table1 --shard K/N`'s output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardLine {
    /// The campaign's fingerprint ([`fingerprint`]): equal for every shard of one campaign.
    pub campaign: String,
    /// Runs in the campaign.
    pub runs: usize,
    /// Runs per row (seeds).
    pub seeds: usize,
    /// `N` of `--shard K/N`.
    pub shards: usize,
    /// `K` of `--shard K/N`.
    pub shard: usize,
    /// The table's summary line without its wall time.
    pub summary: String,
    /// The run's index in the campaign.
    pub index: usize,
    /// The row's design label.
    pub design: String,
    /// The row's scenario.
    pub scenario: String,
    /// The paper's values of the row.
    pub paper: PaperEntry,
    /// The run (without its trace).
    pub run: RunResult,
}

impl ShardedLine for ShardLine {
    const ITEM: &'static str = "run";
    fn campaign(&self) -> &str {
        &self.campaign
    }
    fn items(&self) -> usize {
        self.runs
    }
    fn shards(&self) -> usize {
        self.shards
    }
    fn shard(&self) -> usize {
        self.shard
    }
    fn index(&self) -> usize {
        self.index
    }
    /// `0 < seeds` and `seeds` divides `runs` (a row is `seeds` consecutive runs).
    fn check(&self) -> Result<(), String> {
        if self.seeds == 0 || !self.runs.is_multiple_of(self.seeds) {
            return Err(format!(
                "seeds = {}: must divide runs = {} and be > 0",
                self.seeds, self.runs
            ));
        }
        Ok(())
    }
    /// The same fingerprint, number of runs and seeds per row.
    fn same_campaign(&self, first: &Self) -> bool {
        self.campaign == first.campaign && self.runs == first.runs && self.seeds == first.seeds
    }
}

/// The merged table.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The rows, as the unsharded run has them.
    pub rows: Vec<Row>,
    /// The summary line without its wall time.
    pub summary: String,
    /// `N`, the number of shards.
    pub shards: usize,
}

/// Reads shard files and merges their lines: every run of one campaign exactly once, split
/// into one number of shards; the rows as the unsharded run has them.
pub fn merge_files(paths: &[PathBuf]) -> Result<Merged, MergeError> {
    let merged = merge_lines::<ShardLine>(paths)?;
    let head = merged.lines[0].clone();
    let rows_of: BTreeMap<usize, (String, String, PaperEntry)> = merged
        .lines
        .iter()
        .filter(|l| l.index % head.seeds == 0)
        .map(|l| (l.index, (l.design.clone(), l.scenario.clone(), l.paper)))
        .collect();
    let rows = rows_from_runs(
        head.seeds,
        merged.lines.into_iter().map(|l| (l.index, l.run)),
        |i| rows_of[&i].clone(),
    );
    Ok(Merged {
        rows,
        summary: head.summary,
        shards: merged.shards,
    })
}
