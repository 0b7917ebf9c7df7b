//! Laws (9) and (21) with the paper's gains on the visual leader-follower formation of Sec. V
//! (`asmc_plants::formation`), in continuous time, both leader scenarios, 60 s (past the
//! leader's step at 39 s in the varying scenario).
//!
//! The actuator is [`ActuatorMode::Gain`]: actual velocities `beta(t) u`, no lag, no delay, so
//! the plant is of the form (1) with a memoryless input (what `run_continuous` requires and
//! Theorems 1-2 assume). The lag/delay actuators are outside the theorems and not tested here.
//!
//! `xdot` for the certificates is the exact image-plane rate (30) (`kinematics::image_rate`)
//! of the relative pose under the latched command: `FormationPlant`'s own
//! `Plant::output_rate`, used as it is (no newtype). It is checked against a
//! central difference of the plant's output along the plant's own vector field.
//!
//! Asserted, with margins printed:
//! - law (9): invariance of the image box and the horizon (Theorem 1 proper is vacuous at the
//!   paper's gains, reading 5; its claims are recorded, not asserted);
//! - law (21): invariance, the horizon, `||e(t)|| < eps_t` throughout (`T2.barrier`), and
//!   `||sigma(t)|| <= eps_t + iota/(1+iota) ||sigma(0)||` for `t >= Tc` (`T2.27.reading2`,
//!   Theorem 2 with reading 2's correction); and the control bound of Theorem 2's proof
//!   (`||e|| <= eps_t q~/(varrho + q~)` hence `K <= q~`, see [`u_bound_21`]); the README's
//!   peaks of `||e||` and margins of reading 2's bound, to the two digits it prints.
use asmc_constraints::LogisticBox;
use asmc_core::{
    barrier_law, leakage_law, BarrierLawParams, ConstraintMap, LeakageLawParams, Model, Plant,
};
use asmc_plants::{ActuatorMode, FormationPlant, FormationState, Scenario};
use asmc_verify::certificate::{Theorem1, Theorem2};
use asmc_verify::check::{check_trajectory, CheckConfig, TrajectoryReport};
use asmc_verify::plant::{Assumptions, BoxParams};
use nalgebra::Vector2;

const T_END: f64 = 60.0;
const RECORD_DT: f64 = 0.05;

/// The formation plant as the library ships it: its exact output rate is
/// `Plant::output_rate`, so no wrapper is needed.
type Formation = FormationPlant<f64>;

fn plant(sc: Scenario) -> Formation {
    let p = FormationPlant::<f64>::paper(sc, ActuatorMode::Gain);
    assert!(p.memoryless_input(), "the gain actuator has no delay");
    p
}

fn bx(p: &Formation) -> BoxParams<2> {
    BoxParams {
        delta1: p.box_lower(),
        delta2: p.box_upper(),
    }
}

/// Assumption 1 for the formation: `||alpha|| <= alpha0(pi) |b_i| / z_i` (Sec. V.A), so
/// `alpha_bar = max |b_i| / z_i` over the run; `beta(t) = 0.75 + 0.25 sin(0.3 t) in [0.5, 1]`.
fn assumptions(p: &Formation, sc: Scenario) -> Assumptions {
    let b_max: f64 = sc
        .leader::<f64>()
        .phases()
        .iter()
        .map(|ph| ph.1.abs())
        .fold(0.0, f64::max);
    let beta = p.params().actuator.beta;
    Assumptions {
        alpha_bar: b_max / p.params().camera.z_i,
        beta_lo: p.model().beta_lo(),
        beta_hi: beta.mean + beta.amplitude.abs(),
    }
}

fn config(p: &Formation) -> CheckConfig<f64, 2> {
    CheckConfig::new(T_END, RECORD_DT).with_constraint(bx(p))
}

fn show(tag: &str, r: &TrajectoryReport) {
    println!(
        "{tag}: stop {}, {} points, {} steps, sup||u|| = {:.4}",
        r.stop_detail, r.points, r.steps, r.u_sup
    );
    for c in &r.claims {
        println!(
            "  {:<22} holds {:<5} margin {:+.4e} at t = {:.2} (lhs {:.4e}, rhs {:.4e}, {} points){}",
            c.name,
            c.holds(),
            c.worst_margin,
            c.worst_t,
            c.worst_lhs,
            c.worst_rhs,
            c.evaluations(),
            c.tightness
                .map(|q| format!(", tightness {q:.3}"))
                .unwrap_or_default()
        );
    }
}

