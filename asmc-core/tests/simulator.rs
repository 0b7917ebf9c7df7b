//! The steppable simulators: a run advanced in pieces is bit-for-bit the run made in one call
//! (both modes, both integrators, with stops), the resting points of `advance_to`, its
//! rejections, and observers that start, finish and stop runs.

mod common;
use asmc_constraints::LogisticBox;
use asmc_core::sim::{
    run_continuous, run_sampled, BoxMonitor, ContinuousConfig, ContinuousSimulator,
    ControllerUpdate, Integrator, Observer, Outcome, Record, Recorder, Sample, SampledConfig,
    SampledSimulator, Status, Stop,
};
use asmc_core::{
    barrier_law, BarrierLawParams, BarrierPolicy, FeedbackController, FnModel, PerfectSensor,
};
use core::ops::ControlFlow;
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

type V2 = Vector2<f64>;
type PlantState = (V2, V2);

fn law(
    half_width: f64,
) -> asmc_core::LeakageLaw<f64, 2, impl asmc_core::Model<f64, 2> + Copy, LogisticBox<f64, 2>> {
    common::fast_law9(half_width)
}

fn plant(amp: f64) -> common::TestPlant {
    common::TestPlant { amp, beta_min: 0.5 }
}

const X0: PlantState = (Vector2::new(0.6, -0.4), Vector2::new(0.0, 0.0));

/// Every field of a row as bits, so that comparisons are exact (and NaN-proof).
fn bits(rows: &[Record<f64, 2>]) -> Vec<u64> {
    rows.iter()
        .flat_map(|r| {
            let vs = [r.x, r.measured, r.zeta, r.sigma, r.e, r.u];
            core::iter::once(r.t)
                .chain(core::iter::once(r.gain))
                .chain(vs.into_iter().flat_map(|v| [v[0], v[1]]))
                .map(f64::to_bits)
                .collect::<Vec<_>>()
        })
        .collect()
}

fn assert_same(one: (Outcome, Vec<Record<f64, 2>>), pieces: (Outcome, Vec<Record<f64, 2>>)) {
    assert_eq!(one.0, pieces.0);
    assert_eq!(one.0.t_end.to_bits(), pieces.0.t_end.to_bits());
    assert_eq!(one.1.len(), pieces.1.len());
    assert_eq!(bits(&one.1), bits(&pieces.1));
}

/// The sampled settings under test: `mode` picks the integrator and the controller update.
fn sampled_cfg(mode: u8, t_end: f64, fs: f64) -> SampledConfig<f64, 2> {
    let mut cfg = SampledConfig::new(t_end, fs).unwrap();
    if mode & 1 == 1 {
        cfg.integrator = Integrator::Dopri5 {
            rtol: 1e-6,
            atol: 1e-9,
            max_step: 1.0 / fs,
        };
    }
    if mode & 2 == 2 {
        cfg.update = ControllerUpdate::IntegratedOverHold;
    }
    cfg
}

fn sampled_in_one<C: FeedbackController<f64, 2>>(
    p: &common::TestPlant,
    ctrl: &C,
    x0: PlantState,
    cfg: &SampledConfig<f64, 2>,
) -> (Outcome, Vec<Record<f64, 2>>) {
    let mut rec = Recorder::default();
    let out = run_sampled(p, ctrl, &mut PerfectSensor, &mut rec, x0, cfg).unwrap();
    (out, rec.rows)
}

fn sampled_in_pieces<C: FeedbackController<f64, 2>>(
    p: &common::TestPlant,
    ctrl: &C,
    x0: PlantState,
    cfg: &SampledConfig<f64, 2>,
    targets: &[f64],
) -> (Outcome, Vec<Record<f64, 2>>) {
    let mut sim =
        SampledSimulator::new(p, ctrl, PerfectSensor, Recorder::default(), x0, cfg).unwrap();
    for &t in targets {
        let status = sim.advance_to(t).unwrap();
        // Rests at the last sample instant at or before the target, that sample pending; "at
        // or before" with the grid's tolerance of 1e-6 samples per sample from `t0`
        // (`SampledSimulator::advance_to`): a target of 1.96666635 at 30 Hz reaches 59 / 30,
        // 3e-7 s after it (a fresh draw).
        if status == Status::Reached {
            let k = sim.sample_index();
            let n = (t - cfg.t0) * cfg.fs;
            let past = (sim.time() - t) * cfg.fs;
            assert!(past <= 1e-6 * n.max(1.0) + 1e-9, "{t}: at {}", sim.time());
            assert!(t < sim.time() + 1.0 / cfg.fs + 1e-9);
            assert_eq!(sim.samples(), k);
            assert!(sim.outcome().is_none());
        }
    }
    let out = sim.finish();
    assert_eq!(sim.outcome(), Some(out));
    let (_, rec) = sim.into_parts();
    (out, rec.rows)
}

