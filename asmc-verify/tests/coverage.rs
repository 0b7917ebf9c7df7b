//! Claim outcomes are three-valued (held on N evaluations, violated with counts, not
//! evaluated) and a strict verdict never passes a claim the trajectory did not evaluate,
//! unless the claim's spec declares it conditional with `min_evaluations = 0`.
mod common;

use asmc_core::LeakageLawParams;
use asmc_verify::case::*;
use asmc_verify::certificate::{
    Certificate, ClaimOutcome, ClaimReport, ClaimSink, ClaimSpec, Coverage, FlowPoint,
    THEOREM1_CLAIMS, THEOREM2_CLAIMS,
};
use asmc_verify::check::{check_trajectory, CheckConfig, TrajectoryReport};
use nalgebra::Vector2;

/// A law (9) case (the first the deterministic runner drew from the standard space and the
/// informative gains, stored as data), 1 s (what matters here is only that the run completes
/// inside its box, which the tests assert).
fn case9() -> Case<2, LeakageLawParams<f64, 2>> {
    let mut c: Case<2, LeakageLawParams<f64, 2>> = common::stored("law9_standard_0");
    c.t_end = 1.0;
    c
}

/// A user's certificate with two claims: 0 `everywhere`: `||x|| <= 1e6` at every point;
/// 1 `far_away`: `0 <= 1` where `||x|| > 1e6`, a condition never met in a box of half-width
/// at most 1. The specs are the caller's.
struct User(&'static [ClaimSpec; 2]);

impl Certificate<2> for User {
    type State = asmc_core::ControllerState<Vector2<f64>, (), f64>;
    type Memory = ();
    fn claims(&self) -> &[ClaimSpec] {
        self.0
    }
    fn lyapunov(&self, _: &FlowPoint<'_, 2, Self::State>) -> f64 {
        0.0
    }
    fn lyapunov_rate(&self, _: &FlowPoint<'_, 2, Self::State>) -> f64 {
        0.0
    }
    fn start(&self, _: &FlowPoint<'_, 2, Self::State>) {}
    fn check(&self, p: &FlowPoint<'_, 2, Self::State>, _: &mut (), sink: &mut ClaimSink) {
        let xn = p.x.norm();
        sink.check(0, xn, 1e6);
        if xn > 1e6 {
            sink.check(1, 0.0, 1.0);
        }
    }
}

const EVERYWHERE: ClaimSpec = ClaimSpec::new("everywhere", "||x|| <= 1e6");
const FAR: ClaimSpec = ClaimSpec::new("far_away", "0 <= 1 where ||x|| > 1e6");
static UNCONDITIONAL: [ClaimSpec; 2] = [EVERYWHERE, FAR];
static CONDITIONAL_0: [ClaimSpec; 2] = [EVERYWHERE, FAR.conditional(0)];
static CONDITIONAL_1: [ClaimSpec; 2] = [EVERYWHERE, FAR.conditional(1)];

fn run(specs: &'static [ClaimSpec; 2]) -> TrajectoryReport {
    let c = case9();
    let law = law9(&c).unwrap();
    let plant = c.plant.plant();
    let cfg = CheckConfig::new(c.t_end, 0.05).with_constraint(c.bx);
    check_trajectory(&plant, &law, &User(specs), plant.state(c.x0()), &cfg).unwrap()
}

/// A claim whose condition is never met is `NotEvaluated`; as an unconditional claim it fails
/// the strict verdict (named by `failed`), as `conditional(1)` too; declared `conditional(0)`
/// it passes. The claim evaluated at every point reports the number of points.
#[test]
fn a_claim_never_evaluated_fails_unless_declared_conditional_with_min_0() {
    for (specs, passes) in [
        (&UNCONDITIONAL, false),
        (&CONDITIONAL_1, false),
        (&CONDITIONAL_0, true),
    ] {
        let r = run(specs);
        assert_eq!(r.stop, "completed", "{}", r.stop_detail);
        let far = r.claim("far_away").unwrap();
        println!(
            "far_away {:?} under {:?}: holds {}; trajectory holds {}, failed {:?}",
            far.outcome,
            far.coverage,
            far.holds(),
            r.holds(),
            r.failed()
        );
        assert_eq!(far.outcome, ClaimOutcome::NotEvaluated);
        assert_eq!(far.evaluations(), 0);
        assert_eq!(far.coverage, specs[1].coverage);
        assert_eq!(far.holds(), passes, "{far:?}");
        assert_eq!(far.covered(), passes);
        assert_eq!(r.holds(), passes, "{:?}", r.failed());
        let failed: &[&str] = if passes { &[] } else { &["far_away"] };
        assert_eq!(r.failed(), failed);
        // Evaluated N times reports N: at every record of the run.
        let every = r.claim("everywhere").unwrap();
        assert!(r.points > 1);
        assert_eq!(
            every.outcome,
            ClaimOutcome::Held {
                evaluations: r.points
            }
        );
        assert_eq!(r.claim("invariance").unwrap().evaluations(), r.points);
        assert_eq!(r.claim("horizon").unwrap().evaluations(), 1);
    }
}

/// Through the sink: N evaluations are reported as N; violations with both counts; a claim
/// with fewer evaluations than its coverage demands does not hold even when never violated.
#[test]
fn outcomes_carry_their_counts() {
    let specs = [
        ClaimSpec::new("held", "lhs <= rhs"),
        ClaimSpec::new("violated", "lhs <= rhs"),
        ClaimSpec::new("under", "lhs <= rhs").conditional(5),
        ClaimSpec::new("never", "lhs <= rhs"),
    ];
    let mut sink = ClaimSink::new(&specs, 0.0, 0.0);
    for k in 0..7 {
        sink.at(k as f64, &Vector2::zeros());
        sink.check(0, 0.0, 1.0);
        // Fails at k = 2 and k = 5.
        sink.check(1, if k % 3 == 2 { 2.0 } else { 0.0 }, 1.0);
        if k < 4 {
            sink.check(2, 0.0, 1.0);
        }
    }
    let r = sink.finish().unwrap();
    assert_eq!(r[0].outcome, ClaimOutcome::Held { evaluations: 7 });
    assert!(r[0].holds());
    assert_eq!(
        r[1].outcome,
        ClaimOutcome::Violated {
            violations: 2,
            evaluations: 7
        }
    );
    assert_eq!((r[1].violations(), r[1].evaluations()), (2, 7));
    assert!(!r[1].holds() && r[1].covered());
    assert_eq!(r[1].worst_margin, -1.0);
    assert_eq!(r[2].outcome, ClaimOutcome::Held { evaluations: 4 });
    assert!(!r[2].holds() && !r[2].covered(), "4 < 5 evaluations");
    assert_eq!(r[3].outcome, ClaimOutcome::NotEvaluated);
    assert!(!r[3].holds());
    assert_eq!(r[3].worst_margin, f64::INFINITY);
}

/// A run on which a user's claim is violated reports `Violated` with its counts, and fails the
/// strict verdict.
#[test]
fn a_violated_claim_reports_its_counts() {
    static TIGHT: [ClaimSpec; 2] = [
        ClaimSpec::new("everywhere", "||x|| <= 0 (false off the origin)"),
        FAR.conditional(0),
    ];
    struct Tight;
    impl Certificate<2> for Tight {
        type State = asmc_core::ControllerState<Vector2<f64>, (), f64>;
        type Memory = ();
        fn claims(&self) -> &[ClaimSpec] {
            &TIGHT
        }
        fn lyapunov(&self, _: &FlowPoint<'_, 2, Self::State>) -> f64 {
            0.0
        }
        fn lyapunov_rate(&self, _: &FlowPoint<'_, 2, Self::State>) -> f64 {
            0.0
        }
        fn start(&self, _: &FlowPoint<'_, 2, Self::State>) {}
        fn check(&self, p: &FlowPoint<'_, 2, Self::State>, _: &mut (), sink: &mut ClaimSink) {
            sink.check(0, p.x.norm(), 0.0);
        }
    }
    let mut c = case9();
    c.s0 = Vector2::new(0.5, -0.5);
    let law = law9(&c).unwrap();
    let plant = c.plant.plant();
    let cfg = CheckConfig::new(c.t_end, 0.05).with_constraint(c.bx);
    let r = check_trajectory(&plant, &law, &Tight, plant.state(c.x0()), &cfg).unwrap();
    let e = r.claim("everywhere").unwrap();
    println!("{:?}, {} points", e.outcome, r.points);
    // x(t) != 0 at every record of this run (it starts half way to the walls and the margin
    // reported is -||x||): every evaluation is a violation.
    assert_eq!(
        e.outcome,
        ClaimOutcome::Violated {
            violations: r.points,
            evaluations: r.points
        }
    );
    assert!(e.worst_margin < 0.0 && e.worst_margin == -e.worst_lhs);
    assert!(!r.holds());
    assert_eq!(r.failed(), ["everywhere"]);
}

/// Every outcome, and a report carrying each, round-trips through JSON; the JSON states the
/// outcome, the coverage and the verdict, and a verdict that disagrees with them is rejected.
#[test]
fn outcomes_round_trip_through_serde() {
    let outcomes = [
        (
            ClaimOutcome::Held { evaluations: 3 },
            r#"{"kind":"held","evaluations":3}"#,
        ),
        (
            ClaimOutcome::Violated {
                violations: 1,
                evaluations: 4,
            },
            r#"{"kind":"violated","violations":1,"evaluations":4}"#,
        ),
        (ClaimOutcome::NotEvaluated, r#"{"kind":"not_evaluated"}"#),
    ];
    for (o, json) in outcomes {
        assert_eq!(serde_json::to_string(&o).unwrap(), json);
        assert_eq!(serde_json::from_str::<ClaimOutcome>(json).unwrap(), o);
    }
    for (c, json) in [
        (Coverage::Unconditional, r#"{"kind":"unconditional"}"#),
        (
            Coverage::Conditional { min_evaluations: 2 },
            r#"{"kind":"conditional","min_evaluations":2}"#,
        ),
    ] {
        assert_eq!(serde_json::to_string(&c).unwrap(), json);
        assert_eq!(serde_json::from_str::<Coverage>(json).unwrap(), c);
    }
    // Reports with each outcome, from a sink: the not-evaluated one has non-finite fields.
    let specs = [
        ClaimSpec::new("held", "lhs <= rhs").bound(),
        ClaimSpec::new("violated", "lhs <= rhs"),
        ClaimSpec::new("never", "lhs <= rhs").conditional(0),
    ];
    let mut sink = ClaimSink::new(&specs, 0.0, 0.0);
    sink.at(0.5, &Vector2::new(0.1, 0.2));
    sink.check(0, 0.25, 1.0);
    sink.check(1, 2.0, 1.0);
    let reports = sink.finish().unwrap();
    for r in &reports {
        let json = serde_json::to_string(r).unwrap();
        let back: ClaimReport = serde_json::from_str(&json).unwrap();
        assert_eq!(back.outcome, r.outcome, "{json}");
        assert_eq!(back.coverage, r.coverage);
        assert_eq!(back.holds(), r.holds());
        assert_eq!(serde_json::to_string(&back).unwrap(), json);
        assert!(json.contains(&format!("\"holds\":{}", r.holds())), "{json}");
        if r.outcome != ClaimOutcome::NotEvaluated {
            assert_eq!(&back, r);
        }
        // The verdict is the outcome's and the coverage's: a flipped one does not load.
        let flipped = json.replace(
            &format!("\"holds\":{}", r.holds()),
            &format!("\"holds\":{}", !r.holds()),
        );
        let e = serde_json::from_str::<ClaimReport>(&flipped).unwrap_err();
        assert!(e.to_string().contains("disagrees"), "{e}");
    }
    assert!(reports[2].holds() && reports[2].outcome == ClaimOutcome::NotEvaluated);
}

/// Which of the paper's claims are conditional, and with what coverage: Theorem 1's
/// outside-the-layer (17) and its ultimate bounds (after a time that may exceed the horizon)
/// may never apply; Theorem 2's (27) applies after `Tc` and must be evaluated; (26) applies
/// above the proof's threshold, which the proof's own bound keeps `||e||` below.
#[test]
fn the_papers_conditional_claims_are_declared() {
    let cond = |specs: &[ClaimSpec]| -> Vec<(&str, usize)> {
        specs
            .iter()
            .filter(|s| s.coverage.is_conditional())
            .map(|s| (s.name, s.coverage.min_evaluations()))
            .collect()
    };
    assert_eq!(
        cond(&THEOREM1_CLAIMS),
        [
            ("T1.17.outside_layer", 0),
            ("T1.ultimate.printed", 0),
            ("T1.ultimate.a_posteriori", 0)
        ]
    );
    assert_eq!(
        cond(&THEOREM2_CLAIMS),
        [("T2.27.reading2", 1), ("T2.27.printed", 1), ("T2.26", 0)]
    );
    assert!(asmc_verify::check::GENERIC_CLAIMS
        .iter()
        .all(|s| s.coverage == Coverage::Unconditional));
}

/// Without a box, `invariance` is not checked and so not reported (it cannot count as held);
/// with one it is evaluated at every record.
#[test]
fn invariance_is_reported_only_when_a_box_is_given() {
    let c = case9();
    let law = law9(&c).unwrap();
    let plant = c.plant.plant();
    let free = CheckConfig::new(c.t_end, 0.05);
    let r = check_trajectory(
        &plant,
        &law,
        &User(&CONDITIONAL_0),
        plant.state(c.x0()),
        &free,
    )
    .unwrap();
    let names: Vec<&str> = r.claims.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["everywhere", "far_away", "horizon"]);
    assert!(r.holds(), "{:?}", r.failed());
    let boxed = free.with_constraint(c.bx).with_u_max(1e9);
    let r = check_trajectory(
        &plant,
        &law,
        &User(&CONDITIONAL_0),
        plant.state(c.x0()),
        &boxed,
    )
    .unwrap();
    let names: Vec<&str> = r.claims.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "everywhere",
            "far_away",
            "invariance",
            "horizon",
            "bounded_control"
        ]
    );
    assert_eq!(r.claim("invariance").unwrap().evaluations(), r.points);
    assert_eq!(r.claim("bounded_control").unwrap().evaluations(), r.points);
}
