//! The tuning machinery on a synthetic plant whose measures are closed-form functions of the
//! gains: the optimiser never returns worse than its start and stays within the bounds
//! (proptest over targets inside and outside the bounds), the result is the same for one and
//! two threads, the penalties rank every feasible point above every infeasible one, and the
//! certification finds a planted violation and certifies a design without one.

use asmc_tune::{
    assess, certify, thread_pool, tune, Attack, Certification, Dimension, Evaluator, GainBound,
    GainSpace, Neighbourhood, ObjectiveSpec, RunMeasure, SeedSplit, TuneConfig, Verdict,
};
use proptest::prelude::*;

/// `rmse = 10 + 100 sum (ln g_i - ln target_i)^2` plus a little seed-dependent noise; the
/// command is `0.1 g_0`, so a large first gain breaks the command bound.
struct Bowl {
    target: Vec<f64>,
}

impl Evaluator for Bowl {
    type Case = u64;
    fn evaluate(&self, gains: &[(String, f64)], seed: &u64) -> RunMeasure {
        let d: f64 = gains
            .iter()
            .zip(&self.target)
            .map(|((_, g), t)| (g.ln() - t.ln()).powi(2))
            .sum();
        RunMeasure {
            rmse_mm: Some(10.0 + 100.0 * d + 0.01 * (*seed as f64)),
            effort_b: Some(0.5),
            effort_w: Some(0.5),
            feature_kept: true,
            box_margin: 0.2,
            max_command: [0.1 * gains[0].1, 0.1],
            preflight_passed: true,
            refused: None,
        }
    }
}

fn space() -> GainSpace {
    GainSpace::new(vec![
        GainBound::around("a", 1.0, 10.0).unwrap(),
        GainBound::around("b", 0.5, 10.0).unwrap(),
        GainBound::around("c", 2.0, 10.0).unwrap(),
    ])
    .unwrap()
}