/// Asserts claim `name` holds and was evaluated, at every record when `every_point`; returns
/// its worst margin.
fn assert_claim(tag: &str, r: &TrajectoryReport, name: &str, every_point: bool) -> f64 {
    let c = r
        .claim(name)
        .unwrap_or_else(|| panic!("{tag}: no claim {name}"));
    assert!(
        c.evaluations() > 0,
        "{tag}: {name} was never evaluated: {:?}",
        c.outcome
    );
    assert!(
        c.holds(),
        "{tag}: {name} fails: margin {:.3e} at t = {:.2} (lhs {:.4e}, rhs {:.4e}); stop {}",
        c.worst_margin,
        c.worst_t,
        c.worst_lhs,
        c.worst_rhs,
        r.stop_detail
    );
    if every_point {
        assert_eq!(
            c.evaluations(),
            r.points,
            "{tag}: {name} evaluated at {} of {} points",
            c.evaluations(),
            r.points
        );
    }
    c.worst_margin
}

/// The output rate agrees with a central difference of the output along the plant's vector
/// field (`x(s +/- h f(s))`) at the initial state under a nonzero command, in both phases of
/// the leader.
#[test]
fn output_rate_matches_the_plant_vector_field() {
    for sc in [Scenario::Constant, Scenario::Varying] {
        let p = plant(sc);
        for (t, u) in [
            (1.0, Vector2::new(0.2, -0.1)),
            (45.0, Vector2::new(-0.1, 0.3)),
        ] {
            let s = p.apply_command(t, &p.initial_state(), &u);
            let d = p.derivative(t, &s);
            let h = 1e-6;
            use asmc_core::StateSpace;
            let xp = p.output(t, &s.axpy(h, &d)).unwrap();
            let xm = p.output(t, &s.axpy(-h, &d)).unwrap();
            let fd = (xp - xm) / (2.0 * h);
            let exact = p.output_rate(t, &s).unwrap();
            let err = (fd - exact).norm();
            println!("{sc:?} t = {t}: xdot = {exact:?}, |xdot - central difference| = {err:.2e}");
            assert!(err < 1e-8 * (1.0 + exact.norm()), "{err}");
        }
    }
}

/// Law (9), paper gains, logistic box on the image box: the feature stays in the box for 60 s.
#[test]
fn law9_keeps_the_feature_in_the_image_box() {
    for sc in [Scenario::Constant, Scenario::Varying] {
        let p = plant(sc);
        let map = LogisticBox::new(p.box_lower(), p.box_upper()).unwrap();
        let law = leakage_law(p.model(), map, &LeakageLawParams::paper()).unwrap();
        let cert = Theorem1::new(&law, &assumptions(&p, sc)).unwrap();
        let r = check_trajectory(&p, &law, &cert, p.initial_state(), &config(&p)).unwrap();
        let tag = format!("law (9), {sc:?}");
        println!("{tag}: asserted: invariance, horizon; Theorem 1 claims recorded only (vacuous at the paper's gains)");
        show(&tag, &r);
        let inv = assert_claim(&tag, &r, "invariance", true);
        assert_claim(&tag, &r, "horizon", false);
        assert_eq!(r.stop, "completed");
        println!("{tag}: invariance margin (distance to the nearest wall / width) {inv:.4}");
    }
}

/// A bound on `||u||` implied by Theorem 2 at a point: `u = beta_lo^-1 Phi^-1 Lambda Psi w`,
/// `w = -p kappa - K h ||f|| [e]^0 - Omega [chi]^mu` with the proof's `||e|| <= eps_t q~/(varrho + q~)`,
/// i.e. `K = varrho ||e||/(eps_t - ||e||) <= q~`:
/// `||u|| <= ||Phi^-1|| max_k |J_k| (p ||kappa|| + q~ h ||f|| + ||Omega [chi]^mu||) / beta_lo`.
/// `q~` enters instead of the evaluated `K`, so the bound fails exactly when the gain exceeds
/// what Theorem 2's proof allows.
#[allow(clippy::too_many_arguments)]
fn u_bound_21(
    p: &Formation,
    law: &asmc_core::BarrierLaw<f64, 2, asmc_plants::FormationModel<f64>, LogisticBox<f64, 2>>,
    r: &asmc_core::Evaluation<
        f64,
        2,
        asmc_core::ControllerState<Vector2<f64>, asmc_core::generator::GeneratorState<f64, 2>, ()>,
    >,
    x: &Vector2<f64>,
    t: f64,
    q_tilde: f64,
    omega: &Vector2<f64>,
    mu: f64,
) -> f64 {
    let g = &r.signals;
    let phi = p.model().regressor(x);
    let phi_inv_norm = phi
        .try_inverse()
        .map(|m| m.svd(false, false).singular_values.max())
        .unwrap_or(f64::INFINITY);
    let jac = law.map().jacobian(&g.zeta, t);
    let jmax = jac.abs().max();
    let pk = law.reference().p(t) * g.kappa.norm();
    let drift = Vector2::from_fn(|k, _| omega[k] * g.chi[k].abs().powf(mu)).norm();
    phi_inv_norm * jmax * (pk + q_tilde * g.h * g.f_norm + drift) / law.model().beta_lo()
}

