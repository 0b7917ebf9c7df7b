//! One control step of law (9) and of law (21), N = 2, f32 and f64, in the crate's own build:
//! `cargo bench -p nostd-check` builds asmc-core and asmc-constraints without std, so the float
//! functions are libm's (criterion itself uses std; nothing it depends on turns std on in them).
//! The state is the one [`nostd_check::trace`] reaches after one second of its closed loop.

use asmc_core::{FeedbackController, Real};
use criterion::{criterion_group, criterion_main, Criterion};
use nostd_check::{law21, law9, period, plant_step, start, FormationModel};
use std::hint::black_box;

/// Runs `law` 30 samples in [`trace`](nostd_check::trace)'s loop, then benchmarks the step there.
fn bench_law<T: Real, L: FeedbackController<T, 2>>(c: &mut Criterion, name: &str, law: &L) {
    let model = FormationModel::<T>::paper();
    let dt = period::<T>();
    let mut x = start::<T>();
    let mut st = law.initial_state(T::zero(), &x).unwrap();
    let mut t = T::zero();
    for _ in 0..30 {
        let (ev, next) = law.step(t, &x, &st, dt).unwrap();
        st = next;
        x = plant_step(&model, &x, &ev.u, dt);
        t += dt;
    }
    c.bench_function(name, |b| {
        b.iter(|| {
            let r = law.step(black_box(t), black_box(&x), black_box(&st), dt);
            black_box(r.map(|(ev, next)| (ev.u, next)))
        })
    });
}

fn bench(c: &mut Criterion) {
    bench_law(c, "libm law9_step f32", &law9::<f32>().unwrap());
    bench_law(c, "libm law9_step f64", &law9::<f64>().unwrap());
    bench_law(c, "libm law21_step f32", &law21::<f32>().unwrap());
    bench_law(c, "libm law21_step f64", &law21::<f64>().unwrap());
}

criterion_group!(benches, bench);
criterion_main!(benches);
