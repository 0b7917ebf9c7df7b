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
    let mape = mape_pct(&w, s.iter().copied(), 10.0).unwrap().unwrap();
    assert!((mape - 100.0 * (0.4 + 0.45 + 0.5) / 3.0).abs() < 1e-12);
    let empty = Window::new(2.0, 3.0).unwrap();
    assert_eq!(rmse(&empty, s.iter().copied()), None);
    assert_eq!(mape_pct(&empty, s.iter().copied(), 1.0), Ok(None));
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
    let t = time_in_band(&w, samples(), 2.0).unwrap().unwrap();
    assert!((t - 0.5).abs() < 1e-12, "{t}");
    // Always inside: the whole window.
    assert!((time_in_band(&w, samples(), 100.0).unwrap().unwrap() - 1.0).abs() < 1e-12);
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

#[test]
fn mape_is_relative_to_a_valid_fixed_scale() {
    let w = Window::new(0.0, 1.0).unwrap();
    let s = samples();
    for bad in [0.0, -10.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            mape_pct(&w, s.iter().copied(), bad).unwrap_err().name(),
            "scale"
        );
    }
    // One scale for every sample: ||e|| = 5 k/10, mean 2.5, so 25 % of 10.
    let m = mape_pct(&w, s.iter().copied(), 10.0).unwrap().unwrap();
    assert!((m - 25.0).abs() < 1e-12, "{m}");
    // A NaN error is not skipped.
    let mut with_nan = s.clone();
    with_nan[3].1[0] = f64::NAN;
    assert!(mape_pct(&w, with_nan.iter().copied(), 10.0)
        .unwrap()
        .unwrap()
        .is_nan());
}

#[test]
fn time_in_band_checks_its_input_and_holds_the_sample_before_the_window() {
    let w = Window::new(0.25, 1.0).unwrap();
    assert_eq!(
        time_in_band(&w, samples(), -1.0).unwrap_err().name(),
        "band"
    );
    assert_eq!(
        time_in_band(&w, samples(), f64::NAN).unwrap_err().name(),
        "band"
    );
    // ||e|| <= 2 for k <= 4: sample 2 (t = 0.2, before the window) is held over [0.25, 0.3),
    // samples 3 and 4 over [0.3, 0.5): 0.25 s in all.
    let t = time_in_band(&w, samples(), 2.0).unwrap().unwrap();
    assert!((t - 0.25).abs() < 1e-12, "{t}");
    // Only a sample before the window: it is held over the whole window.
    let early = [(0.0, Vector2::new(0.1, 0.0))];
    assert_eq!(time_in_band(&w, early, 1.0), Ok(Some(0.75)));
    assert_eq!(time_in_band(&w, early, 0.01), Ok(Some(0.0)));
    // No sample in or before the window.
    let late = [(2.0, Vector2::new(0.1, 0.0))];
    assert_eq!(time_in_band(&w, late, 1.0), Ok(None));
    // Unsorted or non-finite times are refused, not summed into a negative time.
    let mut unsorted = samples();
    unsorted.swap(5, 6);
    assert_eq!(time_in_band(&w, unsorted, 2.0).unwrap_err().name(), "t");
    let mut nan_t = samples();
    nan_t[4].0 = f64::NAN;
    assert_eq!(time_in_band(&w, nan_t, 2.0).unwrap_err().name(), "t");
    // A NaN error held in the window makes the time unknown.
    let mut nan_e = samples();
    nan_e[6].1[1] = f64::NAN;
    assert!(time_in_band(&w, nan_e, 2.0).unwrap().unwrap().is_nan());
}

#[test]
fn a_nan_sample_is_the_constraint_margin_wherever_it_is() {
    let lo = Vector2::new(-1.0, -1.0);
    let hi = Vector2::new(1.0, 1.0);
    let w = Window::new(0.0, 2.0).unwrap();
    let nan = Vector2::new(0.0, f64::NAN);
    // First or later, the NaN is reported with its time and channel.
    for at in [0, 2] {
        let mut s = vec![
            (0.0, Vector2::new(0.0, 0.5), lo, hi),
            (1.0, Vector2::new(0.9, 0.0), lo, hi),
            (2.0, Vector2::new(0.2, 0.0), lo, hi),
        ];
        s[at].1 = nan;
        let m = constraint_margin(&w, s).unwrap();
        assert_eq!((m.t, m.channel), (at as f64, 1));
        assert!(m.distance.is_nan(), "{m:?}");
    }
    // A NaN bound as well.
    let s = [(0.5, Vector2::new(0.0, 0.0), lo, Vector2::new(1.0, f64::NAN))];
    assert!(constraint_margin(&w, s).unwrap().distance.is_nan());
}
