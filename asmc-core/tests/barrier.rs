//! The barrier family: law (21), \[12\] (Obeid et al.) and the PTPB reconstruction \[13\].

mod common;

use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::sim::{
    run_continuous, run_sampled, BoxMonitor, ContinuousConfig, Integrator, Outcome, Sample,
    SampledConfig, Stop,
};
use asmc_core::{
    barrier_law, obeid_law, ptpb_law, BarrierGain, BarrierLawParams, BarrierPolicy, ControlError,
    ControllerState, FeedbackController, FnModel, Gain, GainContext, GainLaw, GeneratorState,
    ObeidGain, ObeidParams, ObeidState, OutputLost, PForm, ParamError, PerfectSensor, Plant,
    PtpbParams, Switching, TimeBaseGenerator, UnitVector,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

type V2 = Vector2<f64>;
type M2 = Matrix2<f64>;
/// The state of law (21) over the identity map.
type Law21State = ControllerState<V2, GeneratorState<f64, 2>, ()>;
/// The state of \[12\].
type ObeidLawState = ControllerState<(), (), ObeidState<f64, 2>>;

const D1: [f64; 2] = [-0.38, -0.47];
const D2: [f64; 2] = [0.40, 0.11];

fn paper_box() -> LogisticBox<f64, 2> {
    LogisticBox::new(V2::from(D1), V2::from(D2)).unwrap()
}

/// A generic, state-dependent, invertible regressor (det >= 0.44).
fn phi(x: &V2) -> M2 {
    M2::new(1.0 + 0.3 * x[1].sin(), 0.2, -0.1, 0.8 + 0.2 * x[0].cos())
}

/// The known shape of the perturbation bound (Assumption 1).
fn alpha0(x: &V2) -> f64 {
    5.0 * x.norm()
}

type Model = FnModel<f64, fn(&V2) -> M2, fn(&V2) -> f64>;

fn model() -> Model {
    FnModel::new(phi as fn(&V2) -> M2, alpha0 as fn(&V2) -> f64, 0.5).unwrap()
}

/// `xdot = alpha(x, t) + beta(t) Phi(x) u`, with `||alpha|| <= amp max(alpha0(x), 1) + ||bias||`
/// and `beta in [beta_lo, 2 beta_lo]`, `beta_lo = 0.5`. The command is latched in the state.
#[derive(Debug, Clone, Copy)]
struct PerturbedPlant {
    amp: f64,
    bias: V2,
}

impl PerturbedPlant {
    fn alpha(&self, t: f64, x: &V2) -> V2 {
        let h = alpha0(x).max(1.0);
        V2::new((1.3 * t + 2.0 * x[0]).sin(), (0.7 * t + x[1]).cos()) * (self.amp * h / 2f64.sqrt())
            + self.bias
    }
}

impl Plant<f64, 2> for PerturbedPlant {
    type State = (V2, V2);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        let beta = 0.5 * (1.5 + 0.5 * (0.9 * t).sin());
        (self.alpha(t, &s.0) + phi(&s.0) * s.1 * beta, V2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &V2) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<V2, OutputLost> {
        Ok(s.0)
    }
}

fn ctx(e: V2, h: f64, f_norm: f64) -> GainContext<f64, 2> {
    GainContext::new(1.0, V2::zeros())
        .with_chi(e)
        .with_sigma(e)
        .with_e(e)
        .with_h(h)
        .with_f_norm(f_norm)
}

// ---------------------------------------------------------------- K [e]^0 at and near e = 0

#[test]
fn robust_term_of_21_at_zero_and_tiny_e_f64() {
    let g = BarrierGain::new(0.015, 1.0).unwrap();
    let (h, f) = (1.7, 6.2);
    let k0 = GainLaw::<f64, 2>::gain(&g, &ctx(V2::zeros(), h, f), &()).unwrap();
    assert_eq!(k0, Gain::NormProportional(0.015 * h * f / 1.0));
    assert_eq!(UnitVector.apply(&k0, &V2::zeros()), V2::zeros());
    for e in [
        V2::new(1e-30, -2e-30),
        V2::new(1e-300, 0.0),
        V2::new(5e-324, 0.0),
        V2::new(0.3, 0.4),
    ] {
        let k = GainLaw::<f64, 2>::gain(&g, &ctx(e, h, f), &()).unwrap();
        let term = UnitVector.apply(&k, &e);
        let expect = e * (0.015 * h * f / (1.0 - e.norm()));
        assert!(term.iter().all(|v| v.is_finite()));
        assert!(
            (term - expect).amax() <= 1e-15 * expect.amax(),
            "{term} vs {expect}"
        );
    }
}

#[test]
fn robust_term_of_21_tiny_e_f32() {
    let g = BarrierGain::<f32>::new(0.015, 1.0).unwrap();
    let e = Vector2::<f32>::new(1e-30, -2e-30);
    let c = GainContext::new(0.0f32, Vector2::zeros())
        .with_chi(e)
        .with_sigma(e)
        .with_e(e)
        .with_h(1.0)
        .with_f_norm(6.0);
    let k = GainLaw::<f32, 2>::gain(&g, &c, &()).unwrap();
    let term = UnitVector.apply(&k, &e);
    let expect = e * (0.015f32 * 6.0 / 1.0);
    assert!(term.iter().all(|v| v.is_finite() && *v != 0.0));
    assert!((term - expect).amax() <= 1e-6 * expect.amax());
    let z = c.with_e(Vector2::zeros());
    let k = GainLaw::<f32, 2>::gain(&g, &z, &()).unwrap();
    assert_eq!(UnitVector.apply(&k, &Vector2::zeros()), Vector2::zeros());
}

#[test]
fn barrier_gain_refuses_the_barrier_and_beyond() {
    let g = BarrierGain::new(0.015, 1.0).unwrap();
    for e in [V2::new(1.0, 0.0), V2::new(0.6, 0.8), V2::new(3.0, -4.0)] {
        match GainLaw::<f64, 2>::gain(&g, &ctx(e, 1.0, 1.0), &()) {
            Err(ControlError::BarrierExceeded {
                channel,
                norm_e,
                limit,
                ..
            }) => {
                assert_eq!((channel, limit), (0, 1.0));
                assert!((norm_e - e.norm()).abs() < 1e-12);
            }
            other => panic!("{other:?}"),
        }
    }
    let nan = GainLaw::<f64, 2>::gain(&g, &ctx(V2::new(f64::NAN, 0.0), 1.0, 1.0), &());
    assert!(
        matches!(nan, Err(ControlError::NonFinite { .. })),
        "{nan:?}"
    );
    // Without the state-dependent factor ([13]) h ||f|| does not enter.
    let p = BarrierGain::without_state_dependence(0.06, 0.18).unwrap();
    let k = GainLaw::<f64, 2>::gain(&p, &ctx(V2::new(0.09, 0.0), 3.0, 7.0), &()).unwrap();
    assert_eq!(k, Gain::NormProportional(0.06 / 0.09));
}

// ---------------------------------------------------------------- composition checks

fn theta_by_hand(tau: f64, tc: f64) -> (f64, f64) {
    let s = (tau / tc).clamp(0.0, 1.0);
    let th = 10.0 * s.powi(6) - 24.0 * s.powi(5) + 15.0 * s.powi(4);
    let thd = (60.0 * s.powi(5) - 120.0 * s.powi(4) + 60.0 * s.powi(3)) / tc;
    (th, thd)
}

/// The composed controller is exactly (21):
/// `w = -p kappa - K h ||f|| [e]^0 - Omega [chi]^mu`, `u = beta_lo^{-1} Phi^{-1} Lambda Psi_zeta w`,
/// and the generator's state derivative is `kappa_dot = -p kappa`.
#[test]
fn law21_composition_is_exactly_21() {
    let p = BarrierLawParams::<f64, 2>::paper();
    let law = barrier_law(model(), paper_box(), &p).unwrap();
    let t = 3.0;
    let x = V2::new(0.1, -0.2);
    let integral = V2::new(0.05, -0.1);
    let (d1, d2) = (V2::from(D1), V2::from(D2));
    let zeta = V2::from_fn(|k, _| ((x[k] - d1[k]) / (d2[k] - x[k])).ln());
    let zeta0 = V2::from_fn(|k, _| (-d1[k] / d2[k]).ln());
    let chi = zeta - zeta0;
    let sigma = chi + integral * 0.1;
    let kappa = sigma - V2::new(0.3, -0.4);
    let st = ControllerState {
        surface: integral,
        reference: GeneratorState {
            kappa,
            t_start: 0.5,
        },
        gain: (),
    };
    let ev = law.evaluate(t, &x, &st).unwrap();

    // by hand
    let e = sigma - kappa;
    let psi = zeta.map(|z| 1.0 / (1.0 + (-z).exp()));
    let psi_dot = psi.map(|s| s * (1.0 - s));
    let g = psi_dot.map(|v| 1.0 / v);
    let f_norm = (g.norm_squared() + (chi * 0.1).norm_squared()).sqrt();
    let h = alpha0(&x).max(1.0);
    let (th, thd) = theta_by_hand(t - 0.5, 10.0);
    let pp = thd / (1.0 - th + 0.1);
    let k_big = 0.015 * e.norm() / (1.0 - e.norm());
    let w = -kappa * pp - e / e.norm() * (k_big * h * f_norm) - chi * 0.1;
    let lam_psi = (d2 - d1).component_mul(&psi_dot);
    let u = phi(&x).try_inverse().unwrap() * lam_psi.component_mul(&w) / 0.5;

    assert!(
        (ev.signals.v - w).amax() < 1e-12 * w.amax(),
        "{} vs {}",
        ev.signals.v,
        w
    );
    assert!((ev.u - u).amax() < 1e-12 * u.amax(), "{} vs {}", ev.u, u);
    assert!((ev.derivative.reference.kappa + kappa * pp).amax() < 1e-15);
    assert!((ev.derivative.surface - chi).amax() < 1e-14);
    assert!((ev.signals.e - e).amax() < 1e-14);
    assert!(!ev.signals.restarted);
}

/// The PTPB reconstruction is `u = beta_lo^{-1} Phi^{-1}(-p kappa - K e/||e||)`,
/// `K = Theta alpha ||e||/(eps - ||e||)`, on `sigma = x`.
#[test]
fn ptpb_composition() {
    let mut pp = PtpbParams::<f64>::paper();
    pp.theta = 2.0;
    let law = ptpb_law(model(), IdentityMap, &pp).unwrap();
    let t = 0.4;
    let x = V2::new(0.2, -0.1);
    let kappa = V2::new(0.25, -0.05);
    let st = ControllerState {
        surface: (),
        reference: GeneratorState {
            kappa,
            t_start: 0.0,
        },
        gain: (),
    };
    let ev = law.evaluate(t, &x, &st).unwrap();
    let e = x - kappa;
    let (th, thd) = theta_by_hand(t, 1.0);
    let p = thd / (1.0 - th + 0.1);
    let k_big = 2.0 * 0.06 * e.norm() / (0.18 - e.norm());
    let u = phi(&x).try_inverse().unwrap() * (-kappa * p - e / e.norm() * k_big) / 0.5;
    assert!((ev.u - u).amax() < 1e-12 * u.amax(), "{} vs {}", ev.u, u);
}

/// \[12\]: `u = -Phi^{-1} [K_u sign(s_u), K_v sign(s_v)]`, no `beta_lo` normalisation.
#[test]
fn obeid_composition_and_one_shot_switch() {
    let p = ObeidParams::<f64, 2>::paper();
    let law = obeid_law(model(), IdentityMap, &p).unwrap();
    let x = V2::new(0.05, -0.01); // |s_u| > eps_u/2 = 0.04, |s_v| <= eps_v/2 = 0.015
    let st0 = law.initial_state(0.0, &V2::new(0.3, 0.2)).unwrap();
    assert_eq!(st0.gain.switched, [false, false]);
    let ev = law.evaluate(0.0, &x, &st0).unwrap();
    assert_eq!(ev.state.gain.switched, [false, true]);
    let k = V2::new(15.0, 0.03 * 9.0 / (0.03 - 0.01));
    let u = -phi(&x).try_inverse().unwrap() * V2::new(k[0], -k[1]);
    assert!((ev.u - u).amax() < 1e-12 * u.amax(), "{} vs {}", ev.u, u);
    assert_eq!(ev.derivative.gain.gamma, V2::new(12.2 * 0.05, 0.0));

    // The switch is kept when |s_v| grows past eps_v/2 again ...
    let g = ObeidGain::new(p.gbar, p.gamma0, p.eps, p.f).unwrap();
    let later = ctx(V2::new(0.5, 0.02), 1.0, 1.0);
    let s1 = g.update(&later, &ev.state.gain);
    assert_eq!(s1.switched, [false, true]);
    let k1 = g.gain(&later, &s1).unwrap();
    assert_eq!(k1, Gain::PerChannel(V2::new(15.0, 0.27 / (0.03 - 0.02))));
    // ... and the reaching phase has no barrier, the barrier phase does, per channel.
    match g.gain(&ctx(V2::new(5.0, -0.03), 1.0, 1.0), &s1) {
        Err(ControlError::BarrierExceeded { channel, limit, .. }) => {
            assert_eq!((channel, limit), (1, 0.03));
        }
        other => panic!("{other:?}"),
    }
}

// ---------------------------------------------------------------- validation

fn name_of(r: Result<impl core::fmt::Debug, ParamError>) -> String {
    let e = r.unwrap_err();
    assert!(!e.allowed.is_empty() && !e.value.is_empty(), "{e:?}");
    e.name
}

#[test]
fn law21_parameters_are_validated() {
    let ok = BarrierLawParams::<f64, 2>::paper();
    assert!(barrier_law(model(), paper_box(), &ok).is_ok());
    type Edit = fn(&mut BarrierLawParams<f64, 2>);
    let cases: [(Edit, &str); 9] = [
        (|p| p.iota = 0.0, "iota"),
        (|p| p.iota = -0.1, "iota"),
        (|p| p.tc = 0.0, "Tc"),
        (|p| p.tc = -10.0, "Tc"),
        (|p| p.eps_t = 0.0, "eps_t"),
        (|p| p.eps_t = -1.0, "eps_t"),
        (|p| p.varrho = 0.0, "varrho"),
        (|p| p.varrho = f64::NAN, "varrho"),
        (|p| p.mu = 1.5, "mu"),
    ];
    for (edit, name) in cases {
        let mut p = ok;
        edit(&mut p);
        assert_eq!(name_of(barrier_law(model(), paper_box(), &p)), name);
    }
    let e = BarrierGain::<f64>::new(-0.015, 1.0).unwrap_err();
    assert_eq!(
        (e.name.as_str(), e.value.as_str(), e.allowed.as_str()),
        ("varrho", "-0.015", "> 0")
    );
}

#[test]
fn obeid_parameters_are_validated() {
    let ok = ObeidParams::<f64, 2>::paper();
    assert!(obeid_law(model(), IdentityMap, &ok).is_ok());
    type Edit = fn(&mut ObeidParams<f64, 2>);
    let cases: [(Edit, &str); 7] = [
        (|p| p.eps[0] = 0.0, "eps[0]"),
        (|p| p.eps[1] = -0.03, "eps[1]"),
        (|p| p.f[0] = 0.0, "F[0]"),
        (|p| p.f[1] = -9.0, "F[1]"),
        (|p| p.gbar = -12.2, "gbar"),
        (|p| p.gamma0[1] = -10.0, "gamma(0)[1]"),
        (|p| p.gamma0[0] = f64::INFINITY, "gamma(0)[0]"),
    ];
    for (edit, name) in cases {
        let mut p = ok;
        edit(&mut p);
        assert_eq!(name_of(obeid_law(model(), IdentityMap, &p)), name);
    }
    // gbar = 0 and gamma(0) = 0 are admissible (a fixed, or initially zero, reaching gain).
    let mut z = ok;
    z.gbar = 0.0;
    z.gamma0 = V2::zeros();
    assert!(obeid_law(model(), IdentityMap, &z).is_ok());
}

#[test]
fn ptpb_parameters_are_validated() {
    let ok = PtpbParams::<f64>::paper();
    assert!(ptpb_law(model(), IdentityMap, &ok).is_ok());
    type Edit = fn(&mut PtpbParams<f64>);
    let cases: [(Edit, &str); 6] = [
        (|p| p.tc = 0.0, "Tc"),
        (|p| p.eps = 0.0, "eps"),
        (|p| p.eps = -0.18, "eps"),
        (|p| p.alpha = 0.0, "alpha"),
        (|p| p.iota = -0.1, "iota"),
        (|p| p.theta = 0.0, "Theta"),
    ];
    for (edit, name) in cases {
        let mut p = ok;
        edit(&mut p);
        assert_eq!(name_of(ptpb_law(model(), IdentityMap, &p)), name);
    }
}

// ---------------------------------------------------------------- Theorem 2, continuous time

/// What a run of law (21) showed.
#[derive(Debug, Clone, Copy)]
struct Run {
    outcome: Outcome,
    sigma0: f64,
    max_e: f64,
    /// max ||sigma(t)|| over t >= Tc (NaN if the run ended before Tc).
    max_sigma_after: f64,
    restarts: usize,
}

fn run21(
    plant: PerturbedPlant,
    x0: V2,
    p: &BarrierLawParams<f64, 2>,
    t_end: f64,
    fs: Option<f64>,
) -> Run {
    let law = barrier_law(model(), paper_box(), p).unwrap();
    let mut r = Run {
        outcome: Outcome {
            stop: Stop::Completed,
            t_end: 0.0,
            samples: 0,
            steps: Default::default(),
            clamps: Default::default(),
        },
        sigma0: f64::NAN,
        max_e: 0.0,
        max_sigma_after: f64::NAN,
        restarts: 0,
    };
    let tc = p.tc;
    let monitor = Some(BoxMonitor::new(V2::from(D1), V2::from(D2)).unwrap());
    let mut obs = |s: &Sample<'_, f64, 2, (V2, V2), _>| {
        let g = &s.eval.signals;
        if r.sigma0.is_nan() {
            r.sigma0 = g.sigma.norm();
        }
        r.max_e = r.max_e.max(g.e.norm());
        r.restarts += g.restarted as usize;
        if s.t >= tc {
            r.max_sigma_after = if r.max_sigma_after.is_nan() {
                g.sigma.norm()
            } else {
                r.max_sigma_after.max(g.sigma.norm())
            };
        }
    };
    let x0 = (x0, V2::zeros());
    let outcome = match fs {
        None => {
            let mut cfg = ContinuousConfig::new(t_end, 0.01).unwrap();
            cfg.monitor = monitor;
            run_continuous(&plant, &law, &mut obs, x0, &cfg).unwrap()
        }
        Some(fs) => {
            let mut cfg = SampledConfig::new(t_end, fs).unwrap();
            cfg.monitor = monitor;
            run_sampled(&plant, &law, &mut PerfectSensor, &mut obs, x0, &cfg).unwrap()
        }
    };
    r.outcome = outcome;
    r
}

