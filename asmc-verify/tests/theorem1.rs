//! Theorem 1 for law (9) on random plants: the claims as printed, the counterexamples the
//! framework finds, and the corrected statements.
mod common;

use asmc_core::FeedbackController;
use asmc_verify::certificate::{Certificate, ClaimOutcome, FlowPoint, Theorem1, Theorem1Constants};
use asmc_verify::falsify::{minimize, perturbation_point, perturbation_search, SearchConfig};
use asmc_verify::{case::*, strategy::*};
use proptest::prelude::*;
use proptest::test_runner::{TestError, TestRunner};

/// The claims that must hold on every admissible case (what is actually true). The envelope
/// and ultimate bound with the layer term are trajectory-dependent (a posteriori) bounds.
const TRUE_CLAIMS: [&str; 7] = [
    "T1.17.outside_layer",
    "T1.17.layer_exact",
    "T1.17.layer_quarter",
    "T1.envelope.a_posteriori",
    "T1.ultimate.a_posteriori",
    "invariance",
    "horizon",
];

/// Every true claim holds (never violated, covered), and each conditional one was evaluated or
/// its condition provably never arose on the case:
/// - `T1.17.outside_layer` (`||sigma|| >= eps`) not evaluated: then `||sigma(0)|| < eps`;
/// - `T1.ultimate.a_posteriori` (`t >= ln(V0 (omega1 - omega2)/c(t))/omega2`) not evaluated:
///   then the horizon is shorter than the printed `ln(V0/Theta)/omega2` (`c(t) >= rho q*^2/2`);
///
/// and the unconditional ones were evaluated at every point they apply to: (17) with the layer
/// term and invariance at every record, the a posteriori envelope at every record after `t0`.
fn assert_true_claims(
    case: &Case<2, asmc_core::LeakageLawParams<f64, 2>>,
    r: &Report<2, asmc_core::LeakageLawParams<f64, 2>>,
) -> Result<(), TestCaseError> {
    let t = &r.trajectory;
    for name in TRUE_CLAIMS {
        let c = t.claim(name).unwrap();
        prop_assert!(
            c.holds(),
            "{name} fails ({:?}): margin {:.3e} at t = {:.3}, x = {:?} (lhs {:.3e}, rhs {:.3e})",
            c.outcome,
            c.worst_margin,
            c.worst_t,
            c.worst_x,
            c.worst_lhs,
            c.worst_rhs
        );
    }
    for name in ["T1.17.layer_exact", "T1.17.layer_quarter", "invariance"] {
        let n = t.claim(name).unwrap().evaluations();
        prop_assert_eq!(
            n,
            t.points,
            "{} evaluated at {} of {} points",
            name,
            n,
            t.points
        );
    }
    let env = t.claim("T1.envelope.a_posteriori").unwrap().evaluations();
    prop_assert_eq!(env, t.points - 1, "envelope after t0");
    let (sigma0, v0, k) = initial_lyapunov(case);
    if t.claim("T1.17.outside_layer").unwrap().outcome == ClaimOutcome::NotEvaluated {
        prop_assert!(
            sigma0 < case.gains.eps,
            "outside_layer never evaluated, yet ||sigma(0)|| = {sigma0} >= eps = {}",
            case.gains.eps
        );
    }
    if t.claim("T1.ultimate.a_posteriori").unwrap().outcome == ClaimOutcome::NotEvaluated {
        let printed_time = (v0 / k.theta).ln() / k.omega2;
        prop_assert!(
            case.t_end < printed_time,
            "ultimate.a_posteriori never evaluated, yet t_end = {} >= ln(V0/Theta)/omega2 = {printed_time}",
            case.t_end
        );
    }
    Ok(())
}

/// `||sigma(0)||`, `V(0)` and Theorem 1's constants for a case of law (9), from the law's own
/// evaluation at `x(0)`.
fn initial_lyapunov(
    case: &Case<2, asmc_core::LeakageLawParams<f64, 2>>,
) -> (f64, f64, Theorem1Constants) {
    let law = law9(case).unwrap();
    let cert = Theorem1::new(&law, &case.plant.assumptions()).unwrap();
    let x0 = case.x0();
    let cs = law.initial_state(0.0, &x0).unwrap();
    let ev = law.evaluate(0.0, &x0, &cs).unwrap();
    let p = FlowPoint {
        t: 0.0,
        x: x0,
        xdot: nalgebra::Vector2::zeros(),
        eval: &ev,
    };
    (ev.signals.sigma.norm(), cert.lyapunov(&p), cert.k)
}

