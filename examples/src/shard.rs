//! Sharded campaigns: `table1 --shard K/N` runs the runs of the table whose index `i`
//! ([`crate::table::Campaign`]) has `i % N == K` (round-robin, `K` from 0, so that every shard
//! gets a share of the slow and the fast designs) and prints one [`ShardLine`] per run, as JSON
//! lines; `table1 --merge FILE...` reads the lines of all shards ([`merge_files`]) and prints
//! the table exactly as the unsharded run prints it. A line names its campaign by a fingerprint
//! of everything its runs depend on, so lines of another campaign, a run given twice or a run
//! no file holds are refused ([`MergeError`]) instead of merged.

use crate::designs::PaperEntry;
use crate::table::{rows_from_runs, Row};
use crate::RunResult;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Shard `index` of `count` (`--shard K/N`, `0 <= K < N`): the runs `i` with `i % N == K`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardSpec {
    /// `K`, from 0 (as `SLURM_ARRAY_TASK_ID` with `--array=0-(N-1)` and
    /// `JOB_COMPLETION_INDEX` count).
    pub index: usize,
    /// `N >= 1`, the number of shards.
    pub count: usize,
}

impl ShardSpec {
    /// Shard `index` of `count`; refused unless `count >= 1` and `index < count`.
    ///
    /// ```
    /// use asmc_examples::shard::ShardSpec;
    /// let s = ShardSpec::new(1, 4)?;
    /// assert!(s.holds(5) && !s.holds(4));
    /// assert!(ShardSpec::new(4, 4).is_err());
    /// # Ok::<(), String>(())
    /// ```
    pub fn new(index: usize, count: usize) -> Result<Self, String> {
        if count == 0 {
            return Err("N = 0 in --shard K/N: there must be at least one shard".into());
        }
        if index >= count {
            return Err(format!(
                "K = {index} in --shard K/N: must be < N = {count} (shards count from 0)"
            ));
        }
        Ok(Self { index, count })
    }

    /// Whether run `i` belongs to this shard (`i % N == K`).
    pub fn holds(&self, i: usize) -> bool {
        i % self.count == self.index
    }
}

impl FromStr for ShardSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("expected K/N with 0 <= K < N (shards count from 0), got `{s}`");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Self::new(k, n)
    }
}

impl fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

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

/// A stable 64-bit fingerprint (FNV-1a) of `canonical`, the JSON of everything a campaign's
/// runs depend on, as 16 hex digits. The same on every machine and build.
///
/// ```
/// assert_eq!(asmc_examples::shard::fingerprint(""), "cbf29ce484222325");
/// ```
pub fn fingerprint(canonical: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in canonical.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Where a line came from: file and line number (from 1).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The shard file.
    pub path: PathBuf,
    /// The line, from 1.
    pub line: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.path.display(), self.line)
    }
}

/// Why shard files could not be merged.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MergeError {
    /// A file could not be read.
    Read {
        /// The file.
        path: PathBuf,
        /// The system's message.
        error: String,
    },
    /// A line is not a [`ShardLine`], or contradicts itself (index out of range, or not of its
    /// shard).
    Malformed {
        /// The line.
        at: Location,
        /// What is wrong.
        error: String,
    },
    /// A line of another campaign (other options, files or gains) than the first line's.
    Foreign {
        /// The line.
        at: Location,
        /// Its campaign fingerprint.
        campaign: String,
        /// The first line read.
        first: Location,
        /// The first line's campaign fingerprint.
        expected: String,
    },
    /// A line of the same campaign split into another number of shards.
    MixedSplits {
        /// The line.
        at: Location,
        /// Its `N`.
        shards: usize,
        /// The first line read.
        first: Location,
        /// The first line's `N`.
        expected: usize,
    },
    /// A run given twice.
    Duplicate {
        /// The run's index.
        index: usize,
        /// Where it was first read.
        first: Location,
        /// Where it was read again.
        again: Location,
    },
    /// Runs no file holds.
    Missing {
        /// How many of the campaign's runs are missing.
        missing: usize,
        /// Runs in the campaign.
        runs: usize,
        /// The first missing indices (at most 10).
        first: Vec<usize>,
        /// The shards `K` they belong to.
        shards: Vec<usize>,
        /// `N`.
        count: usize,
    },
    /// No file held a line.
    Empty,
}

