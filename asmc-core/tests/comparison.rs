//! The comparison designs of Table 1 with performance constraints: the PPC of \[1\] and the
//! adaptive PI of \[31\] (reconstructions), over the funnel map of `asmc-constraints`.
use asmc_constraints::{ConstraintMap, FunnelMap, IdentityMap, PerformanceFunction};
use asmc_core::sim::{run_continuous, run_sampled, ContinuousConfig, Sample, SampledConfig, Stop};
use asmc_core::{
    adaptive_pi_law, ppc_law, AdaptivePiParams, ControlError, ControllerState, FeedbackController,
    FnModel, Gain, GainContext, GainLaw, Model, OutputLost, PerfectSensor, Plant, PpcParams,
    Switching,
};
use asmc_core::{ConstantGain, FunnelPi, Linear, ProportionalForm};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

/// The paper's field-of-view box (Sec. V.C).
const D1: [f64; 2] = [-0.38, -0.47];
const D2: [f64; 2] = [0.40, 0.11];

fn phi(x: &Vector2<f64>) -> Matrix2<f64> {
    Matrix2::new(1.0, 0.3 + 0.5 * x[0], -0.2, 0.8)
}

/// `xdot = alpha(t) + beta(t) Phi(x) u`, `beta in [beta_min, beta_min + 1]`, command latched in
/// the state (as `tests/common/mod.rs`, with a state-dependent, non-identity `Phi`).
#[derive(Debug, Clone, Copy)]
struct PhiPlant {
    amp: f64,
    beta_min: f64,
}

impl Plant<f64, 2> for PhiPlant {
    type State = (Vector2<f64>, Vector2<f64>);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        let alpha = Vector2::new(self.amp * (0.7 * t).sin(), -self.amp * (0.3 * t).cos());
        let beta = self.beta_min + 0.5 * (1.0 + (0.9 * t).sin());
        (alpha + phi(&s.0) * s.1 * beta, Vector2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &Vector2<f64>) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<Vector2<f64>, OutputLost> {
        Ok(s.0)
    }
}

fn model() -> impl Model<f64, 2> + Copy + std::fmt::Debug {
    FnModel::new(phi, |x: &Vector2<f64>| x.norm(), 0.5).unwrap()
}

/// The funnel of \[1\] over `shape` (the paper's: [`PerformanceFunction::ppc_paper`]).
fn funnel(shape: &PerformanceFunction<f64>) -> Result<FunnelMap<f64, 2>, asmc_core::ParamError> {
    FunnelMap::over_box(D1.into(), D2.into(), shape)
}

fn ppc_funnel() -> FunnelMap<f64, 2> {
    funnel(&PerformanceFunction::ppc_paper()).unwrap()
}

fn pi_funnel() -> FunnelMap<f64, 2> {
    funnel(&PerformanceFunction::adaptive_pi_paper()).unwrap()
}

