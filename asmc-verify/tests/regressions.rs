//! The counterexamples the framework found, hard-coded as plain tests (independent of
//! proptest's regression files and of the falsifier's search): on each, the printed claim
//! FAILS (negative worst margin) and the corrected claim HOLDS, margins printed.
mod common;

use asmc_core::{BarrierLawParams, LeakageLawParams};
use asmc_verify::case::*;
use asmc_verify::certificate::{ClaimOutcome, ClaimReport};

type Case9 = Case<2, LeakageLawParams<f64, 2>>;
type Case21 = Case<2, BarrierLawParams<f64, 2>>;

/// Found by `falsifier_breaks_printed_17_inside_the_layer` (Nelder-Mead, 300 runs, seed 7).
const FALSIFIER_SEED7_17: &str = r#"{"bx":{"delta1":[-0.22895824495007672,-0.4328247086881767],"delta2":[0.8304269645143494,0.3988093027239821]},"s0":[0.29052639792211027,0.17249200715493518],"plant":{"alpha0_gain":2.903542080268131,"perturbation":{"alpha_bar":0.05,"level_before":0.23459048941702698,"level_after":0.5503555727459755,"step_time":6.928045944429017,"terms":[{"amp":[-0.10653675345085756,0.6828648789192824],"freq":0.6927755720312292,"phase":[5.622038391545579,3.7645191814971883],"coupling":2.8323605298354977},{"amp":[-0.09668460519111555,-0.88812987531496],"freq":1.3386830705907227,"phase":[0.4250761683164284,3.628367693970459],"coupling":1.1497205293773558},{"amp":[0.3785114005128385,0.11164181135964424],"freq":1.9226461663481107,"phase":[1.4213598634515183,5.598188921024518],"coupling":2.317874181932446}]},"input_gain":{"beta_lo":0.5763498170140503,"beta_hi":0.5763498170140503,"freq":1.8786260697614539,"phase":3.0585723989313363,"coupling":1.973570572456439},"regressor":{"scale":[1.690729008547865,1.6383870202026156],"r":0.10588944882355887,"coupling":[1.1360514110358237,0.7386950092418283,0.3372974211456902,1.106534514708631],"phase":[6.282771026045338,4.533720355809104,4.164195181706166,0.1315277072197565]}},"gains":{"omega":[0.9770408133028388,0.6288875702488852],"mu":0.6282013179289858,"gamma":[0.7803550032182137,0.0,0.0,0.9805195856659948],"eta":2.9918560158357033,"rho":2.343965048690656,"eps":1.0,"kbar0":3.0},"t_end":20.0}"#;

/// Shrunk by proptest in `proptest_shrinks_a_counterexample_to_printed_17`
/// (`alpha_bar = 0.01`, `beta = beta_lo = 0.3`, `x(0) = 0`).
const SHRUNK_17: &str = r#"{"bx":{"delta1":[-0.2,-0.8351737950716153],"delta2":[0.7686282402937652,0.2]},"s0":[0.0,0.0],"plant":{"alpha0_gain":0.0,"perturbation":{"alpha_bar":0.01,"level_before":0.7763343099438113,"level_after":0.0,"step_time":12.44175708604119,"terms":[{"amp":[0.3914996917607762,0.0],"freq":0.0,"phase":[5.8467278131590135,0.0],"coupling":0.0},{"amp":[-0.9519153005078203,0.0],"freq":0.0,"phase":[4.822918792190781,0.0],"coupling":0.0},{"amp":[0.0,0.0],"freq":0.0,"phase":[0.0,0.0],"coupling":0.0}]},"input_gain":{"beta_lo":0.3,"beta_hi":0.3,"freq":0.0,"phase":0.0,"coupling":0.0},"regressor":{"scale":[1.0,1.0],"r":0.0,"coupling":[0.0,0.0,0.0,0.0],"phase":[0.0,0.0,0.0,0.0]}},"gains":{"omega":[0.1,0.1],"mu":0.6,"gamma":[0.5,0.0,0.0,0.5],"eta":1.0,"rho":1.0,"eps":0.5,"kbar0":1.0},"t_end":20.0}"#;

/// Shrunk by proptest in `printed_27_is_falsified`.
const SHRUNK_27: &str = r#"{"bx":{"delta1":[-0.2,-0.2],"delta2":[0.2,0.2]},"s0":[0.0,0.5944881571249062],"plant":{"alpha0_gain":0.0,"perturbation":{"alpha_bar":0.5827082694162175,"level_before":0.0,"level_after":0.8151739826799431,"step_time":0.0,"terms":[{"amp":[0.0,0.0],"freq":0.0,"phase":[0.0,0.0],"coupling":0.0},{"amp":[0.0,0.0],"freq":0.0,"phase":[0.0,0.0],"coupling":0.0},{"amp":[0.0,-0.5631411965478546],"freq":1.6670998305265565,"phase":[0.0,0.0],"coupling":0.0}]},"input_gain":{"beta_lo":0.3,"beta_hi":0.3,"freq":0.0,"phase":0.0,"coupling":0.0},"regressor":{"scale":[1.0,1.0],"r":0.0,"coupling":[0.0,0.0,0.0,0.0],"phase":[0.0,0.0,0.0,0.0]}},"gains":{"omega":[0.05,0.05],"mu":0.6,"iota":0.36911264289229806,"tc":1.0,"eps_t":0.2,"varrho":0.01,"p_form":"ThetaDot","policy":"Reject"},"t_end":20.0}"#;