fn bound(p: &BarrierLawParams<f64, 2>, sigma0: f64) -> f64 {
    p.eps_t + p.iota / (1.0 + p.iota) * sigma0
}

fn x_in_box(a: f64, b: f64) -> V2 {
    let f = |fr: f64, k: usize| if fr >= 0.0 { fr * D2[k] } else { -fr * D1[k] };
    V2::new(f(a, 0), f(b, 1))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::case_count(64), ..ProptestConfig::default() })]
    /// Theorem 2 (with reading 2's correction), continuous-time mode, the paper's gains with
    /// `Tc = 5`: the run completes (no barrier reached at any integrator stage, the box is
    /// never left), `||e(t)|| < eps_t` throughout, and for `t >= Tc`
    /// `||sigma(t)|| <= eps_t + iota/(1+iota) ||sigma(0)||` with a positive margin.
    #[test]
    fn theorem2_holds_in_continuous_time(
        amp in 0.0f64..0.5,
        bx in -0.3f64..0.3,
        by in -0.3f64..0.3,
        a in -0.9f64..0.9,
        b in -0.9f64..0.9,
    ) {
        let mut p = BarrierLawParams::<f64, 2>::paper();
        p.tc = 5.0;
        let plant = PerturbedPlant { amp, bias: V2::new(bx, by) };
        let r = run21(plant, x_in_box(a, b), &p, 8.0, None);
        prop_assert!(matches!(r.outcome.stop, Stop::Completed), "{:?}", r.outcome);
        prop_assert!(r.max_e < p.eps_t, "max ||e|| = {}", r.max_e);
        let margin = bound(&p, r.sigma0) - r.max_sigma_after;
        println!("amp {amp:.3} bias ({bx:.2},{by:.2}): max||e|| = {:.4}, bound margin = {margin:.4}", r.max_e);
        prop_assert!(margin > 0.0, "margin {margin}");
        // ||sigma|| <= ||e|| + ||kappa|| with kappa(t >= Tc) = iota/(1+iota) sigma(0): the margin
        // is at least eps_t - max ||e|| up to the integration error of kappa.
        prop_assert!(margin >= p.eps_t - r.max_e - 1e-6);
    }
}

