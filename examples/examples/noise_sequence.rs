//! The measurement-noise sequence of a formation run, for implementations outside asmc that
//! must see the same noise (`scripts/scipy-compare/`): `noise_sequence SEED K` prints `K` lines
//! `n_u n_v`, the noise the run's `GaussianSensor` (half a pixel, `NOISE_STD`, seeded with
//! `SEED`) adds at its first `K` measurements, each value as the shortest decimal that parses
//! back to the same `f64`. The run measures once per sample, so `K = t_end fs + 1` covers a run.

use asmc_core::Sensor;
use asmc_plants::formation::NOISE_STD;
use asmc_plants::GaussianSensor;
use nalgebra::Vector2;
use std::io::Write;
use std::process::ExitCode;

/// The camera noise sequence of a seed (see the file's documentation).
#[derive(clap::Parser)]
#[command(version)]
struct Args {
    /// The noise seed.
    seed: u64,
    /// How many samples.
    k: usize,
}

fn main() -> ExitCode {
    let Args { seed, k } = <Args as clap::Parser>::parse();
    let mut sensor = GaussianSensor::<f64, 2>::isotropic(NOISE_STD, seed)
        .expect("the default noise std is valid");
    let out = std::io::stdout();
    let mut out = std::io::BufWriter::new(out.lock());
    for _ in 0..k {
        // Measuring zero gives the noise itself: `0 + n std` is exact.
        let n = sensor.measure(0.0, &Vector2::zeros());
        if writeln!(out, "{:?} {:?}", n[0], n[1]).is_err() {
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}
