//! The control step allocates nothing: a counting global allocator watches law (9)'s
//! `evaluate`/`step` (and a whole sampled run without observers) on the paper's box, every other
//! law's step, and both simulators advanced in pieces (they hold the loop's state by value and
//! never box).

// A counting allocator needs `unsafe impl GlobalAlloc`; the library itself forbids unsafe.
#![allow(unsafe_code)]

mod common;
use asmc_core::sim::{
    run_sampled, ContinuousConfig, ContinuousSimulator, Integrator, SampledConfig,
    SampledSimulator, Status, Stop,
};
use asmc_core::{
    barrier_law, leakage_law, obeid_law, ptpb_law, BarrierLawParams, BarrierPolicy,
    FeedbackController, FnModel, LeakageLawParams, ObeidParams, PerfectSensor, PtpbParams,
};
use nalgebra::{Matrix2, Vector2};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    // Per thread, so that tests running in parallel do not count each other's allocations.
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn allocs() -> usize {
    ALLOCS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn formation_like_phi(x: &Vector2<f64>) -> Matrix2<f64> {
    let (u, v, z) = (x[0] - 0.016, x[1] + 0.17, 0.25);
    Matrix2::new(u * v / z, -u * u - 1.0, v * v / z, -u * v)
}

#[test]
fn law9_control_step_allocates_nothing() {
    let model = FnModel::new(
        formation_like_phi,
        |x: &Vector2<f64>| (x[1] + 0.17).abs(),
        0.5,
    )
    .unwrap();
    let bx = common::paper_box();
    let law = leakage_law(model, bx, &LeakageLawParams::paper().with_mu(0.75)).unwrap();
    let mut st = law.initial_state(0.0, &Vector2::new(0.18, 0.04)).unwrap();
    let before = allocs();
    let mut acc = 0.0;
    for k in 0..10_000 {
        let t = k as f64 / 30.0;
        let x = Vector2::new(0.18 * (-t / 10.0).exp(), 0.04 * (0.1 * t).cos());
        let (ev, next) = law.step(t, &x, &st, 1.0 / 30.0).unwrap();
        acc += ev.u[0];
        st = next;
    }
    let after = allocs();
    assert!(acc.is_finite());
    assert_eq!(
        after - before,
        0,
        "the control step allocated {} times",
        after - before
    );
}

#[test]
fn a_sampled_run_without_observers_allocates_nothing() {
    let law = leakage_law(
        common::identity_model(),
        common::square_box(1.0),
        &LeakageLawParams::paper(),
    )
    .unwrap();
    let plant = common::test_plant();
    let cfg = SampledConfig::new(10.0, 30.0).unwrap();
    let before = allocs();
    let out = run_sampled(
        &plant,
        &law,
        &mut PerfectSensor,
        &mut (),
        (Vector2::new(0.5, -0.5), Vector2::zeros()),
        &cfg,
    )
    .unwrap();
    let after = allocs();
    assert_eq!(out.samples, 301);
    assert_eq!(after - before, 0);
}

/// Runs `steps` samples of `law` along a smooth path inside the paper's box (and the funnels) and returns the
/// allocations counted on this thread. Every step must succeed: a law that errored on every
/// step would measure only its error path.
fn allocations_of<C: FeedbackController<f64, 2>>(law: &C, steps: usize) -> usize {
    let mut st = law.initial_state(0.0, &Vector2::new(0.18, 0.04)).unwrap();
    let before = allocs();
    let mut acc = 0.0;
    let mut failed = None;
    for k in 0..steps {
        let t = k as f64 / 30.0;
        // Decaying in both channels, so that it stays inside the funnels of [1] and [31],
        // which shrink to a tenth and a half of the box.
        let x = Vector2::new(0.18, 0.04 * (0.1 * t).cos()) * (-t / 10.0).exp();
        match law.step(t, &x, &st, 1.0 / 30.0) {
            Ok((ev, next)) => {
                acc += ev.u[0];
                st = next;
            }
            Err(e) => {
                failed = Some(e);
                break;
            }
        }
    }
    let n = allocs() - before;
    assert!(failed.is_none(), "a step failed: {failed:?}");
    assert!(acc.is_finite());
    n
}

/// A controller error is a value too: building one allocates nothing.
#[test]
fn an_error_path_allocates_nothing() {
    let law = barrier_law(
        common::identity_model(),
        common::square_box(1.0),
        &BarrierLawParams::paper(),
    )
    .unwrap();
    let st = law.initial_state(0.0, &Vector2::new(0.0, 0.0)).unwrap();
    let before = allocs();
    // Far from the generator's sigma(0) = 0: ||e|| beyond eps_t = 1 is the barrier error.
    let r = law.step(0.0, &Vector2::new(0.99, -0.99), &st, 1.0 / 30.0);
    let n = allocs() - before;
    assert!(
        matches!(r, Err(asmc_core::ControlError::BarrierExceeded { .. })),
        "{r:?}"
    );
    assert_eq!(n, 0);
    // A refused step length and a refused state are error paths too.
    let before = allocs();
    let r = law.step(0.0, &Vector2::new(0.1, -0.1), &st, -1.0 / 30.0);
    let mut bad = st;
    bad.surface[0] = f64::NAN;
    let r2 = law.step(0.0, &Vector2::new(0.1, -0.1), &bad, 1.0 / 30.0);
    let n = allocs() - before;
    assert!(
        matches!(r, Err(asmc_core::ControlError::StepRefused { .. })),
        "{r:?}"
    );
    assert!(
        matches!(r2, Err(asmc_core::ControlError::NonFinite { .. })),
        "{r2:?}"
    );
    assert_eq!(n, 0);
}

#[test]
fn the_other_laws_allocate_nothing_either() {
    let model = FnModel::new(
        formation_like_phi,
        |x: &Vector2<f64>| (x[1] + 0.17).abs(),
        0.5,
    )
    .unwrap();
    let bx = common::paper_box();
    let p21 = BarrierLawParams::paper()
        .with_mu(0.75)
        .with_policy(BarrierPolicy::RestartReference);
    assert_eq!(
        allocations_of(&barrier_law(model, bx, &p21).unwrap(), 5_000),
        0,
        "law (21)"
    );
    let ptpb = ptpb_law(model, asmc_constraints::IdentityMap, &PtpbParams::paper()).unwrap();
    assert_eq!(allocations_of(&ptpb, 5_000), 0, "PTPB [13]");
    let bf = obeid_law(model, asmc_constraints::IdentityMap, &ObeidParams::paper()).unwrap();
    assert_eq!(allocations_of(&bf, 5_000), 0, "[12]");
    let (d1, d2) = (Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11));
    let pp = asmc_core::laws::PpcParams::paper();
    let rho = asmc_constraints::PerformanceFunction::ppc_paper();
    let funnel = asmc_constraints::FunnelMap::over_box(d1, d2, &rho).unwrap();
    let ppc = asmc_core::laws::ppc_law(model, funnel, &pp).unwrap();
    assert_eq!(allocations_of(&ppc, 5_000), 0, "PPC [1]");
    let pi = asmc_core::laws::AdaptivePiParams::paper();
    let eta = asmc_constraints::PerformanceFunction::adaptive_pi_paper();
    let funnel = asmc_constraints::FunnelMap::over_box(d1, d2, &eta).unwrap();
    let api = asmc_core::laws::adaptive_pi_law(model, funnel, &pi).unwrap();
    assert_eq!(allocations_of(&api, 5_000), 0, "adaptive PI [31]");
}

