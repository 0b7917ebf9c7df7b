//! How law (9) scales: one control step and one sampled run (10 s at 100 Hz, RK4 with 4 steps
//! per hold) against the dimension `N` (2, 3, 6, 12), and a run against its horizon (N = 2).
//!
//! The model is identity-like with a full, well-conditioned regressor
//! `Phi = I + 0.1/N C` (`C_ij = cos(i + 2 j)` off the diagonal: full and diagonally dominant; the
//! controller does not know it is constant, so its general `Phi(x)` solve, `O(N^3)`, is exercised); the plant is
//! `xdot = a(t) + beta(t) Phi(x) u` with a bounded drift and `beta` in `[1, 1.5]`, over the box
//! `(-1, 1)^N` from `x_i = +-0.3`.

use asmc_constraints::LogisticBox;
use asmc_core::sim::{run_sampled, SampledConfig, Stop};
use asmc_core::{
    leakage_law, FeedbackController, FnModel, LeakageLawParams, OutputLost, PerfectSensor, Plant,
};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::{SMatrix, SVector};
use std::hint::black_box;

/// `I + 0.1/N C`, `C_ij = cos(i + 2 j)` for `i != j`.
fn phi<const N: usize>(_x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
    let scale = 0.1 / N as f64;
    SMatrix::from_fn(|i, j| {
        if i == j {
            1.0
        } else {
            scale * (i as f64 + 2.0 * j as f64).cos()
        }
    })
}

/// Drift amplitude per channel.
const AMP: f64 = 0.05;

/// Controller rate (Hz).
const FS: f64 = 100.0;

/// `xdot = a(t) + beta(t) Phi(x) u`, the command latched in the state.
#[derive(Debug, Clone, Copy)]
struct ScalePlant;

impl<const N: usize> Plant<f64, N> for ScalePlant {
    type State = (SVector<f64, N>, SVector<f64, N>);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        let a = SVector::<f64, N>::from_fn(|i, _| AMP * (0.7 * t + i as f64).sin());
        let beta = 1.25 + 0.25 * (0.9 * t).sin();
        (a + phi(&s.0) * s.1 * beta, SVector::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &SVector<f64, N>) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<SVector<f64, N>, OutputLost> {
        Ok(s.0)
    }
}

/// Law (9) over the box `(-1, 1)^N` with `Gamma = I`, `eta = rho = 1`.
fn law<const N: usize>() -> impl FeedbackController<f64, N> {
    let bound = AMP * (N as f64).sqrt();
    let model = FnModel::new(phi::<N>, move |_x: &SVector<f64, N>| bound, 1.0).unwrap();
    let bx = LogisticBox::new(SVector::repeat(-1.0), SVector::repeat(1.0)).unwrap();
    let mut p = LeakageLawParams::<f64, N>::paper();
    p.gamma = SMatrix::identity();
    p.eta = 1.0;
    p.rho = 1.0;
    leakage_law(model, bx, &p).unwrap()
}

/// `x0_i = +-0.3`, alternating.
fn x0<const N: usize>() -> SVector<f64, N> {
    SVector::from_fn(|i, _| if i % 2 == 0 { 0.3 } else { -0.3 })
}

fn step<const N: usize>(c: &mut Criterion) {
    let law = law::<N>();
    let st = law.initial_state(0.0, &x0::<N>()).unwrap();
    let x = x0::<N>() * 0.25;
    c.benchmark_group("law9_step")
        .bench_function(BenchmarkId::from_parameter(N), |b| {
            b.iter(|| {
                law.step(black_box(1.0), black_box(&x), black_box(&st), 1.0 / FS)
                    .unwrap()
            })
        });
}

fn run_once<const N: usize>(law: &impl FeedbackController<f64, N>, t_end: f64) -> usize {
    let cfg = SampledConfig::<f64, N>::new(t_end, FS).unwrap();
    let out = run_sampled(
        &ScalePlant,
        law,
        &mut PerfectSensor,
        &mut (),
        (x0::<N>(), SVector::zeros()),
        &cfg,
    )
    .unwrap();
    assert!(matches!(out.stop, Stop::Completed), "{:?}", out.stop);
    out.samples
}

fn run<const N: usize>(c: &mut Criterion) {
    let law = law::<N>();
    c.benchmark_group("law9_run_10s")
        .bench_function(BenchmarkId::from_parameter(N), |b| {
            b.iter(|| run_once::<N>(black_box(&law), 10.0))
        });
}

fn horizon(c: &mut Criterion) {
    let law = law::<2>();
    let mut g = c.benchmark_group("law9_run_n2_horizon_s");
    for t_end in [10.0, 30.0, 120.0] {
        g.bench_with_input(BenchmarkId::from_parameter(t_end), &t_end, |b, &t| {
            b.iter(|| run_once::<2>(black_box(&law), t))
        });
    }
    g.finish();
}

fn steps(c: &mut Criterion) {
    step::<2>(c);
    step::<3>(c);
    step::<6>(c);
    step::<12>(c);
}

fn runs(c: &mut Criterion) {
    run::<2>(c);
    run::<3>(c);
    run::<6>(c);
    run::<12>(c);
}

criterion_group!(benches, steps, runs, horizon);
criterion_main!(benches);