/// A hard case in continuous time: a large state-dependent perturbation plus a bias, started
/// near a wall. Reported numbers are in the output.
#[test]
fn theorem2_hard_case_continuous() {
    let p = BarrierLawParams::<f64, 2>::paper();
    let plant = PerturbedPlant {
        amp: 0.5,
        bias: V2::new(0.3, -0.3),
    };
    let r = run21(plant, x_in_box(0.9, -0.9), &p, 15.0, None);
    println!("{r:?} bound {}", bound(&p, r.sigma0));
    assert!(matches!(r.outcome.stop, Stop::Completed), "{:?}", r.outcome);
    assert!(r.max_e < 1.0);
    assert!(r.max_sigma_after < bound(&p, r.sigma0));
}

// ---------------------------------------------------------------- sampled mode

/// The outcome of every run of `sampled_mode_measurement` (rate, policy, case, stop, restarts),
/// as measured: the near-wall cases 1-2 end within the first 0.06 s below 1 kHz (case 1) and
/// 10 kHz (case 2), by leaving the box or at the barrier, and complete above.
const SAMPLED_OUTCOMES: [(f64, BarrierPolicy, usize, &str, usize); 30] = [
    (10.0, BarrierPolicy::Reject, 0, "constraint_violated", 0),
    (10.0, BarrierPolicy::Reject, 1, "constraint_violated", 0),
    (10.0, BarrierPolicy::Reject, 2, "constraint_violated", 0),
    (
        10.0,
        BarrierPolicy::RestartReference,
        0,
        "constraint_violated",
        0,
    ),
    (
        10.0,
        BarrierPolicy::RestartReference,
        1,
        "constraint_violated",
        0,
    ),
    (
        10.0,
        BarrierPolicy::RestartReference,
        2,
        "constraint_violated",
        0,
    ),
    (30.0, BarrierPolicy::Reject, 0, "completed", 0),
    (30.0, BarrierPolicy::Reject, 1, "barrier_exceeded", 0),
    (30.0, BarrierPolicy::Reject, 2, "constraint_violated", 0),
    (30.0, BarrierPolicy::RestartReference, 0, "completed", 0),
    (
        30.0,
        BarrierPolicy::RestartReference,
        1,
        "constraint_violated",
        1,
    ),
    (
        30.0,
        BarrierPolicy::RestartReference,
        2,
        "constraint_violated",
        0,
    ),
    (100.0, BarrierPolicy::Reject, 0, "completed", 0),
    (100.0, BarrierPolicy::Reject, 1, "barrier_exceeded", 0),
    (100.0, BarrierPolicy::Reject, 2, "barrier_exceeded", 0),
    (100.0, BarrierPolicy::RestartReference, 0, "completed", 0),
    (
        100.0,
        BarrierPolicy::RestartReference,
        1,
        "constraint_violated",
        2,
    ),
    (
        100.0,
        BarrierPolicy::RestartReference,
        2,
        "constraint_violated",
        1,
    ),
    (1000.0, BarrierPolicy::Reject, 0, "completed", 0),
    (1000.0, BarrierPolicy::Reject, 1, "completed", 0),
    (1000.0, BarrierPolicy::Reject, 2, "barrier_exceeded", 0),
    (1000.0, BarrierPolicy::RestartReference, 0, "completed", 0),
    (1000.0, BarrierPolicy::RestartReference, 1, "completed", 0),
    (
        1000.0,
        BarrierPolicy::RestartReference,
        2,
        "constraint_violated",
        3,
    ),
    (10000.0, BarrierPolicy::Reject, 0, "completed", 0),
    (10000.0, BarrierPolicy::Reject, 1, "completed", 0),
    (10000.0, BarrierPolicy::Reject, 2, "completed", 0),
    (10000.0, BarrierPolicy::RestartReference, 0, "completed", 0),
    (10000.0, BarrierPolicy::RestartReference, 1, "completed", 0),
    (10000.0, BarrierPolicy::RestartReference, 2, "completed", 0),
];

