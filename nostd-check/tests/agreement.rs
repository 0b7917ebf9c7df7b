//! The f32 step under `libm` agrees with the std build, in closed loop (`nostd_check::trace`).
//!
//! One test binary cannot hold both builds (features unify), so the std build's f32 commands
//! are stored (`tests/golden/std_f32.txt`, bit patterns, written by the ignored test
//! `write_std_golden` with `--features std`) and this test compares the current build's f32
//! commands with them: `cargo test -p nostd-check` is the libm build (nothing in this crate's
//! dependencies turns std on), `cargo test -p nostd-check --features std` the std one.
//! Both must agree within [`TOLERANCE`]; the f32 commands are also compared with the f64 ones of
//! the same build, the scale of f32 rounding itself.

use nostd_check::{law21, law9, trace};

/// Samples of the path: 10 s at 30 Hz (law (21)'s prescribed time `Tc`).
const SAMPLES: usize = 300;

/// Largest admitted difference between the libm and std f32 commands, relative to the largest
/// command magnitude of the run.
const TOLERANCE: f32 = 1e-5;

fn traces() -> [[[f32; 2]; SAMPLES]; 2] {
    let mut u9 = [[0.0f32; 2]; SAMPLES];
    let mut u21 = [[0.0f32; 2]; SAMPLES];
    trace(&law9::<f32>().unwrap(), &mut u9).unwrap();
    trace(&law21::<f32>().unwrap(), &mut u21).unwrap();
    [u9, u21]
}

fn traces_f64() -> [[[f64; 2]; SAMPLES]; 2] {
    let mut u9 = [[0.0f64; 2]; SAMPLES];
    let mut u21 = [[0.0f64; 2]; SAMPLES];
    trace(&law9::<f64>().unwrap(), &mut u9).unwrap();
    trace(&law21::<f64>().unwrap(), &mut u21).unwrap();
    [u9, u21]
}

fn golden() -> [Vec<[f32; 2]>; 2] {
    let text = include_str!("golden/std_f32.txt");
    let mut laws = [Vec::new(), Vec::new()];
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let f: Vec<&str> = line.split_whitespace().collect();
        let law = usize::from(f[0] == "law21");
        let bits = |s: &str| f32::from_bits(u32::from_str_radix(s, 16).unwrap());
        laws[law].push([bits(f[2]), bits(f[3])]);
    }
    laws
}

/// Largest `|a - b|` over the run, divided by the largest `|b|`.
fn relative_deviation<'a>(a: impl Iterator<Item = &'a [f32; 2]>, b: &[[f32; 2]]) -> f32 {
    let scale = b.iter().flatten().fold(0.0f32, |m, v| m.max(v.abs()));
    let dev = a
        .zip(b)
        .flat_map(|(x, y)| [(x[0] - y[0]).abs(), (x[1] - y[1]).abs()])
        .fold(0.0f32, f32::max);
    dev / scale
}

#[test]
fn f32_step_agrees_with_the_std_build() {
    let now = traces();
    let stored = golden();
    for (name, (a, b)) in ["law9", "law21"].iter().zip(now.iter().zip(&stored)) {
        assert_eq!(b.len(), SAMPLES, "{name}: stored samples");
        assert!(a.iter().flatten().all(|v| v.is_finite()), "{name}");
        let dev = relative_deviation(a.iter(), b);
        println!(
            "{name}: this build's f32 commands vs the std build's: relative deviation {dev:e}"
        );
        assert!(dev <= TOLERANCE, "{name}: {dev:e} > {TOLERANCE:e}");
    }
}

#[test]
fn f32_step_tracks_f64() {
    let u32s = traces();
    let u64s = traces_f64();
    for (name, (a, b)) in ["law9", "law21"].iter().zip(u32s.iter().zip(&u64s)) {
        let b: Vec<[f32; 2]> = b.iter().map(|v| [v[0] as f32, v[1] as f32]).collect();
        let dev = relative_deviation(a.iter(), &b);
        println!("{name}: f32 vs f64 commands: relative deviation {dev:e}");
        assert!(dev <= 1e-3, "{name}: {dev:e}");
    }
}

/// Writes the std build's f32 commands: run with
/// `cargo test -p nostd-check --features std --test agreement -- --ignored write_std_golden`.
/// (It exists only with the `std` feature: the golden file is the std build's.)
#[cfg(feature = "std")]
#[test]
#[ignore = "writes tests/golden/std_f32.txt"]
fn write_std_golden() {
    let mut out = String::from(
        "# f32 commands of nostd_check::trace (300 samples) in the std build: law k u0 u1 (bits)\n",
    );
    for (name, u) in ["law9", "law21"].iter().zip(traces()) {
        for (k, v) in u.iter().enumerate() {
            out += &format!("{name} {k} {:08x} {:08x}\n", v[0].to_bits(), v[1].to_bits());
        }
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/std_f32.txt");
    std::fs::write(path, out).unwrap();
}
