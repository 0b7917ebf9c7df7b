//! The time-base generator (20), (22): closed form, integrators, the printed form, restarts,
//! validation, and the generator inside a running controller.

use asmc_constraints::IdentityMap;
use asmc_core::sim::{
    integrate, run_continuous, run_sampled, ContinuousConfig, Integrator, SampledConfig, StepStats,
};
use asmc_core::{
    barrier_law, BarrierLawParams, FnModel, GeneratorState, OutputLost, PForm, PerfectSensor,
    Plant, Reference, TimeBaseGenerator,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

type V2 = Vector2<f64>;

fn gen(tc: f64, iota: f64) -> TimeBaseGenerator<f64> {
    TimeBaseGenerator::new(tc, iota, PForm::ThetaDot).unwrap()
}

/// Integrates the generator alone from `s0` over `[t0, t1]`.
fn run_gen(
    g: &TimeBaseGenerator<f64>,
    m: &Integrator<f64>,
    t0: f64,
    t1: f64,
    s0: GeneratorState<f64, 2>,
) -> GeneratorState<f64, 2> {
    let mut h = 0.0;
    let mut stats = StepStats::default();
    integrate::<f64, _, (), _, _>(
        m,
        t0,
        t1,
        s0,
        &mut h,
        &mut stats,
        |t, s| Ok(Reference::<f64, 2>::state_derivative(g, t, s)),
        |_, _| Ok(false),
    )
    .unwrap()
}

/// Largest relative error of the integrated generator against the closed form on a grid.
fn max_rel_error(g: &TimeBaseGenerator<f64>, m: &Integrator<f64>, t_end: f64, dt: f64) -> f64 {
    let k0 = V2::new(2.0, -1.5);
    let mut s = Reference::<f64, 2>::initial_state(g, 0.0, &k0);
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    let n = (t_end / dt).round() as usize;
    for i in 1..=n {
        let tn = dt * i as f64;
        s = run_gen(g, m, t, tn, s);
        t = tn;
        let exact = g.closed_form(&k0, t);
        worst = worst.max((s.kappa - exact).norm() / exact.norm());
    }
    worst
}

#[test]
fn profile_endpoints_and_lemma2() {
    let g = gen(10.0, 0.1);
    assert_eq!(g.theta(0.0), 0.0);
    assert!((g.theta(10.0) - 1.0).abs() < 1e-15);
    assert_eq!(g.theta(25.0), 1.0);
    assert_eq!(g.theta(-1.0), 0.0);
    assert_eq!(g.theta_dot(0.0), 0.0);
    assert_eq!(g.theta_dot(10.0), 0.0);
    // Lemma 2: kappa(Tc) = iota/(1+iota) kappa(0), and it stays there.
    let k0 = V2::new(1.0, -3.0);
    for tau in [10.0, 11.0, 100.0] {
        assert!((g.closed_form(&k0, tau) - k0 * (0.1 / 1.1)).norm() < 1e-15);
    }
}

#[test]
fn p_vanishes_after_tc_in_theta_dot_form() {
    let g = gen(2.0, 0.1);
    for tau in [2.0, 2.0 + 1e-9, 2.5, 10.0, 1e6] {
        assert_eq!(g.p(tau), 0.0, "p({tau})");
    }
    // and before the start
    assert_eq!(g.p(-0.5), 0.0);
    // while it is positive inside (0, Tc)
    for tau in [0.1, 1.0, 1.9] {
        assert!(g.p(tau) > 0.0);
    }
}

proptest! {
    /// `theta_dot` is the derivative of `theta` (central differences), and the closed form
    /// solves `kappa' = -p kappa`: d/dt[(1 - theta + iota)/(1 + iota)] = -p (1 - theta + iota)/(1 + iota).
    #[test]
    fn closed_form_solves_the_ode(tc in 0.1f64..20.0, iota in 0.01f64..2.0, frac in 0.01f64..0.99) {
        let g = gen(tc, iota);
        let tau = frac * tc;
        let d = 1e-6 * tc;
        let fd = (g.theta(tau + d) - g.theta(tau - d)) / (2.0 * d);
        prop_assert!((fd - g.theta_dot(tau)).abs() <= 1e-7 * (1.0 + g.theta_dot(tau).abs()) / tc.min(1.0));
        let fdk = (g.closed_form_factor(tau + d) - g.closed_form_factor(tau - d)) / (2.0 * d);
        let rhs = -g.p(tau) * g.closed_form_factor(tau);
        prop_assert!((fdk - rhs).abs() <= 1e-6 * (1.0 + rhs.abs()) / tc.min(1.0), "{fdk} vs {rhs}");
        // theta is monotone: 0 <= theta <= 1, theta_dot >= 0, so p >= 0 (proof of Theorem 2).
        prop_assert!(g.theta_dot(tau) >= 0.0 && g.p(tau) >= 0.0);
        prop_assert!((0.0..=1.0).contains(&g.theta(tau)));
    }
}

/// RK4, h = 0.01 (a divisor of Tc, so the C^1 kink of `p` at `Tc` falls on a step boundary):
/// global error O(h^4); the measured relative error is ~1e-11, asserted below 1e-9.
/// Halving the step must divide it by about 16 (fourth order), which a wrong derivative
/// or a wrong stage would break.
#[test]
fn rk4_matches_closed_form_with_fourth_order() {
    let g = gen(10.0, 0.1);
    let e1 = max_rel_error(&g, &Integrator::Rk4 { max_step: 0.02 }, 15.0, 0.5);
    let e2 = max_rel_error(&g, &Integrator::Rk4 { max_step: 0.01 }, 15.0, 0.5);
    println!(
        "RK4 max rel error: h=0.02 {e1:.3e}, h=0.01 {e2:.3e}, ratio {:.1}",
        e1 / e2
    );
    assert!(e2 < 1e-9, "{e2}");
    let ratio = e1 / e2;
    assert!((10.0..24.0).contains(&ratio), "order ratio {ratio}");
}

/// Dopri5 with rtol = 1e-10, atol = 1e-12: the global error is a small multiple of the
/// tolerance; asserted below 1e-10 relative (measured 2.3e-11).
#[test]
fn dopri5_matches_closed_form_to_tolerance() {
    let g = gen(10.0, 0.1);
    let m = Integrator::Dopri5 {
        rtol: 1e-10,
        atol: 1e-12,
        max_step: 1.0,
    };
    let e = max_rel_error(&g, &m, 15.0, 0.5);
    println!("Dopri5 max rel error {e:.3e}");
    assert!(e < 1e-10, "{e}");
    // Loosening the tolerance must loosen the result: the test sees the integrator.
    let loose = Integrator::Dopri5 {
        rtol: 1e-4,
        atol: 1e-6,
        max_step: 1.0,
    };
    let e_loose = max_rel_error(&g, &loose, 15.0, 0.5);
    assert!(e_loose > e, "{e_loose} vs {e}");
}

#[test]
fn printed_form_has_a_different_limit() {
    let iota = 0.1;
    let tc = 2.0;
    let printed = TimeBaseGenerator::new(tc, iota, PForm::Printed).unwrap();
    let right = gen(tc, iota);
    // p -> 1/iota after Tc instead of 0.
    for tau in [tc, 3.0, 10.0] {
        assert!((printed.p(tau) - 1.0 / iota).abs() < 1e-12);
        assert_eq!(right.p(tau), 0.0);
    }
    // and theta, not theta_dot, in the numerator before it.
    let tau = 0.7;
    let th = printed.theta(tau);
    assert!((printed.p(tau) - th / (1.0 - th + iota)).abs() < 1e-15);
    let m = Integrator::Rk4 { max_step: 1e-3 };
    let k0 = V2::new(1.0, 2.0);
    let s_p = Reference::<f64, 2>::initial_state(&printed, 0.0, &k0);
    let s_r = Reference::<f64, 2>::initial_state(&right, 0.0, &k0);
    let at_tc_p = run_gen(&printed, &m, 0.0, tc, s_p);
    let end_p = run_gen(&printed, &m, tc, 2.0 * tc, at_tc_p);
    let end_r = run_gen(&right, &m, 0.0, 2.0 * tc, s_r);
    // theta_dot form: settles at iota/(1+iota) kappa(0).
    assert!((end_r.kappa - k0 * (iota / (1.0 + iota))).norm() < 1e-9);
    // Printed form: after Tc, kappa' = -kappa/iota exactly, so kappa(2Tc) = kappa(Tc) e^{-Tc/iota}.
    let expect = at_tc_p.kappa * (-tc / iota).exp();
    assert!((end_p.kappa - expect).norm() < 1e-6 * at_tc_p.kappa.norm());
    assert!(end_p.kappa.norm() < 1e-8 * k0.norm(), "{}", end_p.kappa);
    // Already at Tc the printed form is off the closed form (it decays faster: p_printed >= p
    // late in the profile).
    assert!((at_tc_p.kappa - right.closed_form(&k0, tc)).norm() > 1e-3);
}

#[test]
fn restart_starts_a_new_profile_at_t() {
    let g = gen(4.0, 0.2);
    let m = Integrator::Dopri5 {
        rtol: 1e-10,
        atol: 1e-12,
        max_step: 0.5,
    };
    let k0 = V2::new(1.0, 1.0);
    let s0 = Reference::<f64, 2>::initial_state(&g, 0.0, &k0);
    let s3 = run_gen(&g, &m, 0.0, 3.0, s0);
    let sigma = V2::new(-0.5, 0.25);
    let r = g.restart(3.0, &sigma);
    assert_eq!(r.kappa, sigma);
    assert_eq!(r.t_start, 3.0);
    assert_ne!(s3.kappa, sigma);
    // p restarts from 0: the rate at the restart is zero, then the profile runs again.
    assert_eq!(Reference::<f64, 2>::rate(&g, 3.0, &r), V2::zeros());
    assert!(Reference::<f64, 2>::rate(&g, 3.0, &s3).norm() > 0.0);
    for t in [4.0, 5.0, 7.0, 9.0] {
        let s = run_gen(&g, &m, 3.0, t, r);
        assert_eq!(s.t_start, 3.0, "the start time is carried unchanged");
        let exact = g.closed_form_at(&sigma, 3.0, t);
        assert!((s.kappa - exact).norm() < 1e-8 * sigma.norm(), "t = {t}");
    }
}

#[test]
fn parameters_are_validated() {
    for (tc, iota, name) in [
        (0.0, 0.1, "Tc"),
        (-1.0, 0.1, "Tc"),
        (f64::NAN, 0.1, "Tc"),
        (10.0, 0.0, "iota"),
        (10.0, -0.1, "iota"),
        (10.0, f64::INFINITY, "iota"),
    ] {
        let e = TimeBaseGenerator::new(tc, iota, PForm::ThetaDot).unwrap_err();
        assert_eq!(e.name, name);
        assert!(!e.allowed.is_empty());
        assert!(e.to_string().contains(name));
    }
    let e = TimeBaseGenerator::new(-2.0, 0.1, PForm::Printed).unwrap_err();
    assert_eq!((e.value.as_str(), e.allowed.as_str()), ("-2", "> 0"));
}

#[test]
fn f32_generator() {
    let g = TimeBaseGenerator::<f32>::new(10.0, 0.1, PForm::ThetaDot).unwrap();
    let k0 = Vector2::<f32>::new(1.0, -1.0);
    let mut s = Reference::<f32, 2>::initial_state(&g, 0.0, &k0);
    let mut h = 0.0f32;
    let mut stats = StepStats::default();
    s = integrate::<f32, _, (), _, _>(
        &Integrator::Rk4 { max_step: 0.05 },
        0.0,
        12.0,
        s,
        &mut h,
        &mut stats,
        |t, s| Ok(Reference::<f32, 2>::state_derivative(&g, t, s)),
        |_, _| Ok(false),
    )
    .unwrap();
    let exact = g.closed_form(&k0, 12.0);
    // f32 round-off over 240 steps.
    assert!((s.kappa - exact).norm() < 1e-5, "{} vs {}", s.kappa, exact);
}

/// A first-order plant `xdot = alpha(t) + beta(t) u` with a latched command.
#[derive(Debug, Clone, Copy)]
struct SimplePlant;

impl Plant<f64, 2> for SimplePlant {
    type State = (V2, V2);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        let alpha = V2::new(0.1 * (0.7 * t).sin(), -0.05);
        let beta = 0.5 + 0.25 * (1.0 + (0.9 * t).sin());
        (alpha + s.1 * beta, V2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &V2) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<V2, OutputLost> {
        Ok(s.0)
    }
}

/// `(t, kappa, sigma)` rows observed through a controller.
type Rows = Vec<(f64, V2, V2)>;

fn law21() -> impl asmc_core::FeedbackController<
    f64,
    2,
    State = asmc_core::ControllerState<V2, GeneratorState<f64, 2>, ()>,
> {
    let model = FnModel::new(|_x: &V2| Matrix2::identity(), |_x: &V2| 0.0, 0.5).unwrap();
    let mut p = BarrierLawParams::<f64, 2>::paper();
    p.tc = 4.0;
    barrier_law(model, IdentityMap, &p).unwrap()
}

fn kappa_error(rows: &Rows, tc: f64, iota: f64) -> f64 {
    let g = gen(tc, iota);
    let k0 = rows[0].2; // kappa(0) = sigma(0)
    assert_eq!(rows[0].1, k0);
    rows.iter()
        .map(|(t, k, _)| (k - g.closed_form(&k0, *t)).norm() / k0.norm())
        .fold(0.0, f64::max)
}

/// Through a controller in `run_continuous` (Dopri5, rtol 1e-8, atol 1e-10): kappa is
/// integrated with the plant, so it matches the closed form to about the tolerance
/// (asserted 1e-6 relative: global error of a 1e-8-tolerance run over 1000 steps).
#[test]
fn generator_inside_run_continuous_matches_closed_form() {
    let law = law21();
    let mut rows: Rows = Vec::new();
    let x0 = (V2::new(0.4, -0.3), V2::zeros());
    let out = run_continuous(
        &SimplePlant,
        &law,
        &mut |s: &asmc_core::sim::Sample<'_, f64, 2, (V2, V2), _>| {
            rows.push((s.t, s.eval.signals.kappa, s.eval.signals.sigma))
        },
        x0,
        &ContinuousConfig::new(6.0, 0.01).unwrap(),
    )
    .unwrap();
    assert_eq!(out.stop.name(), "completed", "{out:?}");
    let err = kappa_error(&rows, 4.0, 0.1);
    println!("run_continuous kappa rel error {err:.3e}");
    assert!(err < 1e-6, "{err}");
}

