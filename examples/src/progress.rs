//! What a campaign says on stderr while it runs: its size before it starts
//! ([`CampaignSize`]: `720 runs: 9 designs x 2 scenarios x 40 seeds on 2 jobs`) and a progress
//! bar ([`Progress`], indicatif) once it has run for [`REVEAL_AFTER`]. Both only when stderr is
//! a terminal and `--quiet` is not given ([`StderrPolicy`]), so logs and pipes see nothing of
//! them. Neither touches stdout or the runs: the results and their order are those of a silent
//! run.

use crate::shard::ShardSpec;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::fmt;
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How long a campaign runs before its progress bar appears: shorter ones show none.
pub const REVEAL_AFTER: Duration = Duration::from_secs(2);

/// What a program prints on stderr besides its errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StderrPolicy {
    /// `--quiet`: nothing but errors.
    pub quiet: bool,
    /// Whether stderr is a terminal (a person watching, not a log or a pipe).
    pub terminal: bool,
}

impl StderrPolicy {
    /// The policy of this process: `quiet` as `--quiet` says, `terminal` from stderr itself.
    pub fn detect(quiet: bool) -> Self {
        Self {
            quiet,
            terminal: std::io::stderr().is_terminal(),
        }
    }

    /// Whether a campaign's size statement and progress bar are shown: on a terminal, without
    /// `--quiet`.
    pub fn shows_progress(&self) -> bool {
        self.terminal && !self.quiet
    }

    /// Whether notes such as the files written (`wrote ...`) and a shard's closing line are
    /// printed: unless `--quiet`.
    pub fn shows_notes(&self) -> bool {
        !self.quiet
    }
}

/// The size of a campaign: `designs x scenarios x seeds` runs on `jobs` threads, or one shard
/// of them. Its [`Display`](fmt::Display) is the statement printed before the campaign starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CampaignSize {
    /// Configurations.
    pub designs: usize,
    /// Scenarios.
    pub scenarios: usize,
    /// Noise seeds per configuration and scenario.
    pub seeds: usize,
    /// Threads the runs are spread over (already capped at the runs).
    pub jobs: usize,
    /// With `--shard K/N`: the shard and how many of the runs it holds.
    pub shard: Option<(ShardSpec, usize)>,
}

impl CampaignSize {
    /// Runs in the whole campaign: `designs x scenarios x seeds`.
    ///
    /// ```
    /// use asmc_examples::progress::CampaignSize;
    /// let size = CampaignSize { designs: 9, scenarios: 2, seeds: 40, jobs: 2, shard: None };
    /// assert_eq!(size.runs(), 720);
    /// assert_eq!(size.to_string(), "720 runs: 9 designs x 2 scenarios x 40 seeds on 2 jobs");
    /// ```
    pub fn runs(&self) -> usize {
        self.designs
            .saturating_mul(self.scenarios)
            .saturating_mul(self.seeds)
    }

    /// Runs this process does: the shard's, or all of them.
    pub fn selected(&self) -> usize {
        self.shard.map_or(self.runs(), |(_, n)| n)
    }
}

