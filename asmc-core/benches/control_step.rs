//! One control step of law (9), N = 2, on the paper's box with a formation-like regressor: f64
//! with `mu = 1` and `mu = 0.75`, and f32 (std's float functions; the no_std build's libm step
//! is measured by `nostd-check/benches/step.rs`). Each f64 step also `_chained`: the next step's
//! measurement depends on this step's command (`x + 0 * u`, the same value, which the compiler
//! cannot fold for floats), so that consecutive steps cannot overlap and the figure is the
//! step's latency, as a controller that takes one step per sample sees it; the plain figures
//! let consecutive independent steps overlap in the core (throughput).

use asmc_constraints::LogisticBox;
use asmc_core::{leakage_law, FeedbackController, FnModel, LeakageLawParams};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Matrix2, Vector2};
use std::hint::black_box;

fn phi(x: &Vector2<f64>) -> Matrix2<f64> {
    let (u, v, z) = (x[0] - 0.016, x[1] + 0.17, 0.25);
    Matrix2::new(u * v / z, -u * u - 1.0, v * v / z, -u * v)
}

fn alpha0(x: &Vector2<f64>) -> f64 {
    let (u, v) = (x[0] - 0.016, x[1] + 0.17);
    v.abs() * (1.0 + u * u + v * v).sqrt()
}

fn phi_f32(x: &Vector2<f32>) -> Matrix2<f32> {
    let (u, v, z) = (x[0] - 0.016, x[1] + 0.17, 0.25);
    Matrix2::new(u * v / z, -u * u - 1.0, v * v / z, -u * v)
}

fn alpha0_f32(x: &Vector2<f32>) -> f32 {
    let (u, v) = (x[0] - 0.016, x[1] + 0.17);
    v.abs() * (1.0 + u * u + v * v).sqrt()
}

fn bench(c: &mut Criterion) {
    let model = FnModel::new(phi, alpha0, 0.5).unwrap();
    let bx = LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap();
    for (name, mu) in [("law9_step_mu1", 1.0), ("law9_step_mu075", 0.75)] {
        let law = leakage_law(model, bx, &LeakageLawParams::paper().with_mu(mu)).unwrap();
        let st = law.initial_state(0.0, &Vector2::new(0.18, 0.04)).unwrap();
        let x = Vector2::new(0.05, -0.02);
        c.bench_function(name, |b| {
            b.iter(|| {
                law.step(black_box(1.0), black_box(&x), black_box(&st), 1.0 / 30.0)
                    .unwrap()
            })
        });
        c.bench_function(&format!("{name}_chained"), |b| {
            let mut u0 = 0.0;
            b.iter(|| {
                let xk = Vector2::new(x[0] + u0 * 0.0, x[1]);
                let (ev, _) = law
                    .step(1.0, black_box(&xk), black_box(&st), 1.0 / 30.0)
                    .unwrap();
                u0 = ev.u[0];
                u0
            })
        });
    }
    let model = FnModel::new(phi_f32, alpha0_f32, 0.5f32).unwrap();
    let bx = LogisticBox::new(Vector2::new(-0.38f32, -0.47), Vector2::new(0.40, 0.11)).unwrap();
    let law = leakage_law(model, bx, &LeakageLawParams::paper()).unwrap();
    let st = law.initial_state(0.0, &Vector2::new(0.18, 0.04)).unwrap();
    let x = Vector2::new(0.05f32, -0.02);
    c.bench_function("law9_step_mu1_f32", |b| {
        b.iter(|| {
            law.step(black_box(1.0), black_box(&x), black_box(&st), 1.0 / 30.0)
                .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