/// The same law sampled (ZOH, forward-Euler controller states). Measures what sampling does
/// to the guarantees; prints a table. Case 0 is moderate; cases 1 and 2 start at 90 % of the
/// way to a wall with a bias pushing outwards (case 1 is the continuous-time hard case above,
/// which holds there). Asserted: every outcome equals the measured table `SAMPLED_OUTCOMES`;
/// case 0 keeps both guarantees from the paper's 30 Hz up; a run ends only completed, at the
/// barrier (Reject only: never a silently wrong gain) or by leaving the box (cases 1-2, or
/// below 30 Hz); Reject never restarts.
///
/// Why sampling breaks the near-wall cases: `e(0) = 0` makes the robust term zero for the
/// whole first hold, and near a wall `g = Psi_zeta^{-1}` is large, so one hold is enough for
/// `||e||` to cross `eps_t` (or for `x` to leave the box) before the barrier gain can act.
#[test]
fn sampled_mode_measurement() {
    let p = BarrierLawParams::<f64, 2>::paper();
    let cases = [
        (0.2, V2::new(0.1, 0.0), (0.5, -0.5)),
        (0.5, V2::new(0.3, -0.3), (0.9, -0.9)),
        (0.5, V2::new(-0.3, 0.3), (-0.9, 0.9)),
    ];
    let mut outcomes = SAMPLED_OUTCOMES.iter();
    println!("fs    policy   case  stop                 t_end   max||e||  margin   restarts");
    for fs in [10.0, 30.0, 100.0, 1000.0, 10000.0] {
        for policy in [BarrierPolicy::Reject, BarrierPolicy::RestartReference] {
            for (i, (amp, bias, (a, b))) in cases.iter().enumerate() {
                let pp = p.with_policy(policy);
                let r = run21(
                    PerturbedPlant {
                        amp: *amp,
                        bias: *bias,
                    },
                    x_in_box(*a, *b),
                    &pp,
                    15.0,
                    Some(fs),
                );
                let margin = bound(&p, r.sigma0) - r.max_sigma_after;
                println!(
                    "{fs:<5} {:<8} {i}     {:<20} {:<7.3} {:<9.4} {:<8.4} {}",
                    format!("{policy:?}").chars().take(8).collect::<String>(),
                    r.outcome.stop.name(),
                    r.outcome.t_end,
                    r.max_e,
                    margin,
                    r.restarts
                );
                let &(want_fs, want_policy, want_case, want_stop, want_restarts) =
                    outcomes.next().unwrap();
                assert_eq!((want_fs, want_policy, want_case), (fs, policy, i));
                assert_eq!(
                    (r.outcome.stop.name(), r.restarts),
                    (want_stop, want_restarts),
                    "fs {fs} {policy:?} case {i}"
                );
                if i > 0 && want_stop != "completed" {
                    // Broken within the first holds, before the barrier gain can act.
                    assert!(
                        r.outcome.t_end < 0.06,
                        "fs {fs} {policy:?} case {i}: {}",
                        r.outcome.t_end
                    );
                }
                match r.outcome.stop {
                    Stop::Completed => {}
                    // Sampling can take the state out of the box: reported, not a guarantee.
                    Stop::ConstraintViolated { .. } => assert!(i > 0 || fs < 30.0),
                    Stop::Controller(ControlError::BarrierExceeded { norm_e, limit, .. }) => {
                        assert_eq!(policy, BarrierPolicy::Reject);
                        assert!(norm_e >= limit);
                    }
                    other => panic!("fs {fs} {policy:?} case {i}: {other:?}"),
                }
                if policy == BarrierPolicy::Reject {
                    assert_eq!(r.restarts, 0);
                }
                // The moderate case keeps both guarantees from the paper's 30 Hz upwards.
                if i == 0 && fs >= 30.0 {
                    assert!(matches!(r.outcome.stop, Stop::Completed));
                    assert!(r.max_e < p.eps_t);
                    assert!(margin > 0.0);
                }
            }
        }
    }
}