#[test]
fn simulators_advanced_in_pieces_allocate_nothing() {
    let law = leakage_law(
        common::identity_model(),
        common::square_box(1.0),
        &LeakageLawParams::paper(),
    )
    .unwrap();
    let plant = common::test_plant();
    let x0 = (Vector2::new(0.5, -0.5), Vector2::zeros());
    let mut cfg = SampledConfig::new(10.0, 30.0).unwrap();
    cfg.integrator = Integrator::Dopri5 {
        rtol: 1e-6,
        atol: 1e-9,
        max_step: 1.0 / 30.0,
    };
    let before = allocs();
    let mut sim = SampledSimulator::new(&plant, &law, PerfectSensor, (), x0, &cfg).unwrap();
    for t in [1.0, 2.5, 2.5, 7.0] {
        assert_eq!(sim.advance_to(t).unwrap(), Status::Reached);
    }
    let out = sim.finish();
    let mut sim = ContinuousSimulator::new(
        &plant,
        &law,
        (),
        x0,
        &ContinuousConfig::new(5.0, 0.01).unwrap(),
    )
    .unwrap();
    sim.advance_to(2.0).unwrap();
    let out_c = sim.finish();
    let after = allocs();
    assert_eq!((out.stop, out.samples), (Stop::Completed, 301));
    assert_eq!((out_c.stop, out_c.samples), (Stop::Completed, 501));
    assert_eq!(after - before, 0);
}