/// How far `x` is from the funnel's walls: `1 - max_k |xi_k|`, `xi_k = x_k / wall_k(t)` with
/// the wall on `x_k`'s side (`1` at the origin, `0` on a wall; asymmetry-neutral).
fn funnel_margin(f: &FunnelMap<f64, 2>, t: f64, x: &Vector2<f64>) -> f64 {
    let lo = f.lower(t);
    let up = f.upper(t);
    1.0 - (0..2)
        .map(|k| {
            if x[k] >= 0.0 {
                x[k] / up[k]
            } else {
                x[k] / lo[k]
            }
        })
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------------------
// Parameters

#[test]
fn paper_gains_are_table_1s() {
    let p = PpcParams::<f64, 2>::paper();
    assert_eq!(p.k1, Vector2::new(0.1, 0.16));
    assert_eq!(p.k2, Vector2::new(0.0025, 0.001));
    let rho = PerformanceFunction::<f64>::ppc_paper();
    assert_eq!((rho.rho0, rho.rho_inf, rho.l), (1.0, 0.1, 0.2));
    let q = AdaptivePiParams::<f64>::paper();
    assert_eq!(
        (q.kp_bar, q.beta, q.iota, q.sigma, q.gamma),
        (0.05, 0.1, 0.5, 0.1, 0.05)
    );
    let eta = PerformanceFunction::<f64>::adaptive_pi_paper();
    assert_eq!(
        (eta.rho0, eta.rho_inf, eta.l, q.khat0),
        (0.5, 0.25, 0.5, 0.0)
    );
    assert!(ppc_law(model(), ppc_funnel(), &p).is_ok());
    assert!(adaptive_pi_law::<f64, 2, _, _>(model(), pi_funnel(), &q).is_ok());
}

#[test]
fn ppc_rejects_each_invalid_parameter_by_name() {
    let base = PpcParams::<f64, 2>::paper();
    let f = ppc_funnel();
    let cases: Vec<(PpcParams<f64, 2>, &str)> = vec![
        (
            PpcParams {
                k1: Vector2::new(0.0, 0.16),
                ..base
            },
            "K1[0]",
        ),
        (
            PpcParams {
                k1: Vector2::new(0.1, -0.16),
                ..base
            },
            "K1[1]",
        ),
        (
            PpcParams {
                k1: Vector2::new(f64::NAN, 0.16),
                ..base
            },
            "K1[0]",
        ),
        (
            PpcParams {
                k2: Vector2::new(0.0025, -1e-9),
                ..base
            },
            "K2[1]",
        ),
        (
            PpcParams {
                k2: Vector2::new(f64::INFINITY, 0.0),
                ..base
            },
            "K2[0]",
        ),
    ];
    for (p, name) in cases {
        assert_eq!(ppc_law(model(), f, &p).unwrap_err().name, name);
    }
    // The funnel's shape is the map's: it is refused where the map is built.
    let rho = PerformanceFunction::ppc_paper();
    let shapes = [
        (
            PerformanceFunction {
                rho_inf: 0.0,
                ..rho
            },
            "rho_inf",
        ),
        (PerformanceFunction { l: -0.2, ..rho }, "l"),
        (PerformanceFunction { rho0: 0.05, ..rho }, "rho(0)"),
    ];
    for (shape, name) in shapes {
        assert_eq!(funnel(&shape).unwrap_err().name, name);
    }
    // Zero integral gain is allowed (a pure PPC).
    let p = PpcParams {
        k2: Vector2::zeros(),
        ..base
    };
    assert!(ppc_law(model(), f, &p).is_ok());
}

#[test]
fn adaptive_pi_rejects_each_invalid_parameter_by_name() {
    let base = AdaptivePiParams::<f64>::paper();
    let f = pi_funnel();
    let cases: Vec<(AdaptivePiParams<f64>, &str)> = vec![
        (
            AdaptivePiParams {
                kp_bar: 0.0,
                ..base
            },
            "Kp_bar",
        ),
        (
            AdaptivePiParams {
                gamma: -0.05,
                ..base
            },
            "gamma",
        ),
        (AdaptivePiParams { sigma: 0.0, ..base }, "sigma"),
        (
            AdaptivePiParams {
                khat0: -1.0,
                ..base
            },
            "Khat(0)",
        ),
        (AdaptivePiParams { beta: -0.1, ..base }, "beta"),
        (
            AdaptivePiParams {
                iota: f64::NAN,
                ..base
            },
            "iota",
        ),
    ];
    // The funnel's shape (`eta_0`, `eta_inf`, `a_0`) is the map's, `rho(0)`, `rho_inf`, `l`
    // there: it is refused, under those names, where the map is built.
    let eta = PerformanceFunction::adaptive_pi_paper();
    let shapes = [
        (
            PerformanceFunction {
                rho_inf: 0.0,
                ..eta
            },
            "rho_inf",
        ),
        (PerformanceFunction { l: -0.5, ..eta }, "l"),
        (PerformanceFunction { rho0: 0.2, ..eta }, "rho(0)"),
    ];
    for (shape, name) in shapes {
        assert_eq!(funnel(&shape).unwrap_err().name, name);
    }
    for (p, name) in cases {
        assert_eq!(
            adaptive_pi_law::<f64, 2, _, _>(model(), f, &p)
                .unwrap_err()
                .name,
            name
        );
    }
}

#[test]
fn generic_parts_validate() {
    assert_eq!(
        ConstantGain::new(Vector2::new(1.0, 0.0)).unwrap_err().name,
        "K[1]"
    );
    let g = ConstantGain::new(Vector2::new(1.0, 2.0)).unwrap();
    let e = FunnelPi::new(
        model(),
        IdentityMap,
        g,
        Vector2::new(-1.0, 0.0),
        ProportionalForm::Plain,
    )
    .unwrap_err();
    assert_eq!(e.name, "K_I[0]");
    let law = FunnelPi::new(
        model(),
        IdentityMap,
        g,
        Vector2::zeros(),
        ProportionalForm::Plain,
    )
    .unwrap();
    assert_eq!(law.with_rcond_min(0.0).unwrap_err().name, "rcond_min");
    assert!(law.with_rcond_min(1e-3).is_ok());
}

proptest! {
    /// Any negative value in any PPC gain is rejected, naming the field.
    #[test]
    fn ppc_negative_gains_rejected(k in 0usize..2, which in 0usize..2, v in -1e3f64..-1e-12) {
        let mut p = PpcParams::<f64, 2>::paper();
        let name = if which == 0 { p.k1[k] = v; format!("K1[{k}]") } else { p.k2[k] = v; format!("K2[{k}]") };
        let err = ppc_law(model(), ppc_funnel(), &p).unwrap_err();
        prop_assert_eq!(err.name, name);
    }

    /// Positive gains of any size are accepted, and the law is exactly their formula.
    #[test]
    fn ppc_formula_holds(k1 in 1e-3f64..10.0, k2 in 0.0f64..1.0, x0 in -0.9f64..0.9, x1 in -0.9f64..0.9,
                         i0 in -5.0f64..5.0, i1 in -5.0f64..5.0, t in 0.0f64..20.0) {
        let mut p = PpcParams::<f64, 2>::paper();
        p.k1 = Vector2::new(k1, 2.0 * k1);
        p.k2 = Vector2::new(k2, 0.5 * k2);
        let f = ppc_funnel();
        let law = ppc_law(model(), f, &p).unwrap();
        let wall = |k: usize, a: f64| if a >= 0.0 { a * f.upper(t)[k] } else { -a * f.lower(t)[k] };
        let x = Vector2::new(wall(0, x0), wall(1, x1));
        let st = ControllerState { surface: Vector2::new(i0, i1), reference: (), gain: () };
        let ev = law.evaluate(t, &x, &st).unwrap();
        let eps = f.to_unconstrained(&x, t).unwrap();
        let q = f.gradient(&x, t).unwrap();
        let want = -phi(&x).try_inverse().unwrap()
            * (p.k1.component_mul(&q).component_mul(&eps) + p.k2.component_mul(&st.surface));
        prop_assert!((ev.u - want).amax() <= 1e-10 * (1.0 + want.amax()), "{:?} {:?}", ev.u, want);
        prop_assert_eq!(ev.derivative.surface, eps);
        prop_assert_eq!(ev.signals.zeta, eps);
    }
}

// ---------------------------------------------------------------------------------------------
// One evaluation

#[test]
fn adaptive_pi_formula_and_adaptation() {
    let p = AdaptivePiParams::<f64>::paper();
    let f = pi_funnel();
    let law = adaptive_pi_law(model(), f, &p).unwrap();
    let x = Vector2::new(0.2, -0.3);
    let st = ControllerState {
        surface: Vector2::new(1.5, -0.5),
        reference: (),
        gain: 0.7,
    };
    let t = 1.3;
    let ev = law.evaluate(t, &x, &st).unwrap();
    let eps = f.to_unconstrained(&x, t).unwrap();
    let k = p.kp_bar + 0.7;
    let want = -phi(&x).try_inverse().unwrap() * (eps * k + st.surface * p.beta);
    assert!((ev.u - want).amax() < 1e-12);
    assert_eq!(ev.signals.gain, Gain::Scalar(k));
    assert!((ev.derivative.gain - (p.gamma * eps.norm_squared() - p.sigma * 0.7)).abs() < 1e-14);
    assert_eq!(ev.derivative.surface, eps);
    // The initial state: zero integral, Khat(0).
    let s0 = law.initial_state(0.0, &x).unwrap();
    assert_eq!((s0.surface, s0.gain), (Vector2::zeros(), 0.0));
}

#[test]
fn ppc_pushes_harder_than_plain_near_a_wall() {
    // Same gain, same point: the gradient form multiplies by Q, which grows at the walls.
    let p = PpcParams::<f64, 2>::paper();
    let f = ppc_funnel();
    let ppc = ppc_law(model(), f, &p).unwrap();
    let plain = FunnelPi::new(
        model(),
        f,
        ConstantGain::new(p.k1).unwrap(),
        p.k2,
        ProportionalForm::Plain,
    )
    .unwrap();
    let st = ppc.initial_state(0.0, &Vector2::zeros()).unwrap();
    let x = Vector2::new(0.0, 0.1099);
    let a = ppc.evaluate(0.0, &x, &st).unwrap().signals.v;
    let b = plain.evaluate(0.0, &x, &st).unwrap().signals.v;
    let q = f.gradient(&x, 0.0).unwrap()[1];
    assert!(q > 100.0);
    assert!((a[1] / b[1] - q).abs() < 1e-9 * q);
}

#[test]
fn runtime_conditions_are_typed_errors() {
    let p = PpcParams::<f64, 2>::paper();
    let f = ppc_funnel();
    let law = ppc_law(model(), f, &p).unwrap();
    // Initial state outside the funnel.
    assert!(matches!(
        law.initial_state(0.0, &Vector2::new(0.0, 0.11)),
        Err(ControlError::OutsideConstraint { component: 1, .. })
    ));
    // Inside at t = 0, outside after the funnel shrank.
    let st = law.initial_state(0.0, &Vector2::new(0.0, 0.1)).unwrap();
    assert!(matches!(
        law.evaluate(30.0, &Vector2::new(0.0, 0.1), &st),
        Err(ControlError::OutsideConstraint { t, component: 1, .. }) if t == 30.0
    ));
    assert!(matches!(
        law.evaluate(1.0, &Vector2::new(f64::NAN, 0.0), &st),
        Err(ControlError::NonFinite { .. })
    ));
    // A singular regressor.
    let singular = FnModel::new(
        |_x: &Vector2<f64>| Matrix2::new(1.0, 2.0, 2.0, 4.0),
        |_x: &Vector2<f64>| 0.0,
        0.5,
    )
    .unwrap();
    let law = ppc_law(singular, f, &p).unwrap();
    assert!(matches!(
        law.evaluate(0.0, &Vector2::new(0.1, 0.0), &st),
        Err(ControlError::SingularRegressor { .. })
    ));
}

#[test]
fn linear_switching_forms_k_times_e() {
    let e = Vector2::new(3.0, -4.0);
    assert_eq!(
        Linear.apply(&Gain::Scalar(2.0), &e),
        Vector2::new(6.0, -8.0)
    );
    assert_eq!(
        Linear.apply(&Gain::PerChannel(Vector2::new(1.0, 0.5)), &e),
        Vector2::new(3.0, -2.0)
    );
    assert_eq!(Linear.apply(&Gain::NormProportional(1.0), &e), e * 5.0);
}

#[test]
fn constant_gain_is_a_gain_law() {
    let g = ConstantGain::new(Vector2::new(0.1, 0.16)).unwrap();
    let ctx = GainContext::new(0.0, Vector2::zeros())
        .with_chi(Vector2::new(1.0, 1.0))
        .with_sigma(Vector2::new(1.0, 1.0))
        .with_e(Vector2::new(1.0, 1.0))
        .with_f_norm(1.0);
    assert_eq!(
        GainLaw::<f64, 2>::gain(&g, &ctx, &()).unwrap(),
        Gain::PerChannel(Vector2::new(0.1, 0.16))
    );
}

// ---------------------------------------------------------------------------------------------
// Closed loop

/// What a continuous-time run showed about the funnel.
#[derive(Debug)]
struct FunnelRun {
    stop: Stop,
    /// [`funnel_margin`] at `t = 0`.
    initial: f64,
    /// Smallest margin over the run.
    min: f64,
    /// Smallest margin after the first 10 s.
    late: f64,
    /// Margin at the end.
    last: f64,
}

fn closed_loop<C: FeedbackController<f64, 2>>(
    law: &C,
    f: &FunnelMap<f64, 2>,
    plant: &PhiPlant,
    x0: Vector2<f64>,
    t_end: f64,
) -> FunnelRun {
    let mut min = f64::INFINITY;
    let mut late = f64::INFINITY;
    let mut last = (0.0, Vector2::zeros());
    let mut obs = |s: &Sample<'_, f64, 2, (Vector2<f64>, Vector2<f64>), C::State>| {
        let m = funnel_margin(f, s.t, &s.x);
        min = min.min(m);
        if s.t >= 10.0 {
            late = late.min(m);
        }
        last = (s.t, s.x);
    };
    // Observations every 10 ms; between them the controller is evaluated at every integrator
    // stage, and a stage outside the funnel would stop the run with OutsideConstraint.
    let out = run_continuous(
        plant,
        law,
        &mut obs,
        (x0, Vector2::zeros()),
        &ContinuousConfig::new(t_end, 0.01).unwrap(),
    )
    .unwrap();
    let (t, x) = last;
    FunnelRun {
        stop: out.stop,
        initial: funnel_margin(f, 0.0, &x0),
        min,
        late,
        last: funnel_margin(f, t, &x),
    }
}

