//! The continuous simulator with dense output (`ContinuousConfig::dense_output`): the record
//! instants are interpolated inside Dopri5's steps; the records, the stop reasons and their
//! located times are those of the run without it, to the integrator's accuracy.

use asmc_constraints::LogisticBox;
use asmc_core::sim::{
    run_continuous, BoxMonitor, ContinuousConfig, Integrator, Outcome, Sample, Stop,
};
use asmc_core::{
    leakage_law, ControlError, Evaluation, FeedbackController, FnModel, Gain, LeakageLawParams,
    OutputLost, Plant, Signals,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

type V2 = Vector2<f64>;
type M2 = Matrix2<f64>;

fn phi(x: &V2) -> M2 {
    M2::new(1.0 + 0.3 * x[1].sin(), 0.2, -0.1, 0.8 + 0.2 * x[0].cos())
}

fn alpha0(x: &V2) -> f64 {
    2.0 * x.norm()
}

type Model = FnModel<f64, fn(&V2) -> M2, fn(&V2) -> f64>;

fn model() -> Model {
    FnModel::new(phi as fn(&V2) -> M2, alpha0 as fn(&V2) -> f64, 0.5).unwrap()
}

/// `xdot = amp sin(freq t) (1, -1) + beta(t) Phi(x) u`, `beta = 0.5 + 0.25 (1 + sin t)`, the
/// command latched in the state.
#[derive(Debug, Clone, Copy)]
struct Forced {
    amp: f64,
    freq: f64,
}

impl Plant<f64, 2> for Forced {
    type State = (V2, V2);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        let alpha = V2::new(1.0, -1.0) * (self.amp * (self.freq * t).sin());
        let beta = 0.5 + 0.25 * (1.0 + t.sin());
        (alpha + phi(&s.0) * s.1 * beta, V2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &V2) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<V2, OutputLost> {
        Ok(s.0)
    }
}

/// `(t, x, u)` of every record.
type Rows = Vec<(f64, V2, V2)>;

fn config(t_end: f64, record_dt: f64, rtol: f64, dense: bool) -> ContinuousConfig<f64, 2> {
    let mut cfg = ContinuousConfig::new(t_end, record_dt).unwrap();
    cfg.integrator = Integrator::Dopri5 {
        rtol,
        atol: rtol * 1e-2,
        max_step: 0.1,
    };
    cfg.dense_output = dense;
    cfg
}

fn run<C: FeedbackController<f64, 2>, P: Plant<f64, 2, State = (V2, V2)>>(
    law: &C,
    plant: &P,
    x0: V2,
    cfg: &ContinuousConfig<f64, 2>,
) -> (Rows, Outcome) {
    let mut rows = Vec::new();
    let mut obs = |s: &Sample<'_, f64, 2, (V2, V2), C::State>| rows.push((s.t, s.x, s.eval.u));
    let out = run_continuous(plant, law, &mut obs, (x0, V2::zeros()), cfg).unwrap();
    (rows, out)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Law (9) on a perturbed plant: with and without dense output the same record instants
    /// (bit for bit) and outcome, and states within the tolerance's order of each other and of
    /// a tight reference; with dense output the steps do not depend on the record spacing
    /// (the records at the common instants of two spacings are the same to the bit).
    #[test]
    fn dense_records_match_the_segmented_run(
        s0 in -0.8f64..0.8,
        s1 in -0.8f64..0.8,
        amp in 0.0f64..1.5,
        freq in 0.1f64..6.0,
        rtol in prop_oneof![Just(1e-6), Just(1e-8)],
    ) {
        let b = LogisticBox::new(V2::new(-1.0, -1.0), V2::new(1.0, 1.0)).unwrap();
        let law = leakage_law(model(), b, &LeakageLawParams::paper()).unwrap();
        let plant = Forced { amp, freq };
        let x0 = V2::new(s0, s1);
        let (reference, _) = run(&law, &plant, x0, &config(4.0, 0.125, 1e-12, false));
        let (seg, o_seg) = run(&law, &plant, x0, &config(4.0, 0.125, rtol, false));
        let (dense, o_dense) = run(&law, &plant, x0, &config(4.0, 0.125, rtol, true));
        prop_assert_eq!(o_seg.stop, Stop::Completed);
        prop_assert_eq!(o_dense.stop, Stop::Completed);
        prop_assert_eq!((o_dense.samples, o_dense.t_end), (o_seg.samples, o_seg.t_end));
        let tol = 200.0 * rtol;
        for ((r, a), d) in reference.iter().zip(&seg).zip(&dense) {
            prop_assert_eq!(r.0.to_bits(), d.0.to_bits());
            prop_assert_eq!(a.0.to_bits(), d.0.to_bits());
            let (ea, ed) = ((a.1 - r.1).amax(), (d.1 - r.1).amax());
            prop_assert!(ed <= tol, "t = {}: dense error {ed:e}, segmented {ea:e}", d.0);
        }
        // Twice the records, the same steps: the common instants agree exactly.
        let (fine, o_fine) = run(&law, &plant, x0, &config(4.0, 0.0625, rtol, true));
        prop_assert_eq!(o_fine.steps, o_dense.steps);
        for (d, f) in dense.iter().zip(fine.iter().step_by(2)) {
            prop_assert_eq!(d.0.to_bits(), f.0.to_bits());
            prop_assert_eq!(d.1, f.1);
            prop_assert_eq!(d.2, f.2);
        }
    }
}

/// Law (9) with its evaluations counted: at accepted points (`evaluate`) and at stages
/// (`evaluate_stage`).
struct Counted<C> {
    law: C,
    at_points: std::cell::Cell<usize>,
    at_stages: std::cell::Cell<usize>,
}

impl<C: FeedbackController<f64, 2>> FeedbackController<f64, 2> for Counted<C> {
    type State = C::State;
    fn initial_state(&self, t0: f64, x0: &V2) -> Result<Self::State, ControlError> {
        self.law.initial_state(t0, x0)
    }
    fn evaluate(
        &self,
        t: f64,
        x: &V2,
        s: &Self::State,
    ) -> Result<Evaluation<f64, 2, Self::State>, ControlError> {
        self.at_points.set(self.at_points.get() + 1);
        self.law.evaluate(t, x, s)
    }
    fn evaluate_stage(
        &self,
        t: f64,
        x: &V2,
        s: &Self::State,
    ) -> Result<Evaluation<f64, 2, Self::State>, ControlError> {
        self.at_stages.set(self.at_stages.get() + 1);
        self.law.evaluate_stage(t, x, s)
    }
    fn has_discrete_transitions(&self) -> bool {
        self.law.has_discrete_transitions()
    }
}

/// With dense output a record instant evaluates the law once: the evaluation that checks the
/// interpolated point is the record's (it was made twice, once to check and once to record).
/// The stages are evaluated as before and the records are the uncounted law's, bit for bit.
#[test]
fn a_dense_record_instant_evaluates_the_law_once() {
    let b = LogisticBox::new(V2::new(-1.0, -1.0), V2::new(1.0, 1.0)).unwrap();
    let law = leakage_law(model(), b, &LeakageLawParams::paper()).unwrap();
    let counted = Counted {
        law: leakage_law(model(), b, &LeakageLawParams::paper()).unwrap(),
        at_points: Default::default(),
        at_stages: Default::default(),
    };
    let plant = Forced {
        amp: 1.0,
        freq: 3.0,
    };
    let cfg = config(4.0, 0.05, 1e-7, true);
    let x0 = V2::new(0.3, -0.4);
    let (rows, out) = run(&counted, &plant, x0, &cfg);
    let (plain, _) = run(&law, &plant, x0, &cfg);
    assert_eq!(out.stop, Stop::Completed);
    assert_eq!(rows, plain);
    assert_eq!(counted.at_points.get(), out.samples, "{out:?}");
    // Six stages per trial step, one at the start.
    assert_eq!(
        counted.at_stages.get(),
        6 * out.steps.attempted() + 1,
        "{out:?}"
    );
}

/// A controller without state, transitions or effect: `u = 0`.
struct Idle;

impl FeedbackController<f64, 2> for Idle {
    type State = ();
    fn initial_state(&self, _t0: f64, _x0: &V2) -> Result<Self::State, ControlError> {
        Ok(())
    }
    fn evaluate(
        &self,
        _t: f64,
        x: &V2,
        _s: &Self::State,
    ) -> Result<Evaluation<f64, 2, Self::State>, ControlError> {
        Ok(Evaluation {
            u: V2::zeros(),
            state: (),
            derivative: (),
            signals: Signals {
                zeta: *x,
                chi: *x,
                sigma: *x,
                kappa: V2::zeros(),
                e: *x,
                gain: Gain::Scalar(0.0),
                h: 1.0,
                f_norm: 1.0,
                v: V2::zeros(),
                restarted: false,
                clamped: false,
            },
        })
    }
    fn has_discrete_transitions(&self) -> bool {
        false
    }
}

/// `xdot = v`, constant: the state crosses `x_0 = 1` at `(1 - x0) / v` exactly.
struct Drift {
    v: V2,
}

impl Plant<f64, 2> for Drift {
    type State = (V2, V2);
    fn derivative(&self, _t: f64, _s: &Self::State) -> Self::State {
        (self.v, V2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &V2) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<V2, OutputLost> {
        Ok(s.0)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// A box exit is stopped at its located time with dense output as without it: within the
    /// event tolerance of the exact crossing, after the same record instants.
    #[test]
    fn a_box_exit_is_located_as_without_dense_output(
        x0 in -0.5f64..0.5,
        v in 0.05f64..3.0,
        record_dt in prop_oneof![Just(0.02), Just(0.1), Just(0.3)],
    ) {
        let plant = Drift { v: V2::new(v, 0.0) };
        let exact = (1.0 - x0) / v;
        let t_end = exact + 1.0;
        let monitor = BoxMonitor::new(V2::new(-1.0, -1.0), V2::new(1.0, 1.0)).unwrap();
        let mut outcomes = Vec::new();
        for dense in [false, true] {
            let mut cfg = config(t_end, record_dt, 1e-8, dense);
            cfg.monitor = Some(monitor);
            let (rows, out) = run(&Idle, &plant, V2::new(x0, 0.0), &cfg);
            let Stop::ConstraintViolated { t, component, .. } = out.stop else {
                return Err(TestCaseError::fail(format!("{:?}", out.stop)));
            };
            prop_assert_eq!(component, 0);
            prop_assert!((t - exact).abs() <= 2e-9, "dense {dense}: {t} vs {exact}");
            prop_assert!(rows.iter().all(|r| r.0 < t));
            outcomes.push((rows.len(), out.samples));
        }
        prop_assert_eq!(outcomes[0], outcomes[1]);
    }
}

/// On a smooth flow the steps with dense output are set by the tolerance alone: the same at
/// any record spacing (down to 1/64 s, six records per step) and fewer than a run whose steps
/// end at every record instant, which takes at least one per record.
#[test]
fn dense_steps_do_not_depend_on_the_record_spacing() {
    let plant = Forced {
        amp: 1.0,
        freq: 3.0,
    };
    let x0 = V2::new(0.1, 0.2);
    let (_, coarse) = run(&Idle, &plant, x0, &config(4.0, 0.25, 1e-6, true));
    for record_dt in [0.125, 1.0 / 64.0] {
        let (rows, dense) = run(&Idle, &plant, x0, &config(4.0, record_dt, 1e-6, true));
        let (_, seg) = run(&Idle, &plant, x0, &config(4.0, record_dt, 1e-6, false));
        assert_eq!(dense.steps, coarse.steps, "record_dt {record_dt}");
        assert!(
            dense.steps.accepted < seg.steps.accepted,
            "{dense:?} {seg:?}"
        );
        assert_eq!(rows.len(), dense.samples);
        assert!(seg.steps.accepted >= dense.samples - 1);
    }
    assert!(coarse.steps.accepted < 64, "{coarse:?}");
}

/// `x_0' = w cos(w t)`: `x_0 = sin(w t)`, whose peak 1 stays inside a wall at `1 + margin`.
struct Oscillator {
    w: f64,
}

impl Plant<f64, 2> for Oscillator {
    type State = (V2, V2);
    fn derivative(&self, t: f64, _s: &Self::State) -> Self::State {
        (V2::new(self.w * (self.w * t).cos(), 0.0), V2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &V2) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<V2, OutputLost> {
        Ok(s.0)
    }
}

/// Between two step ends inside the box, the interpolant may cross a wall the flow does not
/// reach (a peak 1e-10 below it). A record instant there is reached by the segment loop, so a
/// run never stops at a record instant on an interpolated state beyond the wall: without the
/// fallback, 8 of these 1,500 runs did at 0.1 s (e.g. w = 1.87 at t = 4.2, 1.56e-11 beyond the
/// wall) and 16 at 0.02 s (found by review).
#[test]
fn no_stop_at_an_interpolated_record_beyond_a_wall() {
    let margin = 1e-10;
    let monitor = BoxMonitor::new(V2::new(-2.0, -1.0), V2::new(1.0 + margin, 1.0)).unwrap();
    for record_dt in [0.1, 0.02] {
        for i in 0..1500 {
            let w = 0.5 + f64::from(i) * 0.002;
            let mut cfg = ContinuousConfig::new(6.0, record_dt).unwrap();
            cfg.integrator = Integrator::Dopri5 {
                rtol: 1e-7,
                atol: 1e-9,
                max_step: 0.1,
            };
            assert!(cfg.dense_output);
            cfg.budget.max_steps = 50_000;
            cfg.monitor = Some(monitor);
            let mut obs = |_s: &Sample<'_, f64, 2, (V2, V2), ()>| {};
            let out = run_continuous(
                &Oscillator { w },
                &Idle,
                &mut obs,
                (V2::zeros(), V2::zeros()),
                &cfg,
            )
            .unwrap();
            if let Stop::ConstraintViolated {
                t, value, upper, ..
            } = out.stop
            {
                let on_record = (t / record_dt - (t / record_dt).round()).abs() < 1e-9;
                assert!(
                    !(on_record && value > upper),
                    "w = {w}, record {record_dt}: stopped at record t = {t} on {value} > {upper}"
                );
            }
        }
        // The flow never leaves; the stops that remain are located ones, where Dopri5's own
        // step ends overshoot a wall 1e-10 above the peak at rtol 1e-7 (measured: 37 of the
        // 1,500 at 0.1 s, none at 0.02 s).
    }
}