fn continuous_cfg(t_end: f64, record_dt: f64) -> ContinuousConfig<f64, 2> {
    let mut cfg = ContinuousConfig::new(t_end, record_dt).unwrap();
    // A looser tolerance than the default, so that each segment takes several adaptive steps.
    cfg.integrator = Integrator::Dopri5 {
        rtol: 1e-6,
        atol: 1e-9,
        max_step: record_dt,
    };
    cfg
}

fn continuous_in_one<C: FeedbackController<f64, 2>>(
    p: &common::TestPlant,
    ctrl: &C,
    x0: PlantState,
    cfg: &ContinuousConfig<f64, 2>,
) -> (Outcome, Vec<Record<f64, 2>>) {
    let mut rec = Recorder::default();
    let out = run_continuous(p, ctrl, &mut rec, x0, cfg).unwrap();
    (out, rec.rows)
}

fn continuous_in_pieces<C: FeedbackController<f64, 2>>(
    p: &common::TestPlant,
    ctrl: &C,
    x0: PlantState,
    cfg: &ContinuousConfig<f64, 2>,
    targets: &[f64],
) -> (Outcome, Vec<Record<f64, 2>>) {
    let mut sim = ContinuousSimulator::new(p, ctrl, Recorder::default(), x0, cfg).unwrap();
    for &t in targets {
        if sim.advance_to(t).unwrap() == Status::Reached {
            // "At or before" with the record grid's tolerance, as in `sampled_in_pieces`.
            let n = (t - cfg.t0) / cfg.record_dt;
            let past = (sim.time() - t) / cfg.record_dt;
            assert!(past <= 1e-6 * n.max(1.0) + 1e-9, "{t}: at {}", sim.time());
            assert!(t < sim.time() + cfg.record_dt + 1e-9);
            assert_eq!(sim.samples(), sim.record_index());
        }
    }
    let out = sim.finish();
    (out, sim.into_observer().rows)
}

