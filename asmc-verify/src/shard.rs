//! Deterministic sharding of a campaign and the merge of its shards, shared by every sharded
//! program (`asmc table1 --shard`, the `campaign` example's `verify` and `falsify`, the tuning
//! table's script through `asmc table1`'s lines).
//!
//! `--shard K/N` keeps the items `i` with `i % N == K` (round-robin, so every shard gets a share
//! of the slow and the fast items) and prints one JSON line per item; the merge reads the lines
//! of all shards, in any order, and gives them back in index order, refusing a line of another
//! campaign (by its fingerprint), of another split, an item given twice or an item no file
//! holds, each with the file and line ([`MergeError`]). A program's line type says how it names
//! its campaign and items ([`ShardedLine`]); what it prints from the merged lines is its own.

use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Shard `index` of `count` (`--shard K/N`, `0 <= K < N`): the items `i` with `i % N == K`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardSpec {
    /// `K`, from 0 (as `SLURM_ARRAY_TASK_ID` with `--array=0-(N-1)` and Kubernetes'
    /// `JOB_COMPLETION_INDEX` count).
    pub index: usize,
    /// `N >= 1`, the number of shards.
    pub count: usize,
}

impl ShardSpec {
    /// Shard `index` of `count`; refused unless `count >= 1` and `index < count`.
    ///
    /// ```
    /// use asmc_verify::shard::ShardSpec;
    /// let s = ShardSpec::new(1, 4)?;
    /// assert!(s.holds(5) && !s.holds(4));
    /// assert!(ShardSpec::new(4, 4).is_err());
    /// assert_eq!("1/4".parse::<ShardSpec>()?, s);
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

    /// The whole campaign as one shard (`0/1`).
    pub fn whole() -> Self {
        Self { index: 0, count: 1 }
    }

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

/// A stable 64-bit fingerprint (FNV-1a) of `canonical`, the text of everything a campaign's
/// items depend on, as 16 hex digits: the same on every machine and build.
///
/// ```
/// assert_eq!(asmc_verify::shard::fingerprint(""), "cbf29ce484222325");
/// ```
pub fn fingerprint(canonical: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in canonical.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One item's line of a sharded campaign, as a program defines it.
pub trait ShardedLine: DeserializeOwned + Clone {
    /// What an item is called in messages (`"run"`, `"item"`).
    const ITEM: &'static str;
    /// The campaign's fingerprint ([`fingerprint`]): equal for every shard of one campaign.
    fn campaign(&self) -> &str;
    /// Items in the campaign.
    fn items(&self) -> usize;
    /// `N` of `--shard K/N`.
    fn shards(&self) -> usize;
    /// `K` of `--shard K/N`.
    fn shard(&self) -> usize;
    /// The item's index in the campaign.
    fn index(&self) -> usize;
    /// The line's own consistency beyond its index and shard (checked by the merge for every
    /// line): `Err` says what is wrong. The default finds nothing.
    fn check(&self) -> Result<(), String> {
        Ok(())
    }
    /// Whether this line is of the campaign of `first`, the first line read. The default: the
    /// same fingerprint and number of items.
    fn same_campaign(&self, first: &Self) -> bool {
        self.campaign() == first.campaign() && self.items() == first.items()
    }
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
    /// A line is not a line of this kind of campaign, or contradicts itself (index out of range,
    /// or not of its shard, or the line type's own [`ShardedLine::check`]).
    Malformed {
        /// The line.
        at: Location,
        /// What is wrong.
        error: String,
    },
    /// A line of another campaign (other options, inputs or version) than the first line's.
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
    /// An item given twice.
    Duplicate {
        /// What an item is called ([`ShardedLine::ITEM`]).
        item: &'static str,
        /// The item's index.
        index: usize,
        /// Where it was first read.
        first: Location,
        /// Where it was read again.
        again: Location,
    },
    /// Items no file holds.
    Missing {
        /// What an item is called ([`ShardedLine::ITEM`]).
        item: &'static str,
        /// How many of the campaign's items are missing.
        missing: usize,
        /// Items in the campaign.
        items: usize,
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
                 (every shard must be run with the same options, inputs and version)"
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
                item,
                index,
                first,
                again,
            } => write!(
                f,
                "duplicate {item} {index}: in {first} and again in {again} (a shard given twice?)"
            ),
            MergeError::Missing {
                item,
                missing,
                items,
                first,
                shards,
                count,
            } => {
                let list: Vec<String> = first.iter().map(ToString::to_string).collect();
                let shards: Vec<String> = shards.iter().map(|k| format!("{k}/{count}")).collect();
                write!(
                    f,
                    "missing {item}s: {missing} of {items} are in no file (indices {}{}), of shards {}",
                    list.join(", "),
                    if *missing > first.len() { ", ..." } else { "" },
                    shards.join(", ")
                )
            }
            MergeError::Empty => write!(f, "no shard lines: the files are empty"),
        }
    }
}

