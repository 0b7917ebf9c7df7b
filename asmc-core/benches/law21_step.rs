//! One control step of law (21) (N = 2, f64): logistic box of the paper's experiment
//! (`delta1 = [-0.38, -0.47]`, `delta2 = [0.40, 0.11]`), a formation-like regressor
//! `Phi = [[u v/z, -u^2 - 1], [v^2/z, -u v]]` at `pi = x + pi_d`, `z = 0.25`,
//! `pi_d = [-0.016, 0.17]`, `alpha0 = |v| sqrt(1 + u^2 + v^2)`, `beta_lo = 0.5`, 30 Hz.

use asmc_constraints::LogisticBox;
use asmc_core::{barrier_law, BarrierLawParams, FeedbackController, FnModel};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Matrix2, Vector2};
use std::hint::black_box;

const Z: f64 = 0.25;
const PI_D: [f64; 2] = [-0.016, 0.17];

fn phi(x: &Vector2<f64>) -> Matrix2<f64> {
    let (u, v) = (x[0] + PI_D[0], x[1] + PI_D[1]);
    Matrix2::new(u * v / Z, -u * u - 1.0, v * v / Z, -u * v)
}

fn alpha0(x: &Vector2<f64>) -> f64 {
    let (u, v) = (x[0] + PI_D[0], x[1] + PI_D[1]);
    v.abs() * (1.0 + u * u + v * v).sqrt()
}

fn law21_step(c: &mut Criterion) {
    let model = FnModel::new(
        phi as fn(&Vector2<f64>) -> Matrix2<f64>,
        alpha0 as fn(&Vector2<f64>) -> f64,
        0.5,
    )
    .unwrap();
    let bx = LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap();
    let law = barrier_law(model, bx, &BarrierLawParams::paper()).unwrap();
    let dt = 1.0 / 30.0;
    // A state a few samples into a run, so that e != 0 and p != 0.
    let mut x = Vector2::new(0.12, -0.05);
    let mut st = law.initial_state(0.0, &x).unwrap();
    for k in 0..30 {
        let (_, next) = law.step(k as f64 * dt, &x, &st, dt).unwrap();
        st = next;
        x += Vector2::new(-0.002, 0.001);
    }
    let t = 1.0;
    let probe = law
        .step(t, &x, &st, dt)
        .expect("the benchmarked step is valid");
    assert!(probe.0.signals.e.norm() > 0.0 && probe.0.signals.e.norm() < 1.0);
    c.bench_function("law21_step (N = 2, f64)", |b| {
        b.iter(|| {
            let r = law.step(black_box(t), black_box(&x), black_box(&st), dt);
            black_box(r.map(|(ev, next)| (ev.u, next)))
        })
    });
}

criterion_group!(benches, law21_step);
criterion_main!(benches);