/// Increasing targets in `[0, t_max)`, with a repeat.
fn targets(t_max: f64) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0..t_max, 0..6).prop_map(|mut v| {
        v.sort_by(f64::total_cmp);
        if let Some(&first) = v.first() {
            v.insert(0, first);
        }
        v
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(common::case_count(64)))]

    #[test]
    fn sampled_runs_in_pieces_are_bit_identical(mode in 0u8..4, ts in targets(5.0)) {
        let p = plant(0.3);
        let cfg = sampled_cfg(mode, 4.0, 30.0);
        assert_same(
            sampled_in_one(&p, &law(1.0), X0, &cfg),
            sampled_in_pieces(&p, &law(1.0), X0, &cfg, &ts),
        );
    }

    #[test]
    fn sampled_runs_that_stop_are_bit_identical_in_pieces(mode in 0u8..4, ts in targets(1.0)) {
        // At 10 Hz these gains overshoot: the monitor (or the controller's box) stops the run
        // after a few samples.
        let p = plant(0.3);
        let mut cfg = sampled_cfg(mode, 4.0, 10.0);
        cfg.monitor = Some(BoxMonitor::new(V2::repeat(-1.0), V2::repeat(1.0)).unwrap());
        let one = sampled_in_one(&p, &law(1.0), X0, &cfg);
        prop_assert!(one.0.stop != Stop::Completed && one.0.samples > 2, "{:?}", one.0);
        assert_same(one, sampled_in_pieces(&p, &law(1.0), X0, &cfg, &ts));
    }

    #[test]
    fn runs_with_phase_switches_and_restarts_are_bit_identical_in_pieces(
        restart in any::<bool>(),
        ts in targets(3.0),
    ) {
        // Law (21) switches phase at Tc = 1 (and may restart its reference in sampled mode):
        // discrete transitions at accepted points, and the reused step-end evaluation.
        let model = FnModel::new(|_x: &V2| Matrix2::identity(), |_x: &V2| 0.0, 0.5).unwrap();
        let bx = LogisticBox::new(V2::repeat(-1.0), V2::repeat(1.0)).unwrap();
        let mut bp = BarrierLawParams::paper();
        bp.tc = 1.0;
        if restart {
            bp = bp.with_policy(BarrierPolicy::RestartReference);
        }
        let l21 = barrier_law(model, bx, &bp).unwrap();
        let p = plant(0.3);
        let cfg = sampled_cfg(1, 2.5, 30.0);
        assert_same(
            sampled_in_one(&p, &l21, X0, &cfg),
            sampled_in_pieces(&p, &l21, X0, &cfg, &ts),
        );
        let cfg = continuous_cfg(2.5, 0.05);
        assert_same(
            continuous_in_one(&p, &l21, X0, &cfg),
            continuous_in_pieces(&p, &l21, X0, &cfg, &ts),
        );
    }

    #[test]
    fn continuous_runs_in_pieces_are_bit_identical(ts in targets(5.0)) {
        let p = plant(0.3);
        let cfg = continuous_cfg(4.0, 0.05);
        assert_same(
            continuous_in_one(&p, &law(1.0), X0, &cfg),
            continuous_in_pieces(&p, &law(1.0), X0, &cfg, &ts),
        );
    }

    #[test]
    fn continuous_runs_that_stop_are_bit_identical_in_pieces(ts in targets(0.5)) {
        // A strong perturbation pushes x out of a small monitored box within a few records.
        let p = plant(2.0);
        let mut cfg = continuous_cfg(2.0, 0.01);
        cfg.monitor = Some(BoxMonitor::new(V2::repeat(-0.1), V2::repeat(0.1)).unwrap());
        let x0 = (V2::zeros(), V2::zeros());
        let one = continuous_in_one(&p, &law(1.0), x0, &cfg);
        prop_assert!(one.0.stop != Stop::Completed && one.0.samples > 2, "{:?}", one.0);
        assert_same(one, continuous_in_pieces(&p, &law(1.0), x0, &cfg, &ts));
    }
}

#[test]
fn the_step_size_memory_is_carried_across_pieces() {
    let p = plant(0.3);
    let cfg = sampled_cfg(1, 2.0, 30.0);
    let l = law(1.0);
    let mut sim = SampledSimulator::new(&p, &l, PerfectSensor, (), X0, &cfg).unwrap();
    assert_eq!(sim.step_size(), 0.0);
    sim.advance_to(1.0).unwrap();
    assert!(sim.step_size() > 0.0);
    assert!(sim.step_stats().accepted >= 30);
    assert_eq!(sim.sample_index(), 30);
    assert!((sim.time() - 1.0).abs() < 1e-12);
    assert!(sim.controller_state().is_some());
}

#[test]
fn advance_to_rejects_nan_and_earlier_targets() {
    let p = plant(0.3);
    let l = law(1.0);
    let cfg = SampledConfig::new(2.0, 50.0).unwrap();
    let mut sim = SampledSimulator::new(&p, &l, PerfectSensor, (), X0, &cfg).unwrap();
    assert_eq!(sim.advance_to(f64::NAN).unwrap_err().name, "t");
    assert_eq!(sim.advance_to(-1.0).unwrap_err().name, "t");
    assert_eq!(sim.advance_to(1.0).unwrap(), Status::Reached);
    // The same target again is no step at all; an earlier one is an error.
    assert_eq!(sim.advance_to(1.0).unwrap(), Status::Reached);
    assert_eq!(sim.sample_index(), 50);
    let e = sim.advance_to(0.5).unwrap_err();
    assert_eq!((e.name.as_str(), e.value.as_str()), ("t", "0.5"));
    let mut cs =
        ContinuousSimulator::new(&p, &l, (), X0, &ContinuousConfig::new(1.0, 0.1).unwrap())
            .unwrap();
    assert_eq!(cs.advance_to(f64::NAN).unwrap_err().name, "t");
}