/// `n thing` or `n things`.
fn count(n: usize, thing: &str) -> String {
    if n == 1 {
        format!("{n} {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

impl fmt::Display for CampaignSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts = format!(
            "{} x {} x {}",
            count(self.designs, "design"),
            count(self.scenarios, "scenario"),
            count(self.seeds, "seed")
        );
        let jobs = count(self.jobs, "job");
        match self.shard {
            None => write!(f, "{}: {parts} on {jobs}", count(self.runs(), "run")),
            Some((shard, selected)) => write!(
                f,
                "shard {shard}: {selected} of {} ({parts}) on {jobs}",
                count(self.runs(), "run")
            ),
        }
    }
}

/// A campaign's progress bar on stderr, advanced from the worker threads ([`Progress::inc`]).
/// Hidden unless the [`StderrPolicy`] shows progress, and drawn only once the campaign has run
/// for [`REVEAL_AFTER`]; cleared when the campaign ends ([`Progress::finish`]).
#[derive(Debug)]
pub struct Progress {
    bar: ProgressBar,
    enabled: bool,
    revealed: AtomicBool,
    started: Instant,
}

impl Progress {
    /// A bar over `total` runs that is never drawn.
    pub fn hidden(total: usize) -> Self {
        Self {
            bar: ProgressBar::hidden(),
            enabled: false,
            revealed: AtomicBool::new(false),
            started: Instant::now(),
        }
        .with_length(total)
    }

    /// A bar over `total` runs, drawn on stderr as `policy` allows.
    pub fn on_stderr(total: usize, policy: StderrPolicy) -> Self {
        let mut p = Self::hidden(total);
        p.enabled = policy.shows_progress();
        p
    }

    fn with_length(self, total: usize) -> Self {
        self.bar
            .set_length(u64::try_from(total).unwrap_or(u64::MAX));
        self.bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs, {elapsed} elapsed, about {eta} left",
            )
            .expect("the template is well-formed"),
        );
        self
    }

    /// Whether the bar may be drawn (stderr is a terminal and not `--quiet`).
    pub fn is_enabled(&self) -> bool {
        self.enabled
    }

    /// One run done; the bar appears on the first call after [`REVEAL_AFTER`].
    pub fn inc(&self) {
        self.bar.inc(1);
        if self.enabled
            && self.started.elapsed() >= REVEAL_AFTER
            && !self.revealed.swap(true, Ordering::Relaxed)
        {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.bar.enable_steady_tick(Duration::from_millis(250));
        }
    }

    /// Runs done so far.
    pub fn done(&self) -> u64 {
        self.bar.position()
    }

    /// Ends the bar and clears it from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn size(designs: usize, scenarios: usize, seeds: usize, jobs: usize) -> CampaignSize {
        CampaignSize {
            designs,
            scenarios,
            seeds,
            jobs,
            shard: None,
        }
    }

    #[test]
    fn the_statement_multiplies_the_parts() {
        let s = size(9, 2, 40, 2);
        assert_eq!((s.runs(), s.selected()), (720, 720));
        assert_eq!(
            s.to_string(),
            "720 runs: 9 designs x 2 scenarios x 40 seeds on 2 jobs"
        );
        assert_eq!(
            size(9, 3, 5, 1).to_string(),
            "135 runs: 9 designs x 3 scenarios x 5 seeds on 1 job"
        );
        assert_eq!(
            size(1, 1, 1, 1).to_string(),
            "1 run: 1 design x 1 scenario x 1 seed on 1 job"
        );
        assert_eq!(size(usize::MAX, 2, 2, 1).runs(), usize::MAX, "no overflow");
    }

    #[test]
    fn a_shard_states_its_share() {
        let shard = ShardSpec::new(1, 4).unwrap();
        let all = size(9, 2, 40, 2);
        let selected = (0..all.runs()).filter(|&i| shard.holds(i)).count();
        let s = CampaignSize {
            shard: Some((shard, selected)),
            ..all
        };
        assert_eq!((s.runs(), s.selected()), (720, 180));
        assert_eq!(
            s.to_string(),
            "shard 1/4: 180 of 720 runs (9 designs x 2 scenarios x 40 seeds) on 2 jobs"
        );
    }

    #[test]
    fn the_policy_shows_progress_only_on_a_terminal_without_quiet() {
        let p = |quiet, terminal| StderrPolicy { quiet, terminal };
        assert!(p(false, true).shows_progress());
        assert!(!p(true, true).shows_progress());
        assert!(!p(false, false).shows_progress());
        assert!(p(false, false).shows_notes());
        assert!(!p(true, true).shows_notes());
    }

    #[test]
    fn a_hidden_bar_counts_from_many_threads() {
        let p = Progress::on_stderr(
            64,
            StderrPolicy {
                quiet: true,
                terminal: true,
            },
        );
        assert!(!p.is_enabled());
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| (0..16).for_each(|_| p.inc()));
            }
        });
        assert_eq!(p.done(), 64);
        p.finish();
    }
}
