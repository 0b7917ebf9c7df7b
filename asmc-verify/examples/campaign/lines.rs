//! The campaign's shard lines: `--shard K/N` keeps the items `i` with `i % N == K` and prints
//! one [`ShardLine`] per item; `--merge FILE...` reads the lines of all shards and gives back
//! the result lines in index order. The split and the merge's refusals (another campaign, another
//! split, an item given twice or missing, each with the file and line) are
//! [`asmc_verify::shard`]'s, shared with `asmc table1 --shard`.
//!
//! A shard line carries its item's result line as a string, verbatim: the merge prints exactly
//! the text the unsharded run prints, and both compute the summary from those texts.

use asmc_verify::shard::{self, MergeError, ShardedLine};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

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

impl<S: Serialize + DeserializeOwned + Clone> ShardedLine for ShardLine<S> {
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
    /// The fingerprint must be the settings' own under this build's versions.
    fn check(&self) -> Result<(), String> {
        let own = fingerprint(&self.settings);
        if self.campaign != own {
            return Err(format!(
                "campaign {} is not the fingerprint of its settings ({own}): of another build?",
                self.campaign
            ));
        }
        Ok(())
    }
}

/// The campaign fingerprint of `settings` (FNV-1a, 16 hex digits; the same on every machine).
pub fn fingerprint<S: Serialize>(settings: &S) -> String {
    // The algorithms' own version as well as the crate's: the falsifier's search changed at
    // 0.1.0 (its restart rule), so shards of the old search must not merge with the new.
    shard::fingerprint(&format!(
        "asmc-verify {} search {} {}",
        env!("CARGO_PKG_VERSION"),
        asmc_verify::falsify::SEARCH_VERSION,
        serde_json::to_string(settings).expect("settings serialize")
    ))
}

/// The merged campaign: its settings and every item's result line, in index order.
#[derive(Debug, Clone)]
pub struct Merged<S> {
    /// The settings every line carries.
    pub settings: S,
    /// The result lines, item 0 first.
    pub lines: Vec<String>,
}

/// Reads and merges shard files ([`asmc_verify::shard::merge_files`]).
pub fn merge_files<S>(paths: &[PathBuf]) -> Result<Merged<S>, MergeError>
where
    S: Serialize + DeserializeOwned + Clone,
{
    let merged = shard::merge_files::<ShardLine<S>>(paths)?;
    let settings = merged.lines[0].settings.clone();
    Ok(Merged {
        settings,
        lines: merged.lines.into_iter().map(|l| l.line).collect(),
    })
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