/// A perturbation the designs should handle: `|alpha| <= 0.02`, `beta in [0.5, 1.5]`.
const PLANT: PhiPlant = PhiPlant {
    amp: 0.02,
    beta_min: 0.5,
};

/// Starts at 82 % of the way to the v channel's narrow upper wall (0.11), margin 0.18.
const X0: [f64; 2] = [-0.3, 0.09];

#[test]
fn ppc_with_paper_gains_keeps_the_funnel_in_continuous_time() {
    let p = PpcParams::<f64, 2>::paper();
    let f = ppc_funnel();
    let law = ppc_law(model(), f, &p).unwrap();
    let r = closed_loop(&law, &f, &PLANT, X0.into(), 60.0);
    println!("PPC: {r:?}");
    assert_eq!(r.stop, Stop::Completed);
    // Never closer to a wall than at the start, although the funnel shrinks tenfold.
    assert!(r.min >= r.initial - 1e-12, "{r:?}");
    assert!(r.late > 0.8, "{r:?}");
    assert!(r.last > 0.9, "{r:?}");
}

#[test]
fn adaptive_pi_with_paper_gains_keeps_the_funnel_in_continuous_time() {
    let p = AdaptivePiParams::<f64>::paper();
    let f = pi_funnel();
    let law = adaptive_pi_law(model(), f, &p).unwrap();
    let r = closed_loop(&law, &f, &PLANT, X0.into(), 60.0);
    println!("adaptive PI: {r:?}");
    assert_eq!(r.stop, Stop::Completed);
    assert!(r.min >= r.initial - 1e-12, "{r:?}");
    assert!(r.late > 0.5, "{r:?}");
    assert!(r.last > 0.6, "{r:?}");
}

