//! The continuous simulator's evaluations with its steps ended at every record instant
//! (`ContinuousConfig::dense_output` false): a controller without discrete transitions
//! (`FeedbackController::has_discrete_transitions` false) is not evaluated after each accepted
//! step, and Dopri5's first stage is carried across record instants (first-same-as-last); both
//! leave the run bit for bit as it was, with fewer evaluations.

use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::sim::{run_continuous, ContinuousConfig, Integrator, Outcome, Sample};
use asmc_core::{
    barrier_law, leakage_law, obeid_law, BarrierLawParams, BarrierPolicy, ControlError, Evaluation,
    FeedbackController, FnModel, LeakageLawParams, ObeidParams, OutputLost, Plant,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;
use std::cell::Cell;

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

/// `xdot = amp sin(freq t) (1, -1) + beta(t) Phi(x) u`, `beta = 0.5 + 0.25 (1 + sin t)`: a
/// smooth perturbed plant of the form (1), the command latched in the state.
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

/// A controller that counts its evaluations and declares discrete transitions as told
/// (`declare_transitions: true`, the safe default, has the simulator evaluate after every step).
struct Counting<'a, C> {
    inner: &'a C,
    declare_transitions: bool,
    evaluations: Cell<usize>,
    stages: Cell<usize>,
}

impl<'a, C> Counting<'a, C> {
    fn new(inner: &'a C, declare_transitions: bool) -> Self {
        Self {
            inner,
            declare_transitions,
            evaluations: Cell::new(0),
            stages: Cell::new(0),
        }
    }
}

impl<C: FeedbackController<f64, 2>> FeedbackController<f64, 2> for Counting<'_, C> {
    type State = C::State;
    fn initial_state(&self, t0: f64, x0: &V2) -> Result<Self::State, ControlError> {
        self.inner.initial_state(t0, x0)
    }
    fn evaluate(
        &self,
        t: f64,
        x: &V2,
        s: &Self::State,
    ) -> Result<Evaluation<f64, 2, Self::State>, ControlError> {
        self.evaluations.set(self.evaluations.get() + 1);
        self.inner.evaluate(t, x, s)
    }
    fn evaluate_stage(
        &self,
        t: f64,
        x: &V2,
        s: &Self::State,
    ) -> Result<Evaluation<f64, 2, Self::State>, ControlError> {
        self.stages.set(self.stages.get() + 1);
        self.inner.evaluate_stage(t, x, s)
    }
    fn has_discrete_transitions(&self) -> bool {
        self.declare_transitions || self.inner.has_discrete_transitions()
    }
}

/// Every recorded value's bits: time, state, command, controller state, gain signal.
type Record = Vec<Vec<u64>>;

fn run<C: FeedbackController<f64, 2>>(
    law: &Counting<'_, C>,
    plant: &Forced,
    x0: V2,
    record_dt: f64,
    rtol: f64,
) -> (Record, Outcome)
where
    C::State: core::fmt::Debug,
{
    let mut cfg = ContinuousConfig::new(4.0, record_dt).unwrap();
    cfg.integrator = Integrator::Dopri5 {
        rtol,
        atol: rtol * 1e-2,
        max_step: 0.1,
    };
    // Steps ended at every record instant (tests/sim_dense.rs has the dense output's runs).
    cfg.dense_output = false;
    let mut rec = Vec::new();
    let mut obs = |s: &Sample<'_, f64, 2, (V2, V2), C::State>| {
        let mut v = vec![s.t.to_bits()];
        v.extend(s.x.iter().map(|a| a.to_bits()));
        v.extend(s.eval.u.iter().map(|a| a.to_bits()));
        v.extend(s.eval.signals.sigma.iter().map(|a| a.to_bits()));
        // The controller state, by its debug form (every field, exactly).
        v.extend(format!("{:?}", s.eval.state).bytes().map(u64::from));
        rec.push(v);
    };
    let out = run_continuous(plant, law, &mut obs, (x0, V2::zeros()), &cfg).unwrap();
    (rec, out)
}

#[test]
fn the_library_declares_transitions_where_it_takes_them() {
    let law9 = leakage_law(model(), IdentityMap, &LeakageLawParams::paper()).unwrap();
    assert!(!law9.has_discrete_transitions());
    let obeid = obeid_law(model(), IdentityMap, &ObeidParams::paper()).unwrap();
    assert!(obeid.has_discrete_transitions());
    let b = LogisticBox::new(V2::new(-1.0, -1.0), V2::new(1.0, 1.0)).unwrap();
    let p = BarrierLawParams::paper();
    assert!(!barrier_law(model(), b, &p)
        .unwrap()
        .has_discrete_transitions());
    let restart = p.with_policy(BarrierPolicy::RestartReference);
    assert!(barrier_law(model(), b, &restart)
        .unwrap()
        .has_discrete_transitions());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Law (9) (no transitions) run as it is and declared as having transitions: the same
    /// records and outcome to the bit; as it is, evaluated only at the record instants, and
    /// Dopri5's first stage evaluated once per run (then carried from step to step and across
    /// record instants: six new stages per attempted step).
    #[test]
    fn skipping_the_after_step_evaluation_changes_nothing(
        s0 in -0.8f64..0.8,
        s1 in -0.8f64..0.8,
        amp in 0.0f64..1.5,
        freq in 0.1f64..6.0,
        // Dyadic spacings: every record instant `k dt` is exact, so every segment ends exactly
        // at its end (a segment that ends within Dopri5's smallest step of it, `t + h` rounding
        // to just below, does not carry its last stage: not counted here).
        record_dt in prop_oneof![Just(1.0 / 64.0), Just(1.0 / 16.0), Just(0.125), Just(0.25)],
        rtol in prop_oneof![Just(1e-5), Just(1e-7), Just(1e-9)],
    ) {
        let b = LogisticBox::new(V2::new(-1.0, -1.0), V2::new(1.0, 1.0)).unwrap();
        let law = leakage_law(model(), b, &LeakageLawParams::paper()).unwrap();
        let plant = Forced { amp, freq };
        let x0 = V2::new(s0, s1);
        let skipping = Counting::new(&law, false);
        let evaluating = Counting::new(&law, true);
        let (ra, oa) = run(&skipping, &plant, x0, record_dt, rtol);
        let (rb, ob) = run(&evaluating, &plant, x0, record_dt, rtol);
        prop_assert_eq!(oa, ob);
        prop_assert!(ra == rb, "the records differ");
        let steps = oa.steps;
        prop_assert_eq!(steps.forced, 0);
        prop_assert_eq!(skipping.evaluations.get(), oa.samples);
        prop_assert_eq!(skipping.stages.get(), 6 * steps.attempted() + 1);
        prop_assert_eq!(evaluating.stages.get(), 6 * steps.attempted() + 1);
        // After every accepted step, and once at t0 (the later record instants reuse it).
        prop_assert_eq!(evaluating.evaluations.get(), steps.accepted + 1);
    }
}
