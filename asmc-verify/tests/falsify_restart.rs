//! The falsifier's restart rule (`asmc_verify::falsify::minimize`): fitted to the budget, it
//! fires within the budget in any dimension up to the benchmark's 23 (the rule it replaced
//! waited `20 d` stalled iterations, 460 in 23 dimensions, and never fired within 300
//! simulations), and the search is deterministic in its seed.

use asmc_verify::falsify::{
    minimize, SearchConfig, SearchResult, FIRST_STALL_FRACTION, RESTART_STALL_FRACTION,
};
use proptest::prelude::*;

/// A trap: a strict local (and global) minimum at `centre` of value 1, no violation anywhere.
fn trap(centre: &[f64]) -> impl Fn(&[f64]) -> f64 + '_ {
    move |z| {
        1.0 + z
            .iter()
            .zip(centre)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
    }
}

/// Runs a search, recording every point it evaluates.
fn run(z0: &[f64], f: impl Fn(&[f64]) -> f64, cfg: &SearchConfig) -> (SearchResult, Vec<Vec<f64>>) {
    let mut points = Vec::new();
    let r = minimize(
        z0,
        |z| {
            points.push(z.to_vec());
            f(z)
        },
        cfg,
    );
    (r, points)
}

/// The first descent's stall limit for `budget` in `d` dimensions.
fn first_limit(budget: usize, d: usize) -> usize {
    ((FIRST_STALL_FRACTION * budget as f64).ceil() as usize).max(d + 1)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Started at the trap's minimum, the descent never improves its best, so it ends after
    /// at most its build (`d` evaluations), its stall limit and one more iteration (`d + 2`):
    /// whenever the budget is larger, a restart fires, and the whole budget is used (nothing
    /// violates).
    #[test]
    fn a_restart_fires_within_the_budget_after_a_stall(
        d in 1usize..=23,
        budget in 20usize..=400,
        seed in any::<u64>(),
        centre in proptest::collection::vec(0.0f64..=1.0, 23),
    ) {
        let centre = &centre[..d];
        let cfg = SearchConfig::new(budget, seed).until_below(0.0);
        let (r, points) = run(centre, trap(centre), &cfg);
        prop_assert_eq!(r.evaluations, budget);
        prop_assert_eq!(points.len(), budget);
        prop_assert!(r.best_value >= 1.0);
        let first_phase = 1 + d + first_limit(budget, d) + d + 2;
        if budget > first_phase {
            prop_assert!(
                r.restarts >= 1,
                "no restart in {} evaluations (d = {}, first phase at most {})",
                budget, d, first_phase
            );
        }
    }

    /// On a flat objective no restart ever improves, so each ends after its stall limit
    /// (`RESTART_STALL_FRACTION` of the budget) plus its random start: the restarts keep
    /// firing until the budget is spent.
    #[test]
    fn restarts_keep_firing_on_a_flat_objective(
        d in 1usize..=23,
        budget in 50usize..=400,
        seed in any::<u64>(),
    ) {
        let cfg = SearchConfig::new(budget, seed).until_below(0.0);
        let (r, _) = run(&vec![0.5; d], |_| 1.0, &cfg);
        let restart = 1 + ((RESTART_STALL_FRACTION * budget as f64).ceil() as usize).max(1);
        let first_phase = 1 + d + first_limit(budget, d) + d + 2;
        prop_assert_eq!(r.evaluations, budget);
        if budget > first_phase {
            let least = (budget - first_phase) / restart;
            prop_assert!(
                r.restarts >= least.max(1),
                "{} restarts, at least {} expected (d = {}, budget {})",
                r.restarts, least, d, budget
            );
        }
    }

    /// The same seed gives the same points, in the same order, and the same result; another
    /// seed restarts elsewhere.
    #[test]
    fn the_search_is_deterministic_in_its_seed(
        d in 1usize..=23,
        budget in 60usize..=300,
        seed in any::<u64>(),
        centre in proptest::collection::vec(0.0f64..=1.0, 23),
    ) {
        let centre = &centre[..d];
        let cfg = SearchConfig::new(budget, seed).until_below(0.0);
        let (a, pa) = run(centre, trap(centre), &cfg);
        let (b, pb) = run(centre, trap(centre), &cfg);
        prop_assert_eq!(&a, &b);
        prop_assert_eq!(&pa, &pb);
        let other = SearchConfig::new(budget, seed.wrapping_add(1)).until_below(0.0);
        let (c, pc) = run(centre, trap(centre), &other);
        if a.restarts >= 1 && c.restarts >= 1 {
            prop_assert_ne!(pa, pc, "seeds {} and {} searched the same points", seed, seed.wrapping_add(1));
        }
    }
}

/// The benchmark's setting (23 dimensions, 300 simulations): started in a trap (a local
/// minimum of value 0.1 at the corner `0`), the descent stalls and the restarts find the
/// violation in the other basin (`||z - 1||^2 < 4`, around the far corner; a uniform point's
/// is 23/3 on average), which the descent
/// from the start alone cannot reach.
#[test]
fn the_restarts_find_a_far_violation_in_23_dimensions() {
    let d = 23;
    let f = |z: &[f64]| {
        let near: f64 = z.iter().map(|v| v * v).sum();
        let far: f64 = z.iter().map(|v| (v - 1.0) * (v - 1.0)).sum();
        (near + 0.1).min(far - 4.0)
    };
    let mut found = 0;
    for seed in 0..10 {
        let cfg = SearchConfig::new(300, seed).until_below(0.0);
        let (r, _) = run(&vec![0.0; d], f, &cfg);
        assert!(r.restarts >= 1, "seed {seed}: {r:?}");
        found += (r.best_value < 0.0) as usize;
    }
    assert!(found >= 8, "the far violation found in {found} of 10 seeds");
}
