//! Law (19) ignores the constraint: on narrow boxes with strong perturbations it is falsified on
//! invariance, while law (9) keeps every one of the same cases inside the box.
mod common;

use asmc_verify::{case::*, strategy::*};
use proptest::prelude::*;
use proptest::test_runner::{TestError, TestRunner};

fn narrow_space() -> CaseSpace {
    let mut s = CaseSpace::standard();
    s.half_width = 0.1..=0.3;
    s.alpha_bar = 0.3..=1.5;
    s
}

fn strat() -> impl Strategy<Value = Case<2, asmc_core::LeakageLawParams<f64, 2>>> {
    cases::<2, _>(
        &narrow_space(),
        leakage_gains::<2>(&LeakageGainSpace::informative()),
    )
}

/// The README's "(19) leaves narrow boxes in 7 of 24 cases ... (9) stays inside on the same
/// cases (smallest wall margin 0.044)": the 24 cases the deterministic runner first drew from
/// the narrow space, stored as data (`tests/data/law9_narrow_24.json`).
#[test]
fn law19_leaves_the_box_where_law9_does_not() {
    let cfg = common::check_config();
    let cases: Vec<Case<2, asmc_core::LeakageLawParams<f64, 2>>> = common::stored("law9_narrow_24");
    assert_eq!(cases.len(), 24);
    let mut exits19 = 0;
    let mut worst9 = f64::INFINITY;
    for case in &cases {
        let r9 = verify_law9(case, &cfg).unwrap();
        let r19 = verify_law19(case, &cfg).unwrap();
        let inv9 = r9.trajectory.claim("invariance").unwrap();
        let inv19 = r19.trajectory.claim("invariance").unwrap();
        assert!(inv9.holds(), "law (9) left the box: {inv9:?}");
        assert_eq!(inv9.evaluations(), r9.trajectory.points, "at every record");
        worst9 = worst9.min(inv9.worst_margin);
        if !inv19.holds() {
            exits19 += 1;
            // Not "not evaluated": violated, and the run was stopped by an exit.
            assert!(inv19.outcome.is_violated(), "{inv19:?}");
            assert!(
                matches!(
                    r19.trajectory.stop.as_str(),
                    "constraint_violated" | "outside_constraint"
                ),
                "{}",
                r19.trajectory.stop_detail
            );
        }
    }
    println!(
        "law (19) left the box in {exits19}/24 cases; law (9)'s smallest wall margin {worst9:.3e}"
    );
    assert_eq!(exits19, 7, "law (19) exits");
    assert!(
        (worst9 - 0.044).abs() < 0.0005,
        "law (9)'s smallest wall margin {worst9}"
    );
}

/// proptest shrinks a case on which law (19) leaves the box (kept in
/// `proptest-regressions/invariance19.txt`); law (9) stays inside on the shrunk case.
#[test]
fn shrunk_law19_exit_is_contained_by_law9() {
    let cfg = common::check_config();
    let mut runner = TestRunner::new(common::config(32, "proptest-regressions/invariance19.txt"));
    let result = runner.run(&strat(), |case| {
        let r = verify_law19(&case, &cfg).unwrap();
        let c = r.trajectory.claim("invariance").unwrap();
        prop_assert!(
            c.holds(),
            "exit at t = {:.3}, x = {:?}",
            c.worst_t,
            c.worst_x
        );
        Ok(())
    });
    match result {
        Err(TestError::Fail(why, case)) => {
            println!(
                "law (19) exit: {why}\n{}",
                serde_json::to_string(&case).unwrap()
            );
            let r9 = verify_law9(&case, &cfg).unwrap();
            let inv = r9.trajectory.claim("invariance").unwrap();
            assert!(inv.holds(), "{inv:?}");
            assert_eq!(inv.evaluations(), r9.trajectory.points, "at every record");
        }
        other => panic!("expected law (19) to leave the box, got {other:?}"),
    }
}