/// Over random plants, perturbations (Assumption 1), initial states and informative gains
/// (`common::CENTRAL_CASES` cases, `ASMC_CASES` for more): the corrected inequalities, the
/// trajectory-dependent (a posteriori) envelope and ultimate bound hold, the box is invariant;
/// and the README's "Theorem 1's ultimate bound `varpi`: not falsified, tightness 0.08-0.94":
/// the printed ultimate bound is never violated, and where it applies its tightness (worst
/// `||sigma||` over `varpi`) reaches above 0.5 on at least one case (the bound is not loose by
/// orders of magnitude everywhere). The smallest tightness is a property of the draw, not of
/// the law (a fresh seed gave 0.0027: a case whose `sigma` settles far inside the bound), so
/// it is printed, not asserted.
#[test]
fn law9_corrected_theorem1_holds() {
    let strat = cases::<2, _>(
        &CaseSpace::standard(),
        leakage_gains::<2>(&LeakageGainSpace::informative()),
    );
    let mut runner = TestRunner::new(common::config(
        common::CENTRAL_CASES,
        "proptest-regressions/theorem1.txt",
    ));
    let tightness = std::cell::RefCell::new(Vec::new());
    runner
        .run(&strat, |case| {
            let r = verify_law9(&case, &common::check_config()).unwrap();
            assert_true_claims(&case, &r)?;
            let printed = r.trajectory.claim("T1.ultimate.printed").unwrap();
            prop_assert!(!printed.outcome.is_violated(), "{printed:?}");
            if printed.evaluations() > 0 {
                tightness.borrow_mut().push(printed.tightness.unwrap());
            }
            Ok(())
        })
        .unwrap();
    let t = tightness.into_inner();
    let (lo, hi) = t.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &q| {
        (lo.min(q), hi.max(q))
    });
    println!(
        "printed ultimate bound: evaluated on {} cases, tightness {lo:.3}-{hi:.3}",
        t.len()
    );
    assert!(!t.is_empty(), "the printed ultimate bound never applied");
    assert!(
        hi > 0.5,
        "tightness {lo}-{hi}: the bound is loose on every case"
    );
}

/// A base case for the boundary-layer counterexample: wide layer, large initial gain, small
/// perturbation bound, `beta = beta_lo`.
/// Built on the stored first draw of the standard space and the informative gains.
fn layer_base() -> Case<2, asmc_core::LeakageLawParams<f64, 2>> {
    let mut base: Case<2, asmc_core::LeakageLawParams<f64, 2>> = common::stored("law9_standard_0");
    base.gains.eps = 1.0;
    base.gains.kbar0 = 3.0;
    base.plant.perturbation.alpha_bar = 0.05;
    base.plant.input_gain.beta_hi = base.plant.input_gain.beta_lo;
    base
}