fn spec() -> ObjectiveSpec {
    ObjectiveSpec::new(1.0, 0.05, [0.3, 0.6]).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Whatever the targets (inside or far outside the bounds, or where the command bound
    /// cuts the bowl): the result is no worse than the start, and every gain is within its
    /// bounds.
    #[test]
    fn never_worse_than_the_start_and_within_bounds(
        ln_targets in proptest::collection::vec(-5.0f64..5.0, 3),
        iters in 1u64..40,
    ) {
        let bowl = Bowl { target: ln_targets.iter().map(|t| t.exp()).collect() };
        let pool = thread_pool(1).unwrap();
        let cfg = TuneConfig::new(iters).unwrap();
        let out = tune(&space(), &bowl, &[1, 2], &spec(), &cfg, &pool, &|| ()).unwrap();
        prop_assert!(out.best.cost <= out.start.cost);
        prop_assert_eq!(out.improved, out.best.cost < out.start.cost);
        for (b, g) in space().bounds().iter().zip(&out.gains) {
            prop_assert!(b.lo <= *g && *g <= b.hi, "{} = {} outside [{}, {}]", b.name, g, b.lo, b.hi);
        }
        // The command bound 0.1 a <= 0.3 holds at the result.
        prop_assert!(out.best.feasible);
        prop_assert!(out.gains[0] <= 3.0 + 1e-12);
        prop_assert!(out.iterations <= iters);
    }
}

#[test]
fn a_reachable_target_is_approached() {
    let bowl = Bowl {
        target: vec![1.5, 0.3, 4.0],
    };
    let pool = thread_pool(1).unwrap();
    let out = tune(
        &space(),
        &bowl,
        &[1],
        &spec(),
        &TuneConfig::new(200).unwrap(),
        &pool,
        &|| (),
    )
    .unwrap();
    assert!(out.improved);
    for (g, t) in out.gains.iter().zip(&bowl.target) {
        assert!((g.ln() - t.ln()).abs() < 0.05, "{g} vs {t}");
    }
}

#[test]
fn one_and_two_threads_give_the_same_outcome_byte_for_byte() {
    let bowl = Bowl {
        target: vec![2.0, 0.2, 1.0],
    };
    let cfg = TuneConfig::new(30).unwrap();
    let seeds: Vec<u64> = (1..=7).collect();
    let run = |jobs| {
        let pool = thread_pool(jobs).unwrap();
        let out = tune(&space(), &bowl, &seeds, &spec(), &cfg, &pool, &|| ()).unwrap();
        serde_json::to_string(&out).unwrap()
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn every_feasible_point_costs_less_than_any_infeasible_one() {
    let good = RunMeasure {
        rmse_mm: Some(1e5),
        effort_b: Some(1.0),
        effort_w: Some(1.0),
        feature_kept: true,
        box_margin: 0.1,
        max_command: [0.1, 0.1],
        preflight_passed: true,
        refused: None,
    };
    let s = spec();
    let feasible = assess(&s, std::slice::from_ref(&good));
    assert!(feasible.feasible);
    let breaks = [
        RunMeasure {
            box_margin: 0.01,
            ..good.clone()
        },
        RunMeasure {
            max_command: [0.31, 0.1],
            ..good.clone()
        },
        RunMeasure {
            feature_kept: false,
            rmse_mm: None,
            ..good.clone()
        },
        RunMeasure {
            preflight_passed: false,
            ..good.clone()
        },
        RunMeasure::refused("Tc must be > 0"),
    ];
    for b in breaks {
        let a = assess(&s, &[good.clone(), b.clone()]);
        assert!(!a.feasible && !a.violations.is_empty(), "{b:?}");
        assert!(
            a.cost > feasible.cost && a.cost >= s.penalty,
            "{b:?}: {}",
            a.cost
        );
    }
    // Further from feasibility costs more.
    let near = assess(
        &s,
        &[RunMeasure {
            max_command: [0.31, 0.1],
            ..good.clone()
        }],
    );
    let far = assess(
        &s,
        &[RunMeasure {
            max_command: [0.6, 0.1],
            ..good.clone()
        }],
    );
    assert!(far.cost > near.cost);
}

/// Violated where `x > wall`, margin `wall - x` otherwise.
struct Wall {
    wall: f64,
}

impl Attack for Wall {
    fn verdict(&mut self, p: &[(String, f64)]) -> Verdict {
        let margin = self.wall - p.iter().map(|(_, v)| *v).fold(f64::NEG_INFINITY, f64::max);
        Verdict {
            margin,
            violated: (margin < 0.0).then(|| "past the wall".into()),
        }
    }
}

#[test]
fn certification_finds_a_planted_violation_and_certifies_without_one() {
    let n = Neighbourhood::new(vec![
        Dimension::new("x", 0.0, 1.0, 0.2).unwrap(),
        Dimension::new("y", 0.0, 1.0, 0.2).unwrap(),
    ])
    .unwrap();
    match certify(&n, &mut Wall { wall: 0.8 }, 100, 3).unwrap() {
        Certification::NotCertified { counterexample, .. } => {
            assert!(counterexample.margin < 0.0);
            assert!(counterexample.params.iter().any(|(_, v)| *v > 0.8));
            assert_eq!(counterexample.violated, "past the wall");
        }
        other => panic!("expected a violation, got {other:?}"),
    }
    match certify(&n, &mut Wall { wall: 1.5 }, 100, 3).unwrap() {
        Certification::Certified {
            evaluations,
            worst_margin,
            ..
        } => {
            assert_eq!(evaluations, 100);
            assert!((0.5..=1.3).contains(&worst_margin), "{worst_margin}");
        }
        other => panic!("expected a certificate, got {other:?}"),
    }
}

#[test]
fn bad_settings_are_refused_by_name() {
    let cases: [(Result<(), asmc_tune::TuneError>, &str); 8] = [
        (
            SeedSplit::new(vec![1, 2], vec![2]).map(|_| ()),
            "validation seeds",
        ),
        (SeedSplit::new(vec![], vec![2]).map(|_| ()), "tuning seeds"),
        (
            SeedSplit::new(vec![1, 1], vec![2]).map(|_| ()),
            "tuning seeds",
        ),
        (
            ObjectiveSpec::new(-1.0, 0.05, [0.3, 0.6]).map(|_| ()),
            "effort weight",
        ),
        (
            ObjectiveSpec::new(1.0, 0.05, [0.0, 0.6]).map(|_| ()),
            "command bound B",
        ),
        (
            GainBound::around("rho", 500.0, 0.5).map(|_| ()),
            "gain range factor",
        ),
        (TuneConfig::new(0).map(|_| ()), "iterations"),
        (
            Dimension::new("tau", 0.2, 0.1, 0.15).map(|_| ()),
            "tau range",
        ),
    ];
    for (r, name) in cases {
        let e = r.unwrap_err().to_string();
        assert!(e.contains(name), "{e} should name {name}");
    }
    let s = SeedSplit::new(vec![1, 2, 3], vec![4, 5]).unwrap();
    assert!(s.validation().iter().all(|v| !s.tuning().contains(v)));
}
