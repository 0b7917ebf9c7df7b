//! The falsification campaign: independent searches on one of the benchmark's planted failures
//! ([`planted`](super::planted)), search `i` with seed `seed + i` (so `--seed 0` repeats
//! `falsify_bench`'s seeds), each counted to its first violation ([`FirstViolation`]); one
//! result line per search, and the summary. (A search's own restarts are the falsifier's,
//! inside it.)

use super::planted::{Family, DIM, FAMILIES};
use asmc_verify::falsify::{minimize, random_search, FirstViolation, SearchConfig};
use serde::{Deserialize, Serialize};

/// Everything a falsification campaign's results depend on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FalsifySettings {
    /// The planted failure (`narrow_barrier`, `strong_leakage`, `slow_sampling`).
    pub family: String,
    /// `falsifier` ([`minimize`] from the base case) or `random` ([`random_search`]).
    pub method: String,
    /// Independent searches.
    pub searches: usize,
    /// Search `i` runs with seed `seed + i`.
    pub seed: u64,
    /// Simulations allowed per search.
    pub budget: usize,
}

/// One search's result line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchLine {
    /// The search's index.
    pub index: usize,
    /// Its search seed.
    pub seed: u64,
    /// Simulations used.
    pub evaluations: usize,
    /// The 1-based simulation of the first violation, if any.
    pub first_violation: Option<usize>,
    /// Its objective (negative).
    pub value: Option<f64>,
    /// Its point of the search cube (replay: `Family::evaluate`).
    pub z: Option<Vec<f64>>,
}

/// The family named `id`.
pub fn family(id: &str) -> Result<Family, String> {
    FAMILIES.into_iter().find(|f| f.id() == id).ok_or_else(|| {
        let ids: Vec<&str> = FAMILIES.iter().map(|f| f.id()).collect();
        format!("--family {id}: must be one of {}", ids.join(", "))
    })
}

/// Runs the searches `items` and returns their result lines as JSON, in order.
pub fn run(s: &FalsifySettings, items: &[usize], threads: usize) -> Result<Vec<String>, String> {
    let fam = family(&s.family)?;
    if !matches!(s.method.as_str(), "falsifier" | "random") {
        return Err(format!(
            "--method {}: must be falsifier or random",
            s.method
        ));
    }
    let lines = super::lines::parallel(items, threads, |i| {
        let seed = s.seed.wrapping_add(i as u64);
        let cfg = SearchConfig::new(s.budget, seed).until_below(0.0);
        let mut seen = FirstViolation::new();
        let f = |z: &[f64]| fam.evaluate(z).objective;
        if s.method == "random" {
            random_search(DIM, |z| seen.observe(z, f(z)), &cfg);
        } else {
            minimize(&fam.base_point(), |z| seen.observe(z, f(z)), &cfg);
        }
        let line = SearchLine {
            index: i,
            seed,
            evaluations: seen.evaluations,
            first_violation: seen.index,
            value: seen.value,
            z: seen.z,
        };
        serde_json::to_string(&line).expect("a restart line serializes")
    });
    Ok(lines)
}

/// The campaign's last line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FalsifySummary {
    /// The settings.
    pub settings: FalsifySettings,
    /// Searches that found a violation.
    pub successes: usize,
    /// Their mean simulations to the first violation.
    pub mean_to_first: Option<f64>,
    /// The median.
    pub median_to_first: Option<f64>,
    /// Simulations used in all.
    pub simulations: usize,
}

/// The summary of the result lines (parsed from their text, as the merge does).
pub fn summary(s: &FalsifySettings, lines: &[String]) -> Result<String, String> {
    let mut firsts = Vec::new();
    let mut simulations = 0;
    for (k, text) in lines.iter().enumerate() {
        let l: SearchLine = serde_json::from_str(text).map_err(|e| format!("line {k}: {e}"))?;
        simulations += l.evaluations;
        firsts.extend(l.first_violation);
    }
    firsts.sort_unstable();
    let n = firsts.len();
    let out = FalsifySummary {
        settings: s.clone(),
        successes: n,
        mean_to_first: (n > 0).then(|| firsts.iter().sum::<usize>() as f64 / n as f64),
        median_to_first: (n > 0).then(|| {
            if n % 2 == 1 {
                firsts[n / 2] as f64
            } else {
                (firsts[n / 2 - 1] + firsts[n / 2]) as f64 / 2.0
            }
        }),
        simulations,
    };
    Ok(serde_json::to_string(&serde_json::json!({ "summary": out })).expect("serializes"))
}