#[test]
fn an_ended_run_stays_ended() {
    let p = plant(0.3);
    let l = law(1.0);
    let cfg = SampledConfig::new(1.0, 50.0).unwrap();
    let mut sim = SampledSimulator::new(&p, &l, PerfectSensor, Hooks::default(), X0, &cfg).unwrap();
    let Status::Ended(out) = sim.advance_to(5.0).unwrap() else {
        panic!("a target past the end ends the run")
    };
    assert_eq!(out.stop, Stop::Completed);
    assert_eq!(sim.advance_to(6.0).unwrap(), Status::Ended(out));
    assert_eq!(sim.finish(), out);
    let (_, hooks) = sim.into_parts();
    assert_eq!(hooks.finishes, vec![out]);
    assert_eq!(hooks.observed, 51);
}

/// Records its hooks' calls.
#[derive(Debug, Default)]
struct Hooks {
    starts: Vec<(f64, PlantState)>,
    observed: usize,
    finishes: Vec<Outcome>,
}

impl<CS> Observer<f64, 2, PlantState, CS> for Hooks {
    fn start(&mut self, t0: f64, plant: &PlantState) {
        self.starts.push((t0, *plant));
    }
    fn observe(&mut self, _s: &Sample<'_, f64, 2, PlantState, CS>) -> ControlFlow<()> {
        self.observed += 1;
        ControlFlow::Continue(())
    }
    fn finish(&mut self, outcome: &Outcome) {
        self.finishes.push(*outcome);
    }
}

#[test]
fn start_and_finish_are_called_once_with_the_run_s_values() {
    let p = plant(0.3);
    let l = law(1.0);
    let mut cfg = SampledConfig::new(2.0, 50.0).unwrap();
    cfg.t0 = 0.5;
    let mut hooks = Hooks::default();
    let out = run_sampled(&p, &l, &mut PerfectSensor, &mut hooks, X0, &cfg).unwrap();
    assert_eq!(hooks.starts, vec![(0.5, X0)]);
    assert_eq!(hooks.finishes, vec![out]);
    assert_eq!(hooks.observed, out.samples);
    assert_eq!(out.samples, 76);

    // In pieces: still once each, the finish when the run ends.
    let mut sim = ContinuousSimulator::new(
        &p,
        &l,
        Hooks::default(),
        X0,
        &ContinuousConfig::new(1.0, 0.1).unwrap(),
    )
    .unwrap();
    assert_eq!(sim.observer().starts, vec![(0.0, X0)]);
    sim.advance_to(0.5).unwrap();
    assert!(sim.observer().finishes.is_empty());
    let out = sim.finish();
    sim.advance_to(2.0).unwrap();
    assert_eq!(sim.observer().starts.len(), 1);
    assert_eq!(sim.observer().finishes, vec![out]);
    assert_eq!(sim.observer().observed, 11);

    // A stop (the monitor) ends the run too.
    let p2 = plant(2.0);
    let mut cfg = SampledConfig::new(10.0, 2.0).unwrap();
    cfg.monitor = Some(BoxMonitor::new(V2::repeat(-0.05), V2::repeat(0.05)).unwrap());
    let mut hooks = Hooks::default();
    let x0 = (V2::zeros(), V2::zeros());
    let out = run_sampled(&p2, &law(0.05), &mut PerfectSensor, &mut hooks, x0, &cfg).unwrap();
    assert_eq!(out.stop.name(), "constraint_violated");
    assert_eq!(hooks.finishes, vec![out]);

    // A run that cannot start (x0 outside the controller's box) starts and finishes, observing
    // nothing.
    let mut hooks = Hooks::default();
    let outside = (V2::new(2.0, 0.0), V2::zeros());
    let cfg = SampledConfig::new(1.0, 50.0).unwrap();
    let out = run_sampled(&p, &l, &mut PerfectSensor, &mut hooks, outside, &cfg).unwrap();
    assert_eq!(out.stop.name(), "outside_constraint");
    assert_eq!((out.samples, hooks.observed), (0, 0));
    assert_eq!(hooks.starts, vec![(0.0, outside)]);
    assert_eq!(hooks.finishes, vec![out]);
    let mut sim = SampledSimulator::new(&p, &l, PerfectSensor, (), outside, &cfg).unwrap();
    assert!(sim.controller_state().is_none());
    assert_eq!(sim.advance_to(0.5).unwrap(), Status::Ended(out));
}

