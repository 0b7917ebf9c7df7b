//! The library's metrics against hand-computed values, in f64 and f32, N = 2 and 3.
use asmc_core::metrics::{constraint_margin, effort, mape_pct, rmse, time_in_band, Window};
use nalgebra::{Vector2, Vector3};

fn samples() -> Vec<(f64, Vector2<f64>)> {
    // 10 Hz over [0, 1]: error (3, 4) k/10 at sample k.
    (0..=10)
        .map(|k| (k as f64 / 10.0, Vector2::new(3.0, 4.0) * (k as f64 / 10.0)))
        .collect()
}

#[test]
fn rmse_and_mape_over_a_window() {
    let w = Window::new(0.8, 1.0).unwrap().with_tolerance(1e-9).unwrap();
    let s = samples();
    // ||e|| = 5 k/10 for k = 8, 9, 10.
    let expect = ((16.0f64 + 20.25 + 25.0) / 3.0).sqrt();
    assert!((rmse(&w, s.iter().copied()).unwrap() - expect).abs() < 1e-12);
    let mape = mape_pct(&w, s.iter().copied(), 10.0).unwrap();
    assert!((mape - 100.0 * (0.4 + 0.45 + 0.5) / 3.0).abs() < 1e-12);
    let empty = Window::new(2.0, 3.0).unwrap();
    assert_eq!(rmse(&empty, s.iter().copied()), None);
    assert_eq!(mape_pct(&empty, s.iter().copied(), 1.0), None);
}

#[test]
fn effort_counts_only_the_commands_held() {
    let w = Window::new(0.0, 1.0).unwrap().with_tolerance(1e-9).unwrap();
    let u: Vec<(f64, Vector2<f64>)> = (0..=10)
        .map(|k| (k as f64 / 10.0, Vector2::new(1.0, -2.0)))
        .collect();
    // 11 samples in [0, 1], 10 held: the command at t = 1 is never applied.
    let e = effort(&w, u.iter().copied()).unwrap();
    assert_eq!(e, Vector2::new(10.0f64.sqrt(), 40.0f64.sqrt()));
    assert_eq!(
        effort(&Window::new(1.0, 1.0).unwrap(), u.iter().copied()),
        None
    );
}

#[test]
fn time_in_band_reads_samples_as_held() {
    let w = Window::new(0.0, 1.0).unwrap();
    // ||e|| = 5 k/10 <= 2 for k <= 4: samples 0..=4 hold for 0.1 s each.
    let t = time_in_band(&w, samples(), 2.0).unwrap();
    assert!((t - 0.5).abs() < 1e-12, "{t}");
    // Always inside: the whole window.
    assert!((time_in_band(&w, samples(), 100.0).unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn constraint_margin_finds_the_closest_wall() {
    let lo = Vector3::new(-1.0f32, -1.0, -1.0);
    let hi = Vector3::new(1.0f32, 1.0, 1.0);
    let s = [
        (0.0f32, Vector3::new(0.0, 0.5, 0.0), lo, hi),
        (1.0, Vector3::new(0.0, 0.0, -0.9), lo, hi),
        (2.0, Vector3::new(0.7, 0.0, 0.0), lo, hi),
    ];
    let m = constraint_margin(&Window::new(0.0f32, 2.0).unwrap(), s).unwrap();
    assert_eq!((m.t, m.channel), (1.0, 2));
    assert!((m.distance - 0.1).abs() < 1e-6);
}

#[test]
fn window_is_validated() {
    assert_eq!(Window::new(f64::NAN, 1.0).unwrap_err().name(), "start");
    assert_eq!(Window::new(1.0, 0.0).unwrap_err().name(), "end");
    assert_eq!(
        Window::new(0.0, 1.0)
            .unwrap()
            .with_tolerance(-1.0)
            .unwrap_err()
            .name(),
        "tolerance"
    );
}