impl fmt::Display for MergeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MergeError::Read { path, error } => {
                write!(f, "cannot read shard file {}: {error}", path.display())
            }
            MergeError::Malformed { at, error } => write!(f, "{at}: not a shard line: {error}"),
            MergeError::Foreign {
                at,
                campaign,
                first,
                expected,
            } => write!(
                f,
                "{at}: foreign shard: campaign {campaign}, but {first} is of campaign {expected} \
                 (every shard must be run with the same options, files and build)"
            ),
            MergeError::MixedSplits {
                at,
                shards,
                first,
                expected,
            } => write!(
                f,
                "{at}: shard of a split into N = {shards}, but {first} is of N = {expected} \
                 (merge the shards of one split)"
            ),
            MergeError::Duplicate {
                index,
                first,
                again,
            } => write!(
                f,
                "duplicate run {index}: in {first} and again in {again} (a shard given twice?)"
            ),
            MergeError::Missing {
                missing,
                runs,
                first,
                shards,
                count,
            } => {
                let list = |v: &[usize]| {
                    v.iter()
                        .map(ToString::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let shards: Vec<String> = shards.iter().map(|k| format!("{k}/{count}")).collect();
                write!(
                    f,
                    "missing runs: {missing} of {runs} are in no file (indices {}{}), of shards {}",
                    list(first),
                    if *missing > first.len() { ", ..." } else { "" },
                    shards.join(", ")
                )
            }
            MergeError::Empty => write!(f, "no shard lines: the files are empty"),
        }
    }
}

impl std::error::Error for MergeError {}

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

/// Merges the lines of shard files, given as `(path, contents)`; see [`merge_files`].
pub fn merge_texts<'a>(
    files: impl IntoIterator<Item = (&'a Path, &'a str)>,
) -> Result<Merged, MergeError> {
    let mut first: Option<(Location, ShardLine)> = None;
    let mut by_index: BTreeMap<usize, (Location, ShardLine)> = BTreeMap::new();
    for (path, text) in files {
        for (n, raw) in text.lines().enumerate() {
            if raw.trim().is_empty() {
                continue;
            }
            let at = Location {
                path: path.to_path_buf(),
                line: n + 1,
            };
            let line: ShardLine = serde_json::from_str(raw).map_err(|e| MergeError::Malformed {
                at: at.clone(),
                error: e.to_string(),
            })?;
            check_line(&at, &line)?;
            match &first {
                None => first = Some((at.clone(), line.clone())),
                Some((f, l)) => {
                    if l.campaign != line.campaign || l.runs != line.runs || l.seeds != line.seeds {
                        return Err(MergeError::Foreign {
                            at,
                            campaign: line.campaign,
                            first: f.clone(),
                            expected: l.campaign.clone(),
                        });
                    }
                    if l.shards != line.shards {
                        return Err(MergeError::MixedSplits {
                            at,
                            shards: line.shards,
                            first: f.clone(),
                            expected: l.shards,
                        });
                    }
                }
            }
            if let Some((seen, _)) = by_index.get(&line.index) {
                return Err(MergeError::Duplicate {
                    index: line.index,
                    first: seen.clone(),
                    again: at,
                });
            }
            by_index.insert(line.index, (at, line));
        }
    }
    let (_, head) = first.ok_or(MergeError::Empty)?;
    let missing: Vec<usize> = (0..head.runs)
        .filter(|i| !by_index.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let mut shards: Vec<usize> = missing.iter().map(|i| i % head.shards).collect();
        shards.sort_unstable();
        shards.dedup();
        return Err(MergeError::Missing {
            missing: missing.len(),
            runs: head.runs,
            first: missing.iter().copied().take(10).collect(),
            shards,
            count: head.shards,
        });
    }
    let rows_of: BTreeMap<usize, (String, String, PaperEntry)> = by_index
        .iter()
        .filter(|(i, _)| *i % head.seeds == 0)
        .map(|(i, (_, l))| (*i, (l.design.clone(), l.scenario.clone(), l.paper)))
        .collect();
    let rows = rows_from_runs(
        head.seeds,
        by_index.into_iter().map(|(i, (_, l))| (i, l.run)),
        |i| rows_of[&i].clone(),
    );
    Ok(Merged {
        rows,
        summary: head.summary,
        shards: head.shards,
    })
}

