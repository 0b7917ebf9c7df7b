//! The known drift (issue 15, item 1): a model's `known_drift` (or an external one) is
//! cancelled where it enters, so with the known drift equal to a plant's true drift the closed
//! loop is the drift-free loop's, in closed form: `a(x,t) + Phi(x) u_a(x) = Phi(x) u_0(x)` for
//! every `x` and `t`, hence equal vector fields and equal trajectories.

mod common;
use asmc_constraints::{ChannelFunnel, LogisticBox};
use asmc_core::sim::{run_continuous, ContinuousConfig, Recorder, Stop};
use asmc_core::{
    leakage_law, ExternalDrift, FeedbackController, FnModel, LeakageLawParams, Model, OutputLost,
    Plant, WithKnownDrift,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

fn phi(x: &Vector2<f64>) -> Matrix2<f64> {
    Matrix2::new(1.0 + 0.2 * x[1], 0.3, -0.1, 1.0 - 0.2 * x[0])
}

/// The true drift of the plant below (a drift a controller could not dominate with its small
/// adaptive gain).
fn drift(x: &Vector2<f64>, t: f64) -> Vector2<f64> {
    Vector2::new(
        2.0 * x[1] + (1.3 * t).sin(),
        -3.0 * x[0] + 0.5 * (0.7 * t).cos(),
    )
}

fn base_model() -> impl Model<f64, 2> + Copy {
    FnModel::new(phi, |x: &Vector2<f64>| x.norm(), 1.0).unwrap()
}

fn params() -> LeakageLawParams<f64, 2> {
    let mut p = LeakageLawParams::paper();
    p.gamma = Matrix2::identity();
    p.eta = 1.0;
    p.rho = 1.0;
    p
}

fn boxed() -> LogisticBox<f64, 2> {
    LogisticBox::new(Vector2::repeat(-1.0), Vector2::repeat(1.0)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(common::case_count(256)))]

    /// The closed-loop vector field with the known drift cancelled equals the drift-free one,
    /// at every point, time and controller state, and every other signal is unchanged.
    #[test]
    fn cancelling_the_true_drift_gives_the_drift_free_closed_loop(
        x0 in -0.9f64..0.9, x1 in -0.9f64..0.9, t in 0.0f64..20.0,
        i0 in -1.0f64..1.0, i1 in -1.0f64..1.0, kbar in 0.0f64..2.0,
    ) {
        let x = Vector2::new(x0, x1);
        let free = leakage_law(base_model(), boxed(), &params()).unwrap();
        let known = leakage_law(WithKnownDrift::new(base_model(), drift), boxed(), &params()).unwrap();
        let mut st = free.initial_state(0.0, &x).unwrap();
        st.surface = Vector2::new(i0, i1);
        st.gain = kbar;
        let e0 = free.evaluate(t, &x, &st).unwrap();
        let e1 = known.evaluate(t, &x, &st).unwrap();
        // beta = beta_lo = 1: xdot = a + Phi u.
        let xdot_free = phi(&x) * e0.u;
        let xdot_known = drift(&x, t) + phi(&x) * e1.u;
        let scale = xdot_free.amax().max(drift(&x, t).amax()).max(1.0);
        prop_assert!((xdot_free - xdot_known).amax() <= 1e-12 * scale,
            "{xdot_free} vs {xdot_known}");
        // The law in zeta coordinates is the same: v, sigma, the gain, the state's rate.
        prop_assert_eq!(e0.signals.v, e1.signals.v);
        prop_assert_eq!(e0.signals.gain, e1.signals.gain);
        prop_assert_eq!(e0.derivative, e1.derivative);
        // The same drift given at the evaluation (ExternalDrift) is the same control.
        let e2 = free.evaluate_with_drift(t, &x, &st, &drift(&x, t), 0.0).unwrap();
        prop_assert_eq!(e2.u, e1.u);
        // A zero known drift is the plain model, bit for bit.
        let zero = leakage_law(
            WithKnownDrift::new(base_model(), |_x: &Vector2<f64>, _t: f64| Vector2::zeros()),
            boxed(), &params()).unwrap();
        prop_assert_eq!(zero.evaluate(t, &x, &st).unwrap(), e0);
    }
}

/// `xdot = a(x, t) + Phi(x) u` (`with_drift`) or `Phi(x) u`.
#[derive(Clone, Copy)]
struct DriftPlant {
    with_drift: bool,
}

impl Plant<f64, 2> for DriftPlant {
    type State = (Vector2<f64>, Vector2<f64>);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        let a = if self.with_drift {
            drift(&s.0, t)
        } else {
            Vector2::zeros()
        };
        (a + phi(&s.0) * s.1, Vector2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &Vector2<f64>) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<Vector2<f64>, OutputLost> {
        Ok(s.0)
    }
}

