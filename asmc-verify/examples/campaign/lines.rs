//! Sharding and merging of a campaign's results: `--shard K/N` keeps the items `i` with
//! `i % N == K` and prints one [`ShardLine`] per item; `--merge FILE...` reads the lines of all
//! shards and gives back the result lines in index order, refusing lines of another campaign,
//! of another split, an item given twice or an item no file holds, with the file and line.
//!
//! A shard line carries its item's result line as a string, verbatim: the merge prints exactly
//! the text the unsharded run prints, and both compute the summary from those texts.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Shard `index` of `count` (`--shard K/N`, `0 <= K < N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardSpec {
    /// `K`, from 0 (`SLURM_ARRAY_TASK_ID` with `--array=0-(N-1)`, `JOB_COMPLETION_INDEX`).
    pub index: usize,
    /// `N >= 1`.
    pub count: usize,
}

impl ShardSpec {
    /// Whether item `i` belongs to this shard (`i % N == K`).
    pub fn holds(&self, i: usize) -> bool {
        i % self.count == self.index
    }
}

impl FromStr for ShardSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("expected K/N with 0 <= K < N (shards count from 0), got `{s}`");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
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
}

/// One item of a sharded campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardLine<S> {
    /// The campaign's fingerprint: FNV-1a of its settings' JSON and the crate's version.
    pub campaign: String,
    /// Everything the items depend on.
    pub settings: S,
    /// Items in the campaign.
    pub items: usize,
    /// `N`.
    pub shards: usize,
    /// `K`.
    pub shard: usize,
    /// The item's index.
    pub index: usize,
    /// The item's result line, as the unsharded run prints it.
    pub line: String,
}

/// The campaign fingerprint of `settings` (FNV-1a, 16 hex digits; the same on every machine).
pub fn fingerprint<S: Serialize>(settings: &S) -> String {
    // The algorithms' own version as well as the crate's: the falsifier's search changed at
    // 0.1.0 (its restart rule), so shards of the old search must not merge with the new.
    let canonical = format!(
        "asmc-verify {} search {} {}",
        env!("CARGO_PKG_VERSION"),
        asmc_verify::falsify::SEARCH_VERSION,
        serde_json::to_string(settings).expect("settings serialize")
    );
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in canonical.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Where a line came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file.
    pub path: PathBuf,
    /// The line, from 1.
    pub line: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.path.display(), self.line)
    }
}

/// Why shard files could not be merged (each names the file and line).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MergeError {
    /// A file could not be read.
    Read(PathBuf, String),
    /// Not a shard line of this kind of campaign, or inconsistent in itself.
    Malformed(Location, String),
    /// A line of another campaign than the first line's.
    Foreign {
        at: Location,
        campaign: String,
        first: Location,
        expected: String,
    },
    /// A line of another split (`N`).
    MixedSplits {
        at: Location,
        shards: usize,
        first: Location,
        expected: usize,
    },
    /// An item given twice.
    Duplicate {
        index: usize,
        first: Location,
        again: Location,
    },
    /// Items no file holds.
    Missing {
        missing: usize,
        items: usize,
        first: Vec<usize>,
        shards: Vec<usize>,
        count: usize,
    },
    /// No file held a line.
    Empty,
}