/// The parts of issue 15: a per-channel log-barrier funnel, the per-channel leakage gain and
/// saturation, a known drift, the clamp policy (clamping on some steps), an external drift
/// and a cascade step allocate nothing.
#[test]
fn the_per_channel_parts_and_the_cascade_allocate_nothing() {
    use asmc_core::{
        Cascade, ConstraintPolicy, Controller, ControllerParams, DifferenceFilter, ExternalDrift,
        PerChannelLeakageGain, PerChannelSaturation, PiSurface, WithKnownDrift,
    };
    let model = WithKnownDrift::new(
        FnModel::new(
            formation_like_phi,
            |x: &Vector2<f64>| (x[1] + 0.17).abs(),
            0.5,
        )
        .unwrap(),
        |x: &Vector2<f64>, t: f64| Vector2::new(0.1 * x[1], -0.2 * (t).sin()),
    );
    let funnel = asmc_constraints::ChannelFunnel::log_barrier(
        Vector2::new(0.4, 0.2),
        Vector2::new(0.05, 0.02),
        Vector2::new(0.5, 1.0),
    )
    .unwrap();
    let law = Controller::builder(model, funnel)
        .surface(PiSurface::new(Vector2::repeat(0.2), 1.0).unwrap())
        .gain(
            PerChannelLeakageGain::new(
                Vector2::repeat(1.0),
                Vector2::repeat(0.1),
                Vector2::repeat(0.01),
            )
            .unwrap(),
        )
        .switching(PerChannelSaturation::new(Vector2::new(0.1, 0.2)).unwrap())
        .params(
            ControllerParams::new()
                .with_gamma(Matrix2::identity())
                .with_constraint_policy(ConstraintPolicy::Clamp { margin: 1e-9 }),
        )
        .build()
        .unwrap();
    assert_eq!(allocations_of(&law, 5_000), 0, "PLASMC-like composition");
    // allocations_of's path leaves this funnel's narrowing walls, so the clamp path was measured:
    // count the clamped evaluations along the same path (clamping depends on x and t only).
    let s0 = law.initial_state(0.0, &Vector2::new(0.18, 0.04)).unwrap();
    let clamped = (0..5_000)
        .filter(|&k| {
            let t = k as f64 / 30.0;
            let x = Vector2::new(0.18, 0.04 * (0.1 * t).cos()) * (-t / 10.0).exp();
            law.evaluate(t, &x, &s0).unwrap().signals.clamped
        })
        .count();
    assert!(
        clamped > 100 && clamped < 5_000,
        "{clamped} clamped evaluations"
    );
    let mut st = law.initial_state(0.0, &Vector2::new(0.1, 0.01)).unwrap();
    let cascade = Cascade::new(
        law,
        law,
        |_t: f64, u: &Vector2<f64>, _y: &Vector2<f64>| *u * 0.0,
        DifferenceFilter::<f64, 4>::smooth4(),
    );
    let mut cs = cascade
        .initial_state(0.0, &Vector2::new(0.1, 0.01), &Vector2::new(0.05, 0.0))
        .unwrap();
    let before = allocs();
    let mut acc = 0.0;
    for k in 0..1_000 {
        let t = k as f64 / 30.0;
        let (ev, next) = law
            .step_with_drift(
                t,
                &Vector2::new(0.1, 0.01),
                &st,
                &Vector2::new(0.01, 0.0),
                1.0 / 30.0,
            )
            .unwrap();
        acc += ev.u[0];
        st = next;
        let step = cascade
            .step(
                t,
                &Vector2::new(0.1, 0.01),
                &Vector2::new(0.05, 0.0),
                &Vector2::zeros(),
                &cs,
                1.0 / 30.0,
            )
            .unwrap();
        acc += step.inner.u[1];
        cs = step.next;
    }
    assert_eq!(allocs() - before, 0);
    assert!(acc.is_finite());
}