/// The two closed loops, simulated in continuous time: the same trajectory (to the
/// integrator's rounding), and without the cancellation a different one. (A sampled loop holds
/// its command while the drift moves, so there the two differ by the hold's error.)
#[test]
fn simulated_loops_with_the_drift_cancelled_and_without_a_drift_agree() {
    let x0 = Vector2::new(0.5, -0.4);
    let cfg = ContinuousConfig::new(5.0, 0.01).unwrap();
    let run = |with_drift: bool, cancel: bool| {
        let mut rec = Recorder::default();
        let plant = DriftPlant { with_drift };
        let out = if cancel {
            let law =
                leakage_law(WithKnownDrift::new(base_model(), drift), boxed(), &params()).unwrap();
            run_continuous(&plant, &law, &mut rec, (x0, Vector2::zeros()), &cfg).unwrap()
        } else {
            let law = leakage_law(base_model(), boxed(), &params()).unwrap();
            run_continuous(&plant, &law, &mut rec, (x0, Vector2::zeros()), &cfg).unwrap()
        };
        (out, rec)
    };
    let (o_free, r_free) = run(false, false);
    let (o_known, r_known) = run(true, true);
    assert_eq!(o_free.stop, Stop::Completed);
    assert_eq!(o_known.stop, Stop::Completed);
    assert_eq!(r_free.rows.len(), r_known.rows.len());
    let worst = r_free
        .rows
        .iter()
        .zip(&r_known.rows)
        .map(|(a, b)| (a.x - b.x).amax())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "largest state difference {worst}");
    // The drift is not negligible: uncancelled, the loop differs (or leaves the box).
    let (o_raw, r_raw) = run(true, false);
    let differs = o_raw.stop != Stop::Completed
        || r_free
            .rows
            .iter()
            .zip(&r_raw.rows)
            .any(|(a, b)| (a.x - b.x).amax() > 1e-3);
    assert!(differs);
}

/// The cancellation is in x coordinates, where the drift enters, over a time-varying map too
/// (a per-channel funnel): `zeta_dot = J^{-1} (xdot - partial_t x)` is the drift-free one.
#[test]
fn the_drift_is_cancelled_in_x_coordinates_over_a_moving_funnel() {
    let f = ChannelFunnel::log_barrier(
        Vector2::new(1.5, 1.2),
        Vector2::new(0.2, 0.3),
        Vector2::new(0.5, 1.0),
    )
    .unwrap();
    let p = params();
    let free = leakage_law(base_model(), f, &p).unwrap();
    let known = leakage_law(WithKnownDrift::new(base_model(), drift), f, &p).unwrap();
    for k in 0..50 {
        let t = 0.1 * k as f64;
        let x = Vector2::new(0.1 * (t).cos(), -0.15 * (0.5 * t).sin());
        let st = free.initial_state(t, &x).unwrap();
        let u0 = free.evaluate(t, &x, &st).unwrap().u;
        let u1 = known.evaluate(t, &x, &st).unwrap().u;
        let d = phi(&x) * (u0 - u1) - drift(&x, t);
        assert!(d.amax() < 1e-12, "t = {t}: {d}");
    }
}

/// A non-finite known drift is a typed error, not a NaN command.
#[test]
fn a_non_finite_known_drift_is_refused() {
    let law = leakage_law(
        WithKnownDrift::new(base_model(), |_x: &Vector2<f64>, _t: f64| {
            Vector2::new(f64::NAN, 0.0)
        }),
        boxed(),
        &params(),
    )
    .unwrap();
    let x = Vector2::new(0.1, 0.1);
    let st = law.initial_state(0.0, &x).unwrap();
    let err = law.evaluate(0.0, &x, &st).unwrap_err();
    assert!(
        matches!(err, asmc_core::ControlError::NonFinite { .. }),
        "{err:?}"
    );
    let plain = leakage_law(base_model(), boxed(), &params()).unwrap();
    let err = plain
        .evaluate_with_drift(0.0, &x, &st, &Vector2::new(0.0, f64::INFINITY), 0.0)
        .unwrap_err();
    assert!(
        matches!(
            err,
            asmc_core::ControlError::NonFinite {
                what: "external known drift",
                ..
            }
        ),
        "{err:?}"
    );
}

/// The sampling pre-flight predicts the plant with its known drift: with `beta = beta_lo` the
/// cancellation is exact, so its one-step moves and wall ratios are those of the drift-free
/// loop; without the drift in its prediction it would see the command's `-a_k` alone.
#[test]
fn the_preflight_predicts_with_the_known_drift() {
    use asmc_core::controller::PreflightConfig;
    let free = leakage_law(base_model(), boxed(), &params()).unwrap();
    let known = leakage_law(WithKnownDrift::new(base_model(), drift), boxed(), &params()).unwrap();
    let cfg = PreflightConfig::new(100.0, 0.1, 1.0).unwrap();
    for x in [
        Vector2::new(0.5, -0.4),
        Vector2::new(-0.8, 0.2),
        Vector2::new(0.0, 0.85),
    ] {
        let a = free.preflight(0.0, &x, &cfg).unwrap();
        let b = known.preflight(0.0, &x, &cfg).unwrap();
        assert!(
            (a.worst_wall_ratio - b.worst_wall_ratio).abs() <= 1e-9 * a.worst_wall_ratio.max(1e-9),
            "{} vs {}",
            a.worst_wall_ratio,
            b.worst_wall_ratio
        );
    }
}
