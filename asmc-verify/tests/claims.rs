//! The claim machinery itself: strict claims (invariance, the barrier) with zero tolerance,
//! whole states in reports, typed errors for bad claim indices, a posteriori claims flagged in
//! reports, the horizon decided by the stop, and strategies that reject ranges whose low end
//! breaks an assumption.
mod common;

use asmc_core::{FeedbackController, LeakageLawParams};
use asmc_verify::certificate::{
    Certificate, ClaimIndexError, ClaimSink, ClaimSpec, FlowPoint, Theorem2, THEOREM1_CLAIMS,
    THEOREM2_CLAIMS,
};
use asmc_verify::check::{check_trajectory, CheckConfig, GENERIC_CLAIMS};
use asmc_verify::plant::BoxParams;
use asmc_verify::{case::*, strategy::*};
use nalgebra::{SVector, Vector2};

type Case9 = Case<2, LeakageLawParams<f64, 2>>;

/// A law (9) case (the first the deterministic runner drew from the standard space and the
/// informative gains), stored as data.
fn case9() -> Case9 {
    common::stored("law9_standard_0")
}

/// A law (21) case (the first drawn from the standard space and the moderate gains), stored.
fn case21() -> Case<2, asmc_core::BarrierLawParams<f64, 2>> {
    common::stored("law21_standard_0")
}

/// A strict claim fails at equality and when violated by less than the tolerance; a
/// non-strict one holds within the tolerance.
#[test]
fn strict_claims_have_zero_tolerance() {
    let specs = [
        ClaimSpec::new("strict", "lhs < rhs").strict(),
        ClaimSpec::new("loose", "lhs <= rhs"),
    ];
    for (lhs, rhs, strict_holds) in [
        (1.0, 1.0, false),
        (1.0 + 1e-12, 1.0, false),
        (1.0 - 1e-12, 1.0, true),
    ] {
        let mut sink = ClaimSink::new(&specs, 1e-9, 1e-6);
        sink.at(0.0, &Vector2::zeros());
        sink.check(0, lhs, rhs);
        sink.check(1, lhs, rhs);
        let r = sink.finish().unwrap();
        assert_eq!(r[0].holds(), strict_holds, "strict {lhs} < {rhs}");
        assert!(r[0].strict && !r[1].strict);
        assert!(r[1].holds(), "loose {lhs} <= {rhs} within tolerance");
    }
    assert!(GENERIC_CLAIMS[0].is_strict, "invariance is strict");
    assert!(THEOREM2_CLAIMS[0].is_strict, "T2.barrier is strict");
}

/// `worst_x` keeps every component for `N > 8`.
#[test]
fn reports_keep_the_whole_state() {
    let specs = [ClaimSpec::new("c", "lhs <= rhs")];
    let mut sink = ClaimSink::new(&specs, 0.0, 0.0);
    let x = SVector::<f64, 11>::from_fn(|i, _| i as f64 + 0.5);
    sink.at(1.0, &x);
    sink.check(0, 1.0, 0.0);
    let r = sink.finish().unwrap();
    assert_eq!(r[0].worst_x, x.as_slice().to_vec());
}

/// A check of an index the sink does not have is a typed error, not a panic.
#[test]
fn bad_claim_index_is_an_error() {
    let specs = [ClaimSpec::new("c", "lhs <= rhs")];
    let mut sink = ClaimSink::new(&specs, 0.0, 0.0);
    sink.at(0.0, &Vector2::zeros());
    assert_eq!(
        sink.try_check(3, 0.0, 1.0),
        Err(ClaimIndexError {
            index: 3,
            claims: 1
        })
    );
    sink.check(0, 0.0, 1.0);
    sink.check(7, 0.0, 1.0);
    // The first bad index is the one kept.
    assert_eq!(sink.error().unwrap().index, 3);
    let e = sink.finish().unwrap_err();
    assert!(e.to_string().contains("claim index 3"), "{e}");
}

