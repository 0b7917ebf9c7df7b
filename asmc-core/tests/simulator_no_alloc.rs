//! A sampled simulator advanced in pieces, without observers, allocates nothing: it holds the
//! loop's state by value and never boxes (a counting global allocator watches it).

// A counting allocator needs `unsafe impl GlobalAlloc`; the library itself forbids unsafe.
#![allow(unsafe_code)]

mod common;
use asmc_core::sim::{
    ContinuousConfig, ContinuousSimulator, Integrator, SampledConfig, SampledSimulator, Status,
    Stop,
};
use asmc_core::{leakage_law, LeakageLawParams, PerfectSensor};
use nalgebra::Vector2;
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
    let mut cfg = SampledConfig::new(10.0, 30.0);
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
    let mut sim =
        ContinuousSimulator::new(&plant, &law, (), x0, &ContinuousConfig::new(5.0, 0.01)).unwrap();
    sim.advance_to(2.0).unwrap();
    let out_c = sim.finish();
    let after = allocs();
    assert_eq!((out.stop, out.samples), (Stop::Completed, 301));
    assert_eq!((out_c.stop, out_c.samples), (Stop::Completed, 501));
    assert_eq!(after - before, 0);
}