/// Shrunk by proptest in `shrunk_law19_exit_is_contained_by_law9`.
const SHRUNK_19_EXIT: &str = r#"{"bx":{"delta1":[-0.1,-0.1],"delta2":[0.1,0.1]},"s0":[0.0,0.0],"plant":{"alpha0_gain":0.0,"perturbation":{"alpha_bar":1.4835820308989573,"level_before":0.0,"level_after":0.8654369829645672,"step_time":0.0,"terms":[{"amp":[0.0,0.0],"freq":0.0,"phase":[0.0,0.0],"coupling":0.0},{"amp":[0.0,0.0],"freq":0.0,"phase":[0.0,0.0],"coupling":0.0},{"amp":[0.0,0.5022768621039005],"freq":0.0,"phase":[0.0,4.89613706373769],"coupling":0.0}]},"input_gain":{"beta_lo":0.3,"beta_hi":0.3,"freq":0.0,"phase":0.0,"coupling":0.0},"regressor":{"scale":[1.0,1.0],"r":0.0,"coupling":[0.0,0.0,0.0,0.0],"phase":[0.0,0.0,0.0,0.0]}},"gains":{"omega":[0.1,0.1],"mu":0.6,"gamma":[0.5,0.0,0.0,0.5],"eta":1.0,"rho":1.0,"eps":0.02,"kbar0":0.01},"t_end":20.0}"#;

/// Corrected Theorem 1 claims (and the generic ones) that must hold; the envelope and
/// ultimate bound among them are trajectory-dependent (a posteriori).
const T1_CORRECTED: [&str; 7] = [
    "T1.17.outside_layer",
    "T1.17.layer_exact",
    "T1.17.layer_quarter",
    "T1.envelope.a_posteriori",
    "T1.ultimate.a_posteriori",
    "invariance",
    "horizon",
];

fn fails(tag: &str, c: &ClaimReport) {
    println!(
        "{tag}: {} FAILS: margin {:+.4e} at t = {:.3} (lhs {:.4e} > rhs {:.4e}), {} of {} points",
        c.name,
        c.worst_margin,
        c.worst_t,
        c.worst_lhs,
        c.worst_rhs,
        c.violations(),
        c.evaluations()
    );
    assert!(
        c.outcome.is_violated() && c.worst_margin < 0.0,
        "{tag}: {c:?}"
    );
}

fn holds(tag: &str, c: &ClaimReport) {
    println!(
        "{tag}: {} holds: margin {:+.4e} at t = {:.3} (lhs {:.4e}, rhs {:.4e}), {} points",
        c.name,
        c.worst_margin,
        c.worst_t,
        c.worst_lhs,
        c.worst_rhs,
        c.evaluations()
    );
    assert!(c.holds() && c.evaluations() > 0, "{tag}: {c:?}");
}

fn check_17(tag: &str, json: &str) {
    let case: Case9 = serde_json::from_str(json).unwrap();
    let r = verify_law9(&case, &common::check_config()).unwrap();
    let t = &r.trajectory;
    let printed = t.claim("T1.17.printed").unwrap();
    fails(tag, printed);
    // The violation is inside the boundary layer.
    let x = nalgebra::Vector2::new(printed.worst_x[0], printed.worst_x[1]);
    println!("{tag}: worst point x = {x:?}, eps = {}", case.gains.eps);
    common::assert_violations_inside_layer(tag, t);
    for name in T1_CORRECTED {
        let c = t.claim(name).unwrap();
        if name == "T1.17.outside_layer" && c.outcome == ClaimOutcome::NotEvaluated {
            // Conditional claim: the run never left the layer, so it did not apply.
            assert!(c.holds(), "declared conditional(0): {c:?}");
            println!("{tag}: {name} not applicable (||sigma|| < eps throughout)");
            continue;
        }
        holds(tag, c);
    }
}

#[test]
fn falsifier_seed7_breaks_printed_17_and_corrected_holds() {
    check_17("falsifier seed 7", FALSIFIER_SEED7_17);
}

#[test]
fn shrunk_case_breaks_printed_17_and_corrected_holds() {
    check_17("proptest-shrunk (17)", SHRUNK_17);
}

#[test]
fn shrunk_case_breaks_printed_27_and_reading2_holds() {
    let case: Case21 = serde_json::from_str(SHRUNK_27).unwrap();
    let r = verify_law21(&case, &common::check_config()).unwrap();
    let t = &r.trajectory;
    let tag = "proptest-shrunk (27)";
    fails(tag, t.claim("T2.27.printed").unwrap());
    for name in [
        "T2.27.reading2",
        "T2.barrier",
        "T2.proof_bound",
        "invariance",
        "horizon",
    ] {
        holds(tag, t.claim(name).unwrap());
    }
}

#[test]
fn shrunk_case_law19_leaves_the_box_law9_does_not() {
    let case: Case9 = serde_json::from_str(SHRUNK_19_EXIT).unwrap();
    let cfg = common::check_config();
    let r19 = verify_law19(&case, &cfg).unwrap();
    fails(
        "law (19) on the shrunk case",
        r19.trajectory.claim("invariance").unwrap(),
    );
    let r9 = verify_law9(&case, &cfg).unwrap();
    let inv = r9.trajectory.claim("invariance").unwrap();
    holds("law (9) on the same case", inv);
    assert_eq!(inv.evaluations(), r9.trajectory.points, "at every record");
}