/// Through a controller in `run_sampled` with forward-Euler controller states at `fs`:
/// `kappa_{k+1} = (1 - p_k/fs) kappa_k`, a first-order method, so the error is O(1/fs).
/// To leading order `ln prod(1 - p_k dt) = -sum p_k dt - dt^2/2 sum p_k^2` and the left Riemann
/// sum of `p` is exact to O(dt^2) (because `p(0) = p(Tc) = 0`), so after `Tc` the relative
/// error is `(dt/2) int_0^Tc p^2 dt = 5.12/(Tc fs)` (1.28/fs for Tc = 4; for the paper's
/// Tc = 10, 0.51/fs, i.e. 1.7 % of `kappa(Tc)` = 0.16 % of `kappa(0)` at 30 Hz). Asserted: the measured error after `Tc` is that prediction
/// within 5 %, at 100 and 1000 Hz.
#[test]
fn generator_inside_run_sampled_is_first_order_in_the_period() {
    let law = law21();
    let g = gen(4.0, 0.1);
    // int_0^Tc p^2 dt by Simpson's rule.
    let n = 20_000;
    let hq = 4.0 / n as f64;
    let int_p2: f64 = (0..=n)
        .map(|i| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * g.p(hq * i as f64).powi(2)
        })
        .sum::<f64>()
        * hq
        / 3.0;
    for fs in [100.0, 1000.0] {
        let mut rows: Rows = Vec::new();
        let x0 = (V2::new(0.4, -0.3), V2::zeros());
        let out = run_sampled(
            &SimplePlant,
            &law,
            &mut PerfectSensor,
            &mut |s: &asmc_core::sim::Sample<'_, f64, 2, (V2, V2), _>| {
                rows.push((s.t, s.eval.signals.kappa, s.eval.signals.sigma))
            },
            x0,
            &SampledConfig::new(6.0, fs).unwrap(),
        )
        .unwrap();
        assert_eq!(out.stop.name(), "completed", "{out:?}");
        let err = kappa_error(&rows, 4.0, 0.1);
        let (t_last, k_last, _) = *rows.last().unwrap();
        let k0 = rows[0].2;
        let exact = g.closed_form(&k0, t_last);
        let rel_final = (k_last - exact).norm() / exact.norm();
        let predicted = 0.5 / fs * int_p2;
        println!(
            "run_sampled fs = {fs}: max kappa error {err:.3e} |kappa(0)|, after Tc {rel_final:.4e} (predicted {predicted:.4e})"
        );
        assert!((rel_final / predicted - 1.0).abs() < 0.05, "fs = {fs}");
        assert!(err < 0.3 / fs);
    }
}