/// A line's own consistency: `0 < seeds`, `index < runs`, `shard < shards` and
/// `index % shards == shard`.
fn check_line(at: &Location, l: &ShardLine) -> Result<(), MergeError> {
    let bad = |error: String| {
        Err(MergeError::Malformed {
            at: at.clone(),
            error,
        })
    };
    if l.seeds == 0 || !l.runs.is_multiple_of(l.seeds) {
        return bad(format!(
            "seeds = {}: must divide runs = {} and be > 0",
            l.seeds, l.runs
        ));
    }
    if l.index >= l.runs {
        return bad(format!("index = {}: must be < runs = {}", l.index, l.runs));
    }
    if l.shards == 0 || l.shard >= l.shards || l.index % l.shards != l.shard {
        return bad(format!(
            "index = {} in shard {}/{}: must be that shard's (index % N = K)",
            l.index, l.shard, l.shards
        ));
    }
    Ok(())
}

/// Reads shard files and merges their lines: every run of one campaign exactly once, split
/// into one number of shards; the rows as the unsharded run has them.
pub fn merge_files(paths: &[PathBuf]) -> Result<Merged, MergeError> {
    let texts: Vec<String> = paths
        .iter()
        .map(|p| {
            std::fs::read_to_string(p).map_err(|e| MergeError::Read {
                path: p.clone(),
                error: e.to_string(),
            })
        })
        .collect::<Result<_, _>>()?;
    merge_texts(
        paths
            .iter()
            .map(PathBuf::as_path)
            .zip(texts.iter().map(String::as_str)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_specs_parse_and_reject() {
        assert_eq!("0/1".parse(), Ok(ShardSpec { index: 0, count: 1 }));
        assert_eq!(" 2 / 3 ".parse(), Ok(ShardSpec { index: 2, count: 3 }));
        for bad in ["3/3", "0/0", "1", "a/2", "-1/2", "1/2/3", ""] {
            assert!(bad.parse::<ShardSpec>().is_err(), "{bad}");
        }
        let s = ShardSpec::new(2, 3).unwrap();
        assert_eq!(
            (0..9).filter(|&i| s.holds(i)).collect::<Vec<_>>(),
            [2, 5, 8]
        );
        assert_eq!(s.to_string(), "2/3");
    }

    #[test]
    fn fnv1a_matches_its_reference_values() {
        assert_eq!(fingerprint("a"), "af63dc4c8601ec8c");
        assert_eq!(fingerprint("foobar"), "85944171f73967e8");
    }

    #[test]
    fn empty_and_malformed_input_is_refused() {
        let p = Path::new("s0.jsonl");
        assert_eq!(merge_texts([(p, "\n")]).unwrap_err(), MergeError::Empty);
        let e = merge_texts([(p, "\n{\"campaign\": 1}\n")]).unwrap_err();
        assert!(
            matches!(&e, MergeError::Malformed { at, .. } if at.line == 2),
            "{e}"
        );
        assert!(
            e.to_string().starts_with("s0.jsonl:2: not a shard line"),
            "{e}"
        );
    }
}
