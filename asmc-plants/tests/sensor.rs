//! Seeded Gaussian measurement noise.

use asmc_core::Sensor;
use asmc_plants::{GaussianSensor, NOISE_STD};
use nalgebra::{Vector2, Vector3};

fn draw<const N: usize>(
    s: &mut GaussianSensor<f64, N>,
    n: usize,
) -> Vec<nalgebra::SVector<f64, N>> {
    let x = nalgebra::SVector::<f64, N>::zeros();
    (0..n).map(|k| s.measure(k as f64 / 30.0, &x)).collect()
}

#[test]
fn same_seed_same_sequence_bit_for_bit() {
    let a = draw(&mut GaussianSensor::<f64, 2>::paper(1234), 1000);
    let b = draw(&mut GaussianSensor::<f64, 2>::paper(1234), 1000);
    assert!(a
        .iter()
        .zip(&b)
        .all(|(p, q)| p[0].to_bits() == q[0].to_bits() && p[1].to_bits() == q[1].to_bits()));
    let c = draw(&mut GaussianSensor::<f64, 2>::paper(1235), 1000);
    assert!(a.iter().zip(&c).filter(|(p, q)| p == q).count() == 0);
    // A clone continues the same stream.
    let mut s = GaussianSensor::<f64, 2>::paper(9);
    let _ = draw(&mut s, 10);
    let mut t = s.clone();
    assert_eq!(draw(&mut s, 5), draw(&mut t, 5));
}

#[test]
fn f32_and_f64_see_the_same_noise() {
    let mut a = GaussianSensor::<f64, 2>::paper(77);
    let mut b = GaussianSensor::<f32, 2>::paper(77);
    for _ in 0..100 {
        let na = a.measure(0.0, &Vector2::zeros());
        let nb = b.measure(0.0, &Vector2::zeros());
        assert!((na[0] as f32 - nb[0]).abs() <= 1e-9 && (na[1] as f32 - nb[1]).abs() <= 1e-9);
    }
}

#[test]
fn noise_is_additive_zero_mean_with_the_given_std() {
    let n = 40_000;
    let std = Vector3::new(NOISE_STD, 2e-3, 0.0);
    let mut s = GaussianSensor::new(std, 5).unwrap();
    assert_eq!(s.std(), std);
    let x = Vector3::new(0.1, -0.2, 0.3);
    let ys: Vec<_> = (0..n).map(|_| s.measure(0.0, &x) - x).collect();
    for k in 0..2 {
        let mean = ys.iter().map(|y| y[k]).sum::<f64>() / n as f64;
        let var = ys.iter().map(|y| (y[k] - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // 5-sigma bounds on the sample mean and the sample std.
        assert!(
            mean.abs() < 5.0 * std[k] / (n as f64).sqrt(),
            "mean[{k}] = {mean}"
        );
        let rel = (var.sqrt() / std[k] - 1.0).abs();
        assert!(rel < 5.0 / (2.0 * n as f64).sqrt(), "std[{k}] off by {rel}");
    }
    // Zero std: exactly the true value.
    assert!(ys.iter().all(|y| y[2] == 0.0));
    // Coordinates are independent.
    let cov = ys.iter().map(|y| y[0] * y[1]).sum::<f64>() / n as f64 / (std[0] * std[1]);
    assert!(cov.abs() < 5.0 / (n as f64).sqrt(), "{cov}");
}

#[test]
fn half_a_pixel_by_default() {
    assert_eq!(NOISE_STD, 0.5 / 610.5);
    assert_eq!(
        GaussianSensor::<f64, 2>::paper(0).std(),
        Vector2::repeat(0.5 / 610.5)
    );
}

#[test]
fn invalid_std_is_rejected() {
    let e = GaussianSensor::<f64, 2>::new(Vector2::new(1e-3, -1e-3), 0).unwrap_err();
    assert_eq!(e.name, "noise std[1]");
    let e = GaussianSensor::<f64, 2>::isotropic(f64::NAN, 0).unwrap_err();
    assert_eq!(e.name, "noise std[0]");
}