/// Stops the run after observing sample `n` (counted from 0).
struct StopAt {
    n: usize,
    seen: usize,
}

impl<CS> Observer<f64, 2, PlantState, CS> for StopAt {
    fn observe(&mut self, _s: &Sample<'_, f64, 2, PlantState, CS>) -> ControlFlow<()> {
        self.seen += 1;
        if self.seen > self.n {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

#[test]
fn an_observer_stops_a_run_at_a_given_sample() {
    let p = plant(0.3);
    let l = law(1.0);
    let cfg = SampledConfig::new(2.0, 50.0).unwrap();
    let mut obs = StopAt { n: 7, seen: 0 };
    let out = run_sampled(&p, &l, &mut PerfectSensor, &mut obs, X0, &cfg).unwrap();
    // The sample instant as the simulator computes it: t0 + k / fs.
    let t7 = 0.02 * 7.0;
    assert_eq!(out.stop, Stop::Observer { t: t7 });
    assert_eq!(out.stop.name(), "observer");
    assert_eq!(out.stop.time(), Some(t7));
    assert_eq!(out.t_end, t7);
    assert_eq!(out.samples, 8);
    assert_eq!(obs.seen, 8);
    assert!(out.stop.to_string().contains("observer"));

    // Continuous mode, in pieces: the stop comes in the piece that contains it.
    let obs = StopAt { n: 4, seen: 0 };
    let mut sim =
        ContinuousSimulator::new(&p, &l, obs, X0, &ContinuousConfig::new(1.0, 0.1).unwrap())
            .unwrap();
    assert_eq!(sim.advance_to(0.3).unwrap(), Status::Reached);
    let Status::Ended(out) = sim.advance_to(0.9).unwrap() else {
        panic!("the observer stops the run at t = 0.4")
    };
    assert_eq!(out.stop, Stop::Observer { t: 0.1 * 4.0 });
    assert_eq!((out.samples, sim.samples()), (5, 5));
    // The simulator stays where the stop was seen.
    assert_eq!(sim.time(), 0.1 * 4.0);
}

#[test]
fn a_closure_can_break_and_a_pair_observes_with_both() {
    let p = plant(0.3);
    let l = law(1.0);
    let cfg = SampledConfig::new(2.0, 50.0).unwrap();
    let mut seen = 0;
    let mut obs = |s: &Sample<'_, f64, 2, PlantState, _>| {
        seen += 1;
        if s.t >= 1.0 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let out = run_sampled(&p, &l, &mut PerfectSensor, &mut obs, X0, &cfg).unwrap();
    let k = (0..).find(|&k| 0.02 * k as f64 >= 1.0).unwrap();
    assert_eq!(out.stop, Stop::Observer { t: 0.02 * k as f64 });
    assert_eq!((out.samples, seen), (k + 1, k + 1));

    // A pair: the recorder sees every observation, the closure stops the run.
    let mut times = Vec::new();
    let mut pair = (
        Recorder::default(),
        |s: &Sample<'_, f64, 2, PlantState, _>| {
            times.push(s.t);
            if s.t >= 0.5 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
    );
    let out = run_continuous(
        &p,
        &l,
        &mut pair,
        X0,
        &ContinuousConfig::new(2.0, 0.1).unwrap(),
    )
    .unwrap();
    assert_eq!(out.stop, Stop::Observer { t: 0.5 });
    assert_eq!(pair.0.rows.len(), 6);
    drop(pair);
    assert_eq!(times.len(), 6);

    // A closure returning `()` never stops a run.
    let mut n = 0;
    let out = run_sampled(
        &p,
        &l,
        &mut PerfectSensor,
        &mut |_s: &Sample<'_, f64, 2, PlantState, _>| n += 1,
        X0,
        &cfg,
    )
    .unwrap();
    assert_eq!((out.stop, out.samples, n), (Stop::Completed, 101, 101));
}