/// Law (21), paper gains: invariance, `||e|| < eps_t` throughout, the note-2 ultimate bound
/// after `Tc`, and `||u||` within Theorem 2's control bound along the whole run.
#[test]
fn law21_theorem2_on_the_formation() {
    for sc in [Scenario::Constant, Scenario::Varying] {
        let p = plant(sc);
        let map = LogisticBox::new(p.box_lower(), p.box_upper()).unwrap();
        let gains = BarrierLawParams::<f64, 2>::paper();
        let law = barrier_law(p.model(), map, &gains).unwrap();
        let a = assumptions(&p, sc);
        let cert = Theorem2::new(&law, &a).unwrap();
        let r = check_trajectory(&p, &law, &cert, p.initial_state(), &config(&p)).unwrap();
        let tag = format!("law (21), {sc:?}");
        println!("{tag}: asserted: invariance, horizon, T2.barrier, T2.27.reading2, the control bound; others recorded only");
        show(&tag, &r);
        let inv = assert_claim(&tag, &r, "invariance", true);
        assert_claim(&tag, &r, "horizon", false);
        assert_eq!(r.stop, "completed");
        let barrier = assert_claim(&tag, &r, "T2.barrier", true);
        let ult = assert_claim(&tag, &r, "T2.27.reading2", false);
        let b = r.claim("T2.barrier").unwrap();
        let n2 = r.claim("T2.27.reading2").unwrap();
        // The README's figures ("peak 0.74 constant, 0.88 varying ... margins 0.28 and 0.14"),
        // to the two digits it prints: the run is deterministic (no noise, no seed).
        let (peak, margin) = match sc {
            Scenario::Constant => (0.74, 0.28),
            Scenario::Varying => (0.88, 0.14),
        };
        assert!(
            (b.worst_lhs - peak).abs() <= 0.005,
            "{tag}: sup||e|| = {} where the README prints {peak}",
            b.worst_lhs
        );
        assert!(
            (ult - margin).abs() <= 0.005,
            "{tag}: reading 2's margin {ult} where the README prints {margin}"
        );
        println!(
            "{tag}: invariance margin {inv:.4}; eps_t - sup||e|| = {barrier:.4e} (sup||e|| = {:.4e}); \
             note-2 bound margin {ult:.4e} (sup_(t>=Tc)||sigma|| = {:.4e} <= {:.4e}, tightness {:.3})",
            b.worst_lhs,
            n2.worst_lhs,
            n2.worst_rhs,
            n2.tightness.unwrap_or(f64::NAN)
        );

        // The control bound, re-run with an observer of every record (the certificate's
        // q~ = max(p*, q*) with p* from the run's own sigma(0)).
        let x0 = p.output(0.0, &p.initial_state()).unwrap();
        let cs0 = asmc_core::FeedbackController::initial_state(&law, 0.0, &x0).unwrap();
        let ev0 = asmc_core::FeedbackController::evaluate(&law, 0.0, &x0, &cs0).unwrap();
        let s0 = ev0.signals.sigma.norm();
        let q_tilde = cert.p_star(s0, 2.0 * gains.tc).max(cert.k.q_star);
        let mut worst = f64::INFINITY;
        let mut worst_at = (0.0, 0.0, 0.0);
        let mut obs = |s: &asmc_core::sim::Sample<'_, f64, 2, FormationState<f64>, _>| {
            let bound = u_bound_21(&p, &law, s.eval, &s.x, s.t, q_tilde, &gains.omega, gains.mu);
            let un = s.eval.u.norm();
            if bound - un < worst {
                worst = bound - un;
                worst_at = (s.t, un, bound);
            }
        };
        let mut ccfg = asmc_core::sim::ContinuousConfig::new(T_END, RECORD_DT).unwrap();
        ccfg.integrator = config(&p).integrator;
        let out =
            asmc_core::sim::run_continuous(&p, &law, &mut obs, p.initial_state(), &ccfg).unwrap();
        assert_eq!(out.stop.name(), "completed");
        println!(
            "{tag}: ||u|| <= Theorem 2 bound: worst margin {worst:.4e} at t = {:.2} (||u|| = {:.4e}, bound {:.4e}); q~ = {q_tilde:.4}",
            worst_at.0, worst_at.1, worst_at.2
        );
        assert!(worst > 0.0, "{tag}: ||u|| exceeds Theorem 2's bound");
    }
}