impl std::error::Error for MergeError {}

/// Every line of one campaign, item 0 first.
#[derive(Debug, Clone)]
pub struct Merged<L> {
    /// The lines in index order: `lines[i].index() == i`.
    pub lines: Vec<L>,
    /// `N`, the number of shards merged.
    pub shards: usize,
}

/// The index and shard of `l` against its own counts.
fn check_place<L: ShardedLine>(l: &L) -> Result<(), String> {
    let (i, n, k, count) = (l.index(), l.items(), l.shard(), l.shards());
    if i >= n {
        return Err(format!(
            "index = {i}: must be < {n}, the campaign's {}s",
            L::ITEM
        ));
    }
    if count == 0 || k >= count || i % count != k {
        return Err(format!(
            "index = {i} in shard {k}/{count}: must be that shard's (index % N = K)"
        ));
    }
    Ok(())
}

/// Merges the lines of shard files, given as `(path, contents)` in any order: every item of one
/// campaign exactly once, of one split. Blank lines are skipped.
pub fn merge_texts<'a, L: ShardedLine>(
    files: impl IntoIterator<Item = (&'a Path, &'a str)>,
) -> Result<Merged<L>, MergeError> {
    let mut first: Option<(Location, L)> = None;
    let mut by_index: BTreeMap<usize, (Location, L)> = BTreeMap::new();
    for (path, text) in files {
        for (n, raw) in text.lines().enumerate() {
            if raw.trim().is_empty() {
                continue;
            }
            let at = Location {
                path: path.to_path_buf(),
                line: n + 1,
            };
            let malformed = |error: String| MergeError::Malformed {
                at: at.clone(),
                error,
            };
            let line: L = serde_json::from_str(raw).map_err(|e| malformed(e.to_string()))?;
            check_place(&line).map_err(malformed)?;
            line.check().map_err(malformed)?;
            if let Some((f, head)) = &first {
                if !line.same_campaign(head) {
                    return Err(MergeError::Foreign {
                        at,
                        campaign: line.campaign().to_string(),
                        first: f.clone(),
                        expected: head.campaign().to_string(),
                    });
                }
                if line.shards() != head.shards() {
                    return Err(MergeError::MixedSplits {
                        at,
                        shards: line.shards(),
                        first: f.clone(),
                        expected: head.shards(),
                    });
                }
            }
            if let Some((seen, _)) = by_index.get(&line.index()) {
                return Err(MergeError::Duplicate {
                    item: L::ITEM,
                    index: line.index(),
                    first: seen.clone(),
                    again: at,
                });
            }
            if first.is_none() {
                first = Some((at.clone(), line.clone()));
            }
            by_index.insert(line.index(), (at, line));
        }
    }
    let (_, head) = first.ok_or(MergeError::Empty)?;
    let (items, count) = (head.items(), head.shards());
    let missing: Vec<usize> = (0..items).filter(|i| !by_index.contains_key(i)).collect();
    if !missing.is_empty() {
        let mut shards: Vec<usize> = missing.iter().map(|i| i % count).collect();
        shards.sort_unstable();
        shards.dedup();
        return Err(MergeError::Missing {
            item: L::ITEM,
            missing: missing.len(),
            items,
            first: missing.iter().copied().take(10).collect(),
            shards,
            count,
        });
    }
    Ok(Merged {
        lines: by_index.into_values().map(|(_, l)| l).collect(),
        shards: count,
    })
}