/// Coarse sampling (2 Hz) and a large constant perturbation: at the first sample after the
/// start, `||e|| >= eps_t`. Reject stops there with `BarrierExceeded`; RestartReference
/// restarts the generator from the current `sigma` (`e = 0`, `t_start = t`), visibly.
#[test]
fn barrier_exceeded_in_a_coarse_sampled_loop() {
    let plant = PerturbedPlant {
        amp: 0.0,
        bias: V2::new(3.0, 0.0),
    };
    let model = FnModel::new(|_x: &V2| M2::identity(), |_x: &V2| 0.0, 0.5).unwrap();
    let x0 = (V2::new(0.1, 0.1), V2::zeros());
    let cfg = SampledConfig::new(5.0, 2.0).unwrap();

    let reject = barrier_law(&model, IdentityMap, &BarrierLawParams::paper()).unwrap();
    let out = run_sampled(&plant, &reject, &mut PerfectSensor, &mut (), x0, &cfg).unwrap();
    match out.stop {
        Stop::Controller(ControlError::BarrierExceeded {
            t,
            channel,
            norm_e,
            limit,
        }) => {
            assert_eq!((t, channel, limit), (0.5, 0, 1.0));
            assert!(norm_e >= 1.0, "{norm_e}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(out.stop.name(), "barrier_exceeded");

    let restart = barrier_law(
        &model,
        IdentityMap,
        &BarrierLawParams::paper().with_policy(BarrierPolicy::RestartReference),
    )
    .unwrap();
    let mut restarts = Vec::new();
    let out = run_sampled(
        &plant,
        &restart,
        &mut PerfectSensor,
        &mut |s: &Sample<'_, f64, 2, (V2, V2), Law21State>| {
            let g = &s.eval.signals;
            if g.restarted {
                assert_eq!(g.e, V2::zeros());
                assert_eq!(g.kappa, g.sigma);
                assert_eq!(s.eval.state.reference.t_start, s.t);
                restarts.push(s.t);
            } else {
                assert!(g.e.norm() < 1.0);
            }
        },
        x0,
        &cfg,
    )
    .unwrap();
    assert!(matches!(out.stop, Stop::Completed), "{out:?}");
    assert_eq!(restarts.first(), Some(&0.5));
    println!("restarts at {restarts:?}");
}

// ---------------------------------------------------------------- [12] in continuous time

/// \[12\] with the paper's gains on the perturbed plant (identity map, `s = x`), continuous
/// time with RK4 at h = 1e-4 (the sign switching makes an adaptive step useless). Each
/// channel switches to its barrier phase exactly once and, after the switch, `|s_a| < eps_a`
/// at every record (and at every integrator stage: the run would stop otherwise).
#[test]
fn obeid_switches_once_and_stays_inside_its_barrier() {
    let p = ObeidParams::<f64, 2>::paper();
    let law = obeid_law(model(), IdentityMap, &p).unwrap();
    let plant = PerturbedPlant {
        amp: 0.3,
        bias: V2::new(0.2, -0.1),
    };
    let mut cfg = ContinuousConfig::new(5.0, 1e-3).unwrap();
    cfg.integrator = Integrator::Rk4 { max_step: 1e-4 };
    let mut switch_times: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    let mut prev = [false, false];
    let mut max_after = [0.0f64; 2];
    let out = run_continuous(
        &plant,
        &law,
        &mut |s: &Sample<'_, f64, 2, (V2, V2), ObeidLawState>| {
            let sw = s.eval.state.gain.switched;
            for a in 0..2 {
                if sw[a] != prev[a] {
                    switch_times[a].push(s.t);
                }
                if sw[a] {
                    max_after[a] = max_after[a].max(s.eval.signals.e[a].abs());
                }
            }
            prev = sw;
        },
        (V2::new(0.3, -0.25), V2::zeros()),
        &cfg,
    )
    .unwrap();
    println!("{out:?}; switches {switch_times:?}; max |s_a| after switch {max_after:?}");
    assert!(matches!(out.stop, Stop::Completed), "{out:?}");
    for a in 0..2 {
        assert_eq!(switch_times[a].len(), 1, "channel {a}");
        assert!(switch_times[a][0] > 0.0);
        assert!(max_after[a] < p.eps[a], "channel {a}: {}", max_after[a]);
    }
}

// ---------------------------------------------------------------- f32

#[test]
fn law21_runs_in_f32() {
    let model = FnModel::new(
        |_x: &Vector2<f32>| Matrix2::<f32>::identity(),
        |x: &Vector2<f32>| x.norm(),
        0.5f32,
    )
    .unwrap();
    let bx =
        LogisticBox::<f32, 2>::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap();
    let law = barrier_law(&model, bx, &BarrierLawParams::<f32, 2>::paper()).unwrap();
    let mut x = Vector2::<f32>::new(0.2, -0.3);
    let mut st = law.initial_state(0.0, &x).unwrap();
    let dt = 1.0f32 / 30.0;
    for k in 0..600 {
        let t = k as f32 * dt;
        let (ev, next) = law.step(t, &x, &st, dt).unwrap();
        assert!(ev.signals.e.norm() < 1.0);
        x += ev.u * (0.6 * dt);
        st = next;
    }
    assert!(x.norm() < 0.05, "{x}");
    let g = TimeBaseGenerator::<f32>::new(10.0, 0.1, PForm::ThetaDot).unwrap();
    let _ = g;
}
