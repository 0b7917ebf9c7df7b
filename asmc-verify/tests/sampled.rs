//! Sampled-data (ZOH) properties of law (9).
mod common;

use asmc_verify::case::*;
use asmc_verify::sampled::{fit_power, sampled_band};

/// The first 8 draws of the deterministic runner from the standard space and the informative
/// gains, stored as data (`tests/data/law9_standard_8.json`).
fn cases8() -> Vec<Case<2, asmc_core::LeakageLawParams<f64, 2>>> {
    common::stored("law9_standard_8")
}

/// At moderate gains the box stays invariant at every rate tried, and the sampled band
/// `sup_{t >= 10 s} ||sigma(t_k)||` converges to the continuous-time band with an excess
/// `|band(fs) - band(12.8 kHz)| ~ C / fs^p` with `p` between 0.9 and 1.6 on 100-1600 Hz
/// (first-order hold and forward-Euler controller states are both O(1/fs)), on each of 8
/// stored cases (the test prints the measured slopes: 1.03-1.21, r2 >= 0.998).
#[test]
fn band_excess_scales_with_sampling_period() {
    for (i, mut c) in cases8().into_iter().enumerate() {
        c.gains.eps = 0.01;
        let law = law9(&c).unwrap();
        let plant = c.plant.plant();
        let reference = sampled_band(
            &plant,
            &law,
            &c.bx,
            plant.state(c.x0()),
            12800.0,
            20.0,
            10.0,
        )
        .unwrap();
        let rates = [100.0, 200.0, 400.0, 800.0, 1600.0];
        let mut periods = vec![];
        let mut excess = vec![];
        for fs in rates {
            let b = sampled_band(&plant, &law, &c.bx, plant.state(c.x0()), fs, 20.0, 10.0).unwrap();
            assert!(
                b.completed && b.min_box_margin > 0.0,
                "fs = {fs}: {}",
                b.stop
            );
            periods.push(1.0 / fs);
            excess.push((b.band - reference.band).abs());
        }
        let fit = fit_power(&periods, &excess).unwrap();
        println!(
            "case {i}: band(12.8 kHz) = {:.4e}, excess {:?} at {rates:?} Hz, fit {fit:?}",
            reference.band, excess
        );
        // Measured (printed above): slopes 1.03-1.21 (a first-order term plus a higher-order
        // one at the low rates): first order, not second.
        assert!(
            fit.slope > 0.95 && fit.slope < 1.35,
            "case {i}: slope {fit:?}"
        );
        assert!(fit.r2 > 0.99, "case {i}: {fit:?}");
    }
}

/// With high gains (Gamma = 30 I, eps = 1e-3) invariance does not survive a slow ZOH loop:
/// at 100 Hz the sampled law (9) leaves the box; at 8 kHz it stays inside and its band is
/// within 2x of the 64 kHz band.
#[test]
fn high_gain_invariance_needs_a_fast_loop() {
    let mut c = cases8().swap_remove(0);
    c.gains.eps = 1e-3;
    c.gains.gamma = nalgebra::Matrix2::identity() * 30.0;
    c.gains.rho = 0.05;
    c.gains.eta = 4.0;
    let law = law9(&c).unwrap();
    let plant = c.plant.plant();
    let slow = sampled_band(&plant, &law, &c.bx, plant.state(c.x0()), 100.0, 20.0, 10.0).unwrap();
    // "the state leaves the box at 100 Hz": stopped by the box monitor, not by another stop.
    assert!(!slow.completed, "100 Hz stayed inside: {slow:?}");
    assert!(
        slow.stop.contains("constraint violated"),
        "100 Hz ended otherwise: {}",
        slow.stop
    );
    let fast = sampled_band(&plant, &law, &c.bx, plant.state(c.x0()), 8000.0, 20.0, 10.0).unwrap();
    let reference = sampled_band(
        &plant,
        &law,
        &c.bx,
        plant.state(c.x0()),
        64000.0,
        20.0,
        10.0,
    )
    .unwrap();
    println!(
        "100 Hz: {}; 8 kHz band {:.3e}, 64 kHz band {:.3e}",
        slow.stop, fast.band, reference.band
    );
    assert!(fast.completed && fast.min_box_margin > 0.0);
    assert!(
        fast.band < 2.0 * reference.band,
        "{fast:?} vs {reference:?}"
    );
}