impl fmt::Display for MergeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let list = |v: &[usize]| {
            v.iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            MergeError::Read(path, e) => {
                write!(f, "cannot read shard file {}: {e}", path.display())
            }
            MergeError::Malformed(at, e) => write!(f, "{at}: not a shard line: {e}"),
            MergeError::Foreign {
                at,
                campaign,
                first,
                expected,
            } => write!(
                f,
                "{at}: foreign shard: campaign {campaign}, but {first} is of campaign {expected} \
                 (every shard must be run with the same options and build)"
            ),
            MergeError::MixedSplits {
                at,
                shards,
                first,
                expected,
            } => write!(
                f,
                "{at}: shard of a split into N = {shards}, but {first} is of N = {expected}"
            ),
            MergeError::Duplicate {
                index,
                first,
                again,
            } => write!(
                f,
                "duplicate item {index}: in {first} and again in {again} (a shard given twice?)"
            ),
            MergeError::Missing {
                missing,
                items,
                first,
                shards,
                count,
            } => {
                let shards: Vec<String> = shards.iter().map(|k| format!("{k}/{count}")).collect();
                write!(
                    f,
                    "missing items: {missing} of {items} are in no file (indices {}{}), of shards {}",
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

/// The merged campaign: its settings and every item's result line, in index order.
#[derive(Debug, Clone)]
pub struct Merged<S> {
    /// The settings every line carries.
    pub settings: S,
    /// The result lines, item 0 first.
    pub lines: Vec<String>,
}

/// Merges the shard lines of `files` (`(path, contents)`, in any order).
pub fn merge_texts<'a, S>(
    files: impl IntoIterator<Item = (&'a Path, &'a str)>,
) -> Result<Merged<S>, MergeError>
where
    S: Serialize + for<'de> Deserialize<'de> + Clone,
{
    let mut first: Option<(Location, ShardLine<S>)> = None;
    let mut by_index: BTreeMap<usize, (Location, String)> = BTreeMap::new();
    for (path, text) in files {
        for (n, raw) in text.lines().enumerate() {
            if raw.trim().is_empty() {
                continue;
            }
            let at = Location {
                path: path.to_path_buf(),
                line: n + 1,
            };
            let line: ShardLine<S> = serde_json::from_str(raw)
                .map_err(|e| MergeError::Malformed(at.clone(), e.to_string()))?;
            if line.campaign != fingerprint(&line.settings) {
                return Err(MergeError::Malformed(
                    at,
                    format!(
                        "campaign {} is not the fingerprint of its settings ({}): of another build?",
                        line.campaign,
                        fingerprint(&line.settings)
                    ),
                ));
            }
            if line.index >= line.items
                || line.shards == 0
                || line.shard >= line.shards
                || line.index % line.shards != line.shard
            {
                return Err(MergeError::Malformed(
                    at,
                    format!(
                        "index = {} in shard {}/{} of {} items: must be that shard's (index % N = K, index < items)",
                        line.index, line.shard, line.shards, line.items
                    ),
                ));
            }
            match &first {
                None => first = Some((at.clone(), line.clone())),
                Some((f, l)) => {
                    if l.campaign != line.campaign || l.items != line.items {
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
            by_index.insert(line.index, (at, line.line));
        }
    }
    let (_, head) = first.ok_or(MergeError::Empty)?;
    let missing: Vec<usize> = (0..head.items)
        .filter(|i| !by_index.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let mut shards: Vec<usize> = missing.iter().map(|i| i % head.shards).collect();
        shards.sort_unstable();
        shards.dedup();
        return Err(MergeError::Missing {
            missing: missing.len(),
            items: head.items,
            first: missing.iter().copied().take(10).collect(),
            shards,
            count: head.shards,
        });
    }
    Ok(Merged {
        settings: head.settings,
        lines: by_index.into_values().map(|(_, l)| l).collect(),
    })
}

/// Reads and merges shard files; see [`merge_texts`].
pub fn merge_files<S>(paths: &[PathBuf]) -> Result<Merged<S>, MergeError>
where
    S: Serialize + for<'de> Deserialize<'de> + Clone,
{
    let texts: Vec<String> = paths
        .iter()
        .map(|p| std::fs::read_to_string(p).map_err(|e| MergeError::Read(p.clone(), e.to_string())))
        .collect::<Result<_, _>>()?;
    merge_texts(
        paths
            .iter()
            .map(PathBuf::as_path)
            .zip(texts.iter().map(String::as_str)),
    )
}

/// Runs `job(i)` for the `items` indices on `threads` std threads and returns the results in
/// index order: the output does not depend on the thread count.
pub fn parallel<R: Send>(
    items: &[usize],
    threads: usize,
    job: impl Fn(usize) -> R + Sync,
) -> Vec<R> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads.clamp(1, items.len().max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= items.len() {
                    break;
                }
                let r = job(items[k]);
                out.lock().unwrap()[k] = Some(r);
            });
        }
    });
    out.into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect()
}