/// A certificate with one claim that checks index `self.0`.
struct BadIndex(usize);
const ONE: [ClaimSpec; 1] = [ClaimSpec::new("one", "0 <= 1")];
impl Certificate<2> for BadIndex {
    type State = asmc_core::ControllerState<Vector2<f64>, (), f64>;
    type Memory = ();
    fn claims(&self) -> &[ClaimSpec] {
        &ONE
    }
    fn lyapunov(&self, _: &FlowPoint<'_, 2, Self::State>) -> f64 {
        0.0
    }
    fn lyapunov_rate(&self, _: &FlowPoint<'_, 2, Self::State>) -> f64 {
        0.0
    }
    fn start(&self, _: &FlowPoint<'_, 2, Self::State>) {}
    fn check(&self, _: &FlowPoint<'_, 2, Self::State>, _: &mut (), sink: &mut ClaimSink) {
        sink.check(self.0, 0.0, 1.0);
    }
}

/// Through the checker: an out-of-range index is `Err`, including the index of a generic
/// claim (`invariance` follows the certificate's claims and is closed to it).
#[test]
fn checker_reports_a_certificate_with_a_bad_index() {
    let c = case9();
    let law = law9(&c).unwrap();
    let plant = c.plant.plant();
    let cfg = CheckConfig::new(0.5, 0.05).with_constraint(c.bx);
    let ok = check_trajectory(&plant, &law, &BadIndex(0), plant.state(c.x0()), &cfg);
    assert!(ok.unwrap().claim("one").unwrap().holds());
    for i in [1, 5] {
        let e =
            check_trajectory(&plant, &law, &BadIndex(i), plant.state(c.x0()), &cfg).unwrap_err();
        println!("index {i}: {e}");
        assert!(e.to_string().contains("claim index"), "{e}");
    }
}

/// A start exactly on a wall, or outside it by less than the inequality tolerance, fails
/// invariance (and the horizon: the run stopped), for both the constrained law (9) and law (19).
#[test]
fn a_point_on_the_wall_fails_invariance() {
    let cfg = common::check_config();
    for s0 in [
        Vector2::new(1.0, 0.0),
        Vector2::new(0.0, -1.0),
        Vector2::new(1.0 + 1e-12, 0.0),
    ] {
        let mut c = case9();
        c.s0 = s0;
        for (law, r) in [
            ("(9)", verify_law9(&c, &cfg).unwrap()),
            ("(19)", verify_law19(&c, &cfg).unwrap()),
        ] {
            let inv = r.trajectory.claim("invariance").unwrap();
            println!(
                "law {law}, x0 = {:?}: invariance holds {} margin {:e}; stop {}",
                c.x0(),
                inv.holds(),
                inv.worst_margin,
                r.trajectory.stop_detail
            );
            assert!(inv.outcome.is_violated(), "law {law}: {inv:?}");
            let h = r.trajectory.claim("horizon").unwrap();
            assert!(h.outcome.is_violated(), "law {law}: {h:?}");
        }
    }
    // The margin is positive exactly inside.
    let b = BoxParams {
        delta1: Vector2::new(-1.0, -1.0),
        delta2: Vector2::new(1.0, 2.0),
    };
    assert_eq!(b.margin(&Vector2::new(1.0, 0.0)), 0.0);
    assert!(b.margin(&Vector2::new(1.0 - f64::EPSILON, 0.0)) > 0.0);
    assert!(b.margin(&Vector2::new(0.0, 2.0 + 1e-15)) < 0.0);
    assert!(b.contains_strictly(&Vector2::new(0.0, 1.9)));
    assert!(!b.contains_strictly(&Vector2::new(-1.0, 0.0)));
}

/// `T2.barrier` fails at `||e|| = eps_t` and just above it, holds just below: the evaluation at
/// `x(0)` of law (21) with `e` overwritten, checked by Theorem 2's certificate.
#[test]
fn barrier_claim_is_strict() {
    let c = case21();
    let law = law21(&c).unwrap();
    let cert = Theorem2::new(&law, &c.plant.assumptions()).unwrap();
    let x0 = c.x0();
    let cs = law.initial_state(0.0, &x0).unwrap();
    let ev0 = law.evaluate(0.0, &x0, &cs).unwrap();
    let eps_t = cert.k.eps_t;
    for (en, holds) in [
        (eps_t, false),
        (eps_t * (1.0 + 1e-12), false),
        (eps_t * (1.0 - 1e-12), true),
    ] {
        let mut ev = ev0;
        ev.signals.e = Vector2::new(en, 0.0);
        let p = FlowPoint {
            t: 0.0,
            x: x0,
            xdot: Vector2::zeros(),
            eval: &ev,
        };
        let mut mem = cert.start(&p);
        let mut sink = ClaimSink::new(cert.claims(), 1e-9, 1e-6);
        sink.at(0.0, &x0);
        cert.check(&p, &mut mem, &mut sink);
        let r = sink.finish().unwrap();
        assert_eq!(r[0].name, "T2.barrier");
        assert_eq!(r[0].holds(), holds, "||e|| = {en:e}, eps_t = {eps_t}");
    }
}

/// The envelope and ultimate bound with the layer term are flagged trajectory-dependent (a
/// posteriori) in the specs, in the reports and in their JSON; the printed ones are not.
#[test]
fn a_posteriori_claims_are_flagged_in_reports() {
    for (i, s) in THEOREM1_CLAIMS.iter().enumerate() {
        assert_eq!(s.is_a_posteriori, i >= 6, "{}", s.name);
        if s.is_a_posteriori {
            assert!(s.name.ends_with("a_posteriori") && s.statement.starts_with("A POSTERIORI"));
        }
    }
    let mut c = case9();
    c.t_end = 1.0;
    let r = verify_law9(&c, &common::check_config()).unwrap();
    let env = r.trajectory.claim("T1.envelope.a_posteriori").unwrap();
    let ult = r.trajectory.claim("T1.ultimate.a_posteriori").unwrap();
    assert!(env.a_posteriori && ult.a_posteriori);
    assert!(
        !r.trajectory
            .claim("T1.envelope.printed")
            .unwrap()
            .a_posteriori
    );
    let json = serde_json::to_string(env).unwrap();
    assert!(json.contains("\"a_posteriori\":true"), "{json}");
    // A completed run holds the horizon.
    assert_eq!(r.trajectory.stop, "completed");
    assert!(r.trajectory.claim("horizon").unwrap().holds());
}

#[test]
#[should_panic(expected = "half_width")]
fn boxes_reject_a_zero_half_width() {
    let _ = boxes::<2>(0.0..=1.0);
}

#[test]
#[should_panic(expected = "beta_lo")]
fn input_gains_reject_beta_lo_zero() {
    let _ = input_gains(0.0..=1.0, 1.0..=2.0);
}

#[test]
#[should_panic(expected = "mu")]
fn leakage_gains_reject_mu_zero() {
    let mut g = LeakageGainSpace::informative();
    g.mu = 0.0..=1.0;
    let _ = leakage_gains::<2>(&g);
}

/// Every rule, without panicking.
#[test]
fn spaces_validate_their_ranges() {
    assert!(CaseSpace::standard().validate().is_ok());
    assert!(LeakageGainSpace::informative().validate().is_ok());
    assert!(BarrierGainSpace::moderate().validate().is_ok());
    let mut s = CaseSpace::standard();
    s.half_width = 0.0..=1.0;
    assert!(s.validate().unwrap_err().to_string().contains("half_width"));
    let mut s = CaseSpace::standard();
    s.beta_ratio = 0.5..=2.0;
    assert!(s.validate().is_err());
    let mut s = CaseSpace::standard();
    s.alpha_bar = 0.0..=0.5;
    assert!(s.validate().is_err());
    let mut g = LeakageGainSpace::informative();
    g.kbar0 = 0.0..=1.0;
    assert!(g.validate().is_err());
    let mut b = BarrierGainSpace::moderate();
    b.mu = 0.5..=1.5;
    assert!(b.validate().is_err());
    let mut b = BarrierGainSpace::moderate();
    b.varrho = 0.0..=1.0;
    assert!(b.validate().is_err());
    assert!(check_range("x", &(1.0..=0.5), RangeRule::Finite).is_err());
    assert!(check_range("x", &(f64::NAN..=0.5), RangeRule::Finite).is_err());
}