/// The falsifier (Nelder-Mead, then (1+1)-ES restarts, over the perturbation and x(0); 300 runs, seed 7) drives the
/// printed (17) below zero inside the boundary layer; on the case it finds, the corrected
/// inequalities hold.
#[test]
fn falsifier_breaks_printed_17_inside_the_layer() {
    let base = layer_base();
    let cfg = common::check_config();
    let res = minimize(
        &perturbation_point(&base, 0.9),
        |z| {
            let r = verify_law9(&perturbation_search(&base, z, 0.9), &cfg).unwrap();
            r.trajectory.claim("T1.17.printed").unwrap().worst_margin
        },
        &SearchConfig::new(common::case_count(300).max(300) as usize, 7),
    );
    assert!(
        res.start_value > 0.0,
        "the base case satisfies (17): {}",
        res.start_value
    );
    assert!(res.best_value < 0.0, "no counterexample found: {res:?}");
    let found = perturbation_search(&base, &res.best_z, 0.9);
    let r = verify_law9(&found, &cfg).unwrap();
    let printed = r.trajectory.claim("T1.17.printed").unwrap();
    assert!(printed.outcome.is_violated(), "{printed:?}");
    let eps = found.gains.eps;
    let x = nalgebra::Vector2::new(printed.worst_x[0], printed.worst_x[1]);
    println!(
        "(17) printed: Vdot = {:.4e} > {:.4e} at t = {:.2}, x = {x:?}, eps = {eps}; start margin {:.3e}, found {:.3e} in {} runs",
        printed.worst_lhs, printed.worst_rhs, printed.worst_t, res.start_value, res.best_value, res.evaluations
    );
    // The violation is inside the layer: outside it (17) holds.
    common::assert_violations_inside_layer("falsifier seed 7", &r.trajectory);
    assert_true_claims(&found, &r).unwrap();
    // The report replays: serialize, deserialize, re-run, same margin.
    let json = serde_json::to_string(&r).unwrap();
    let back: Report<2, asmc_core::LeakageLawParams<f64, 2>> = serde_json::from_str(&json).unwrap();
    let again = verify_law9(&back.case, &cfg).unwrap();
    let replayed = again
        .trajectory
        .claim("T1.17.printed")
        .unwrap()
        .worst_margin;
    assert!(
        (replayed - printed.worst_margin).abs() <= 1e-9 * printed.worst_margin.abs(),
        "{replayed} vs {}",
        printed.worst_margin
    );
}

/// Random sampling with proptest also finds (and shrinks) a counterexample to the printed (17)
/// in a space with wide layers and large initial gains; the shrunk case is kept in
/// `proptest-regressions/theorem1_printed.txt` and replayed first. On it the corrected claims hold.
#[test]
fn proptest_shrinks_a_counterexample_to_printed_17() {
    let mut space = CaseSpace::standard();
    space.alpha_bar = 0.01..=0.1;
    space.beta_ratio = 1.0..=1.05;
    let mut g = LeakageGainSpace::informative();
    g.eps = 0.5..=1.0;
    g.kbar0 = 1.0..=3.0;
    let strat = cases::<2, _>(&space, leakage_gains::<2>(&g));
    let cfg = common::check_config();
    let mut runner = TestRunner::new(common::config(
        64,
        "proptest-regressions/theorem1_printed.txt",
    ));
    let result = runner.run(&strat, |case| {
        let r = verify_law9(&case, &cfg).unwrap();
        let c = r.trajectory.claim("T1.17.printed").unwrap();
        prop_assert!(
            c.holds(),
            "margin {:.3e} at t = {:.2}",
            c.worst_margin,
            c.worst_t
        );
        Ok(())
    });
    match result {
        Err(TestError::Fail(why, case)) => {
            println!(
                "shrunk counterexample to (17): {why}\n{}",
                serde_json::to_string(&case).unwrap()
            );
            let r = verify_law9(&case, &cfg).unwrap();
            let printed = r.trajectory.claim("T1.17.printed").unwrap();
            assert!(printed.outcome.is_violated(), "{printed:?}");
            assert_true_claims(&case, &r).unwrap();
        }
        other => panic!("expected a counterexample to the printed (17), got {other:?}"),
    }
}

/// The printed ultimate bound is vacuous at the paper's gains (reading 5): omega1 = 2.5e-5 and
/// varpi / q* = sqrt(rho/(omega1 - omega2)) is in the thousands.
#[test]
fn paper_gains_make_the_bound_vacuous() {
    let k = asmc_verify::certificate::Theorem1Constants::new(0.0005, 0.025, 500.0, 0.1, 1.0, 0.5);
    assert!((k.omega1 - 2.5e-5).abs() < 1e-12, "{}", k.omega1);
    // The README's "varpi/q* ≈ 6,325": sqrt(rho/(omega1 - omega2)) = sqrt(500/1.25e-5).
    let closed_form = (500.0f64 / 1.25e-5).sqrt();
    assert!(
        (k.varpi - closed_form).abs() < 1e-6 * closed_form,
        "varpi/q* = {}, closed form {closed_form}",
        k.varpi
    );
    assert!((k.varpi - 6325.0).abs() < 1.0, "varpi/q* = {}", k.varpi);
}
