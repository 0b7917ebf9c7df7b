//! Theorem 2 for law (21) on random plants.
mod common;

use asmc_verify::certificate::ClaimOutcome;
use asmc_verify::{case::*, strategy::*};
use proptest::prelude::*;
use proptest::test_runner::{TestError, TestRunner};

/// The claims that hold on every case, each evaluated (`T2.27.reading2` is conditional on
/// `t >= Tc` with at least one evaluation: a run that never reaches `Tc` does not establish it).
const TRUE_CLAIMS: [&str; 5] = [
    "T2.barrier",
    "T2.proof_bound",
    "T2.27.reading2",
    "invariance",
    "horizon",
];

fn strat() -> impl Strategy<Value = Case<2, asmc_core::BarrierLawParams<f64, 2>>> {
    cases::<2, _>(
        &CaseSpace::standard(),
        barrier_gains::<2>(&BarrierGainSpace::moderate()),
    )
}

proptest! {
    #![proptest_config(common::config(common::CENTRAL_CASES, "proptest-regressions/theorem2.txt"))]

    /// `||e|| < eps_t` always (and below the proof's `eps_t q~/(varrho + q~)`), the note-2
    /// ultimate bound after `Tc`, invariance of the box; `Wdot <= 0` above the threshold (26) is
    /// never reached (not evaluated), because the proof's bound keeps `||e||` below it.
    #[test]
    fn law21_theorem2_holds(case in strat()) {
        let r = verify_law21(&case, &common::check_config()).unwrap();
        for name in TRUE_CLAIMS {
            let c = r.trajectory.claim(name).unwrap();
            prop_assert!(c.holds(), "{name}: margin {:.3e} at t = {:.3} (lhs {:.3e}, rhs {:.3e}); stop {}",
                c.worst_margin, c.worst_t, c.worst_lhs, c.worst_rhs, r.trajectory.stop_detail);
        }
        // The barrier, the proof's bound and invariance apply at every record.
        let t = &r.trajectory;
        for name in ["T2.barrier", "T2.proof_bound", "invariance"] {
            let n = t.claim(name).unwrap().evaluations();
            prop_assert_eq!(n, t.points, "{} evaluated at {} of {} points", name, n, t.points);
        }
        // (26) applies only where ||e|| >= eps_t q~/(varrho + q~); the proof's bound keeps
        // ||e|| strictly below that threshold at every record (positive worst margin), so (26)
        // is never evaluated on these cases: its conditional(0) pass is vacuous, and this says so.
        let bound = t.claim("T2.proof_bound").unwrap();
        prop_assert!(bound.worst_margin > 0.0, "||e|| reached the threshold: {:?}", bound);
        let c26 = t.claim("T2.26").unwrap();
        prop_assert_eq!(c26.outcome, ClaimOutcome::NotEvaluated, "{:?}", c26);
    }
}

/// The bound (27) as printed (`varrho/(1+varrho)` for `iota/(1+iota)`) is false: proptest finds
/// and shrinks a case; on it the note-2 bound holds.
#[test]
fn printed_27_is_falsified() {
    let cfg = common::check_config();
    let mut runner = TestRunner::new(common::config(
        32,
        "proptest-regressions/theorem2_printed.txt",
    ));
    let result = runner.run(&strat(), |case| {
        let r = verify_law21(&case, &cfg).unwrap();
        let c = r.trajectory.claim("T2.27.printed").unwrap();
        prop_assert!(
            c.holds(),
            "||sigma|| = {:.4} > {:.4} at t = {:.2}",
            c.worst_lhs,
            c.worst_rhs,
            c.worst_t
        );
        Ok(())
    });
    match result {
        Err(TestError::Fail(why, case)) => {
            println!(
                "printed (27): {why}\n{}",
                serde_json::to_string(&case).unwrap()
            );
            let r = verify_law21(&case, &cfg).unwrap();
            let printed = r.trajectory.claim("T2.27.printed").unwrap();
            assert!(printed.outcome.is_violated(), "{printed:?}");
            assert!(r.trajectory.claim("T2.27.reading2").unwrap().holds());
            assert!(r.trajectory.claim("T2.barrier").unwrap().holds());
        }
        other => panic!("expected a counterexample to the printed (27), got {other:?}"),
    }
}
