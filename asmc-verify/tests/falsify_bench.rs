//! The falsification benchmark's counting (`examples/falsify_bench`): on a planted failure,
//! every successful run's first-violation index is within the budget and is where the search
//! stopped, the counterexample replays (re-run, it violates; so does its serialized case), the
//! base cases hold, and the counts are deterministic in the seed.
#[path = "../examples/falsify_bench/planted.rs"]
#[allow(dead_code)]
mod planted;

use asmc_verify::falsify::{minimize, random_search, FirstViolation, SearchConfig};
use planted::{Family, DIM, FAMILIES};

/// Every planted failure's base case holds: the failure is not trivial.
#[test]
fn base_cases_hold() {
    for f in FAMILIES {
        let e = f.evaluate(&f.base_point());
        assert!(!e.violated && e.objective > 0.0, "{}: {e:?}", f.name());
    }
}

/// Uniform random search on the narrow barrier (budget 150, seeds 0-2): each success is counted
/// at the evaluation where the search stopped, within the budget, and replays, from its point
/// and from its serialized case.
#[test]
fn random_search_counts_and_replays_on_the_narrow_barrier() {
    let f = Family::NarrowBarrier;
    let budget = 150;
    let mut successes = 0;
    for seed in 0..3 {
        let mut seen = FirstViolation::new();
        let cfg = SearchConfig::new(budget, seed).until_below(0.0);
        let r = random_search(DIM, |z| seen.observe(z, f.evaluate(z).objective), &cfg);
        assert_eq!(seen.evaluations, r.evaluations);
        assert!(r.evaluations <= budget);
        match seen.index {
            Some(i) => {
                successes += 1;
                assert!(
                    i <= budget,
                    "seed {seed}: first violation at {i} > {budget}"
                );
                // Random search stops at its first violation.
                assert_eq!(i, r.evaluations, "seed {seed}");
                let z = seen.z.as_ref().unwrap();
                assert_eq!(z, &r.best_z);
                let again = f.evaluate(z);
                assert!(again.violated, "seed {seed}: {again:?}");
                assert_eq!(again.objective, seen.value.unwrap(), "seed {seed}");
                // The serialized case is the same case.
                let case: asmc_verify::Case<2, asmc_core::BarrierLawParams<f64, 2>> =
                    serde_json::from_str(&f.case_json(z)).unwrap();
                let back = asmc_verify::falsify::perturbation_point(&case, planted::MAX_FRACTION);
                assert!(
                    f.evaluate(&back).violated,
                    "seed {seed}: the stored case holds"
                );
            }
            None => assert_eq!(
                r.evaluations, budget,
                "seed {seed}: stopped early without a violation"
            ),
        }
    }
    assert!(successes > 0, "no seed found the planted failure");
}

/// The counting on a fast synthetic objective: the first violation of a minimisation, with or
/// without an initial design, is within the budget and at most the evaluations used; the counts
/// are identical for the same seed.
#[test]
fn first_violation_counts_are_deterministic() {
    let f = |z: &[f64]| z.iter().map(|v| (v - 0.9) * (v - 0.9)).sum::<f64>() - 0.02;
    for design in [0, 20] {
        for seed in 0..5 {
            let cfg = SearchConfig::new(300, seed)
                .until_below(0.0)
                .with_initial_design(design);
            let run = || {
                let mut seen = FirstViolation::new();
                let r = minimize(&[0.1; 4], |z| seen.observe(z, f(z)), &cfg);
                (seen, r)
            };
            let (a, ra) = run();
            let (b, _) = run();
            assert_eq!(a, b, "seed {seed}: not deterministic");
            assert_eq!(a.evaluations, ra.evaluations);
            let i = a.index.expect("a quadratic bowl is found");
            assert!(i <= ra.evaluations && ra.evaluations <= 300);
            assert!(ra.best_value < 0.0 && f(a.z.as_ref().unwrap()) < 0.0);
        }
    }
}