/// Reads shard files and merges their lines; see [`merge_texts`].
pub fn merge_files<L: ShardedLine>(paths: &[PathBuf]) -> Result<Merged<L>, MergeError> {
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
    use serde::Deserialize;

    #[derive(Debug, Clone, PartialEq, Deserialize)]
    struct Line {
        campaign: String,
        items: usize,
        shards: usize,
        shard: usize,
        index: usize,
    }

    impl ShardedLine for Line {
        const ITEM: &'static str = "item";
        fn campaign(&self) -> &str {
            &self.campaign
        }
        fn items(&self) -> usize {
            self.items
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
    }

    fn line(c: &str, items: usize, shards: usize, index: usize) -> String {
        format!(
            "{{\"campaign\":\"{c}\",\"items\":{items},\"shards\":{shards},\"shard\":{},\"index\":{index}}}\n",
            index % shards
        )
    }

    fn shard_text(c: &str, items: usize, spec: ShardSpec) -> String {
        (0..items)
            .filter(|&i| spec.holds(i))
            .map(|i| line(c, items, spec.count, i))
            .collect()
    }

    #[test]
    fn shard_specs_parse_and_reject() {
        assert_eq!("0/1".parse(), Ok(ShardSpec::whole()));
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
    fn shards_in_any_order_merge_to_every_item_once() {
        for count in 1..=7 {
            let texts: Vec<String> = (0..count)
                .rev()
                .map(|k| shard_text("c", 11, ShardSpec::new(k, count).unwrap()))
                .collect();
            let p = Path::new("s.jsonl");
            let m: Merged<Line> = merge_texts(texts.iter().map(|t| (p, t.as_str()))).unwrap();
            assert_eq!(m.shards, count);
            let idx: Vec<usize> = m.lines.iter().map(|l| l.index).collect();
            assert_eq!(idx, (0..11).collect::<Vec<_>>());
        }
    }

    #[test]
    fn bad_sets_of_lines_are_refused_by_name() {
        let p = Path::new("s0.jsonl");
        let merge = |t: &[String]| {
            merge_texts::<Line>(t.iter().map(|t| (p, t.as_str())))
                .unwrap_err()
                .to_string()
        };
        let s0 = shard_text("c", 5, ShardSpec::new(0, 2).unwrap());
        let s1 = shard_text("c", 5, ShardSpec::new(1, 2).unwrap());
        assert_eq!(
            merge(std::slice::from_ref(&s0)),
            "missing items: 2 of 5 are in no file (indices 1, 3), of shards 1/2"
        );
        assert!(merge(&[s0.clone(), s1.clone(), s0.clone()]).starts_with("duplicate item 0"));
        let other = shard_text("d", 5, ShardSpec::new(1, 2).unwrap());
        assert!(merge(&[s0.clone(), other]).contains("foreign shard: campaign d"));
        let third = shard_text("c", 5, ShardSpec::new(2, 3).unwrap());
        assert!(merge(&[s0.clone(), third]).contains("split into N = 3"));
        assert!(merge(&[line("c", 5, 2, 7)]).contains("must be < 5, the campaign's items"));
        let wrong_shard = line("c", 5, 2, 1).replace("\"shard\":1", "\"shard\":0");
        assert!(merge(&[wrong_shard]).contains("must be that shard's"));
        assert_eq!(
            merge_texts::<Line>([(p, "\n")]).unwrap_err(),
            MergeError::Empty
        );
        let e = merge_texts::<Line>([(p, "\n{\"campaign\": 1}\n")]).unwrap_err();
        assert!(
            matches!(&e, MergeError::Malformed { at, .. } if at.line == 2),
            "{e}"
        );
        assert!(e.to_string().starts_with("s0.jsonl:2: not a shard line"));
    }
}