#[test]
fn a_sampled_loop_can_lose_the_funnel_and_says_so() {
    // At 2 Hz the PPC's gradient term, K1 Q^2 ~ 0.16/0.018^2 = 500 1/s near the centre of the
    // final v funnel, is far beyond the sampling's stability limit: the run stops with a typed
    // error (never a clamp or a panic).
    let p = PpcParams::<f64, 2>::paper();
    let f = ppc_funnel();
    let law = ppc_law(model(), f, &p).unwrap();
    let out = run_sampled(
        &PLANT,
        &law,
        &mut PerfectSensor,
        &mut (),
        (Vector2::new(-0.3, 0.09), Vector2::zeros()),
        &SampledConfig::new(60.0, 2.0).unwrap(),
    )
    .unwrap();
    println!("{out:?}");
    assert!(
        matches!(
            out.stop,
            Stop::Controller(ControlError::OutsideConstraint { .. })
        ),
        "{:?}",
        out.stop
    );
}

#[test]
fn f32_laws_run() {
    let m = FnModel::new(
        |_x: &Vector2<f32>| Matrix2::new(1.0, 0.3, -0.2, 0.8),
        |_x: &Vector2<f32>| 0.0,
        0.5f32,
    )
    .unwrap();
    let f = FunnelMap::<f32, 2>::from_box(
        Vector2::new(-0.38, -0.47),
        Vector2::new(0.40, 0.11),
        1.0,
        0.1,
        0.2,
    )
    .unwrap();
    let ppc = ppc_law(m, f, &PpcParams::<f32, 2>::paper()).unwrap();
    let pi = adaptive_pi_law(m, f, &AdaptivePiParams::<f32>::paper()).unwrap();
    let x = Vector2::new(0.1f32, -0.1);
    let mut s = ppc.initial_state(0.0, &x).unwrap();
    let mut r = pi.initial_state(0.0, &x).unwrap();
    for k in 0..10 {
        let t = k as f32 / 30.0;
        s = ppc.step(t, &x, &s, 1.0 / 30.0).unwrap().1;
        r = pi.step(t, &x, &r, 1.0 / 30.0).unwrap().1;
    }
    assert!(s.surface.iter().all(|v| v.is_finite()));
    assert!(r.gain > 0.0);
}

/// A finding about the reconstruction, pinned: with the paper's gains and the normalised
/// funnel (`rho(0) = 1`, the box shrinking to 10 %), the gradient form's loop gain near the
/// centre, `beta K1 Q(0)^2`, `Q(0) = 1/rho_h`, grows a hundredfold as the funnel shrinks; at
/// 30 Hz it exceeds forward Euler's stability limit `2 fs` on the v channel (narrow upper wall
/// 0.11), and the sampled PPC loses the funnel, while the same design in continuous time keeps
/// it (test above) and the adaptive PI (plain form) keeps it at 30 Hz.
#[test]
fn ppc_at_30_hz_outgrows_its_sampling_as_the_funnel_shrinks() {
    let p = PpcParams::<f64, 2>::paper();
    let f = ppc_funnel();
    let fs = 30.0;
    let beta_hi = PLANT.beta_min + 1.0;
    let loop_gain =
        |t: f64| beta_hi * p.k1[1] * f.gradient(&Vector2::zeros(), t).unwrap()[1].powi(2);
    assert!(loop_gain(0.0) < 2.0 * fs && loop_gain(60.0) > 2.0 * fs);
    let ppc = ppc_law(model(), f, &p).unwrap();
    let stop = run_sampled(
        &PLANT,
        &ppc,
        &mut PerfectSensor,
        &mut (),
        (X0.into(), Vector2::zeros()),
        &SampledConfig::new(60.0, fs).unwrap(),
    )
    .unwrap()
    .stop;
    assert!(
        matches!(
            stop,
            Stop::Controller(ControlError::OutsideConstraint { component: 1, .. })
        ),
        "{stop:?}"
    );
    let q = AdaptivePiParams::<f64>::paper();
    let g = pi_funnel();
    let pi = adaptive_pi_law(model(), g, &q).unwrap();
    let stop = run_sampled(
        &PLANT,
        &pi,
        &mut PerfectSensor,
        &mut (),
        (X0.into(), Vector2::zeros()),
        &SampledConfig::new(60.0, fs).unwrap(),
    )
    .unwrap()
    .stop;
    assert_eq!(stop, Stop::Completed);
}
