//! Falsification beyond random sampling: a deterministic, budgeted search that minimises a
//! claim's robustness margin (its worst `rhs - lhs` along the trajectory), in the manner of
//! S-TaLiRo and Breach.
//!
//! The search runs over the unit cube `[0, 1]^d`; [`perturbation_search`] maps a point of the
//! cube onto the initial state and the perturbation of a base case, so that every point the
//! search visits is an admissible case (Assumption 1 holds by construction). The optimiser is
//! Nelder-Mead with projection onto the cube and random restarts (a splitmix64 generator seeded
//! by the caller): the same seed and budget give the same result. [`random_search`] samples
//! the same cube uniformly (the baseline the falsification literature measures a falsifier
//! against) and [`FirstViolation`] counts the evaluations to a search's first violation;
//! `examples/falsify_bench` measures both on planted failures (`scripts/falsify-bench.sh`).

use crate::case::Case;
use serde::{Deserialize, Serialize};

/// Settings of a search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SearchConfig {
    /// Objective evaluations (closed-loop runs) allowed.
    pub budget: usize,
    /// Seed of the restarts.
    pub seed: u64,
    /// Initial simplex edge (in cube units).
    pub step: f64,
    /// Stop early once the objective is below this (a counterexample is found).
    pub target: f64,
    /// Uniform random points evaluated after the start and before the first simplex, which is
    /// built around the best of them (0: the first simplex is built around the start).
    #[serde(default)]
    pub initial_design: usize,
}

impl SearchConfig {
    /// `budget` evaluations, seed `seed`, simplex edge 0.25, no early stop.
    pub fn new(budget: usize, seed: u64) -> Self {
        Self {
            budget,
            seed,
            step: 0.25,
            target: f64::NEG_INFINITY,
            initial_design: 0,
        }
    }
    /// Evaluates `points` uniform random points of the cube (drawn from a stream of their own,
    /// seeded by `seed`) after the start, and builds the first simplex around the best point
    /// seen; the restarts are unchanged.
    pub fn with_initial_design(mut self, points: usize) -> Self {
        self.initial_design = points;
        self
    }
    /// Stops as soon as the objective is `< target`.
    pub fn until_below(mut self, target: f64) -> Self {
        self.target = target;
        self
    }
}

/// The outcome of a search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    /// The best point of the cube.
    pub best_z: Vec<f64>,
    /// Its objective (the minimised margin).
    pub best_value: f64,
    /// The objective at the first point evaluated (the starting case).
    pub start_value: f64,
    /// Evaluations used.
    pub evaluations: usize,
    /// Restarts made.
    pub restarts: usize,
}

/// A small deterministic generator (splitmix64).
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// Seeded.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// Next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn clamp01(z: &mut [f64]) {
    for v in z {
        *v = if v.is_nan() { 0.5 } else { v.clamp(0.0, 1.0) };
    }
}

/// Mixed into the seed of the initial design's stream, so that it differs from the restarts'.
const DESIGN_STREAM: u64 = 0xD1B5_4A32_D192_ED03;

/// Mixed into the seed of [`random_search`]'s stream.
const RANDOM_STREAM: u64 = 0x8CB9_2BA7_2F3D_8DD7;

/// Minimises `f` over `[0, 1]^d` from `z0` with Nelder-Mead (projected) and random restarts,
/// within `cfg.budget` evaluations. NaN objectives count as `+inf`.
pub fn minimize(z0: &[f64], mut f: impl FnMut(&[f64]) -> f64, cfg: &SearchConfig) -> SearchResult {
    let d = z0.len();
    let mut rng = SplitMix64::new(cfg.seed);
    let mut evals = 0usize;
    let mut eval = |z: &[f64], evals: &mut usize| {
        *evals += 1;
        let v = f(z);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    let mut start: Vec<f64> = z0.to_vec();
    clamp01(&mut start);
    let mut best_z = start.clone();
    let mut best = eval(&start, &mut evals);
    let start_value = best;
    let mut design_rng = SplitMix64::new(cfg.seed ^ DESIGN_STREAM);
    for _ in 0..cfg.initial_design {
        if evals >= cfg.budget || best < cfg.target {
            break;
        }
        let z: Vec<f64> = (0..d).map(|_| design_rng.next_f64()).collect();
        let v = eval(&z, &mut evals);
        if v < best {
            best = v;
            best_z = z;
        }
    }
    let start = best_z.clone();
    let mut restarts = 0usize;
    let mut first = true;
    while evals < cfg.budget && best >= cfg.target {
        // Restart point: the start, then half the time near the best, half uniform.
        let centre: Vec<f64> = if first {
            start.clone()
        } else if rng.next_f64() < 0.5 {
            best_z
                .iter()
                .map(|v| (v + 0.2 * (rng.next_f64() - 0.5)).clamp(0.0, 1.0))
                .collect()
        } else {
            (0..d).map(|_| rng.next_f64()).collect()
        };
        if !first {
            restarts += 1;
        }
        let centre_value = if first {
            best
        } else {
            eval(&centre, &mut evals)
        };
        first = false;
        let mut simplex: Vec<(Vec<f64>, f64)> = vec![(centre.clone(), centre_value)];
        for i in 0..d {
            if evals >= cfg.budget {
                break;
            }
            let mut z = centre.clone();
            z[i] = if z[i] + cfg.step <= 1.0 {
                z[i] + cfg.step
            } else {
                z[i] - cfg.step
            };
            let v = eval(&z, &mut evals);
            simplex.push((z, v));
        }
        if simplex.len() < d + 1 {
            break;
        }
        let mut stall = 0usize;
        while evals < cfg.budget {
            simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
            if simplex[0].1 < best {
                best = simplex[0].1;
                best_z = simplex[0].0.clone();
                stall = 0;
            } else {
                stall += 1;
            }
            if best < cfg.target {
                break;
            }
            let spread = simplex[d].1 - simplex[0].1;
            let size: f64 = simplex[1..]
                .iter()
                .map(|(z, _)| {
                    z.iter()
                        .zip(&simplex[0].0)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max)
                })
                .fold(0.0, f64::max);
            if size < 1e-4 || stall > 20 * d || (spread.abs() < 1e-12 && stall > 2 * d) {
                break;
            }
            let mut centroid = vec![0.0; d];
            for (z, _) in &simplex[..d] {
                for k in 0..d {
                    centroid[k] += z[k] / d as f64;
                }
            }
            let worst = simplex[d].clone();
            let along = |t: f64| {
                let mut z: Vec<f64> = (0..d)
                    .map(|k| centroid[k] + t * (worst.0[k] - centroid[k]))
                    .collect();
                clamp01(&mut z);
                z
            };
            let zr = along(-1.0);
            let vr = eval(&zr, &mut evals);
            if vr < simplex[0].1 && evals < cfg.budget {
                let ze = along(-2.0);
                let ve = eval(&ze, &mut evals);
                simplex[d] = if ve < vr { (ze, ve) } else { (zr, vr) };
            } else if vr < simplex[d - 1].1 {
                simplex[d] = (zr, vr);
            } else if evals < cfg.budget {
                let (zc, vc) = if vr < worst.1 {
                    let z = along(-0.5);
                    let v = eval(&z, &mut evals);
                    (z, v)
                } else {
                    let z = along(0.5);
                    let v = eval(&z, &mut evals);
                    (z, v)
                };
                if vc < worst.1.min(vr) {
                    simplex[d] = (zc, vc);
                } else {
                    // Shrink towards the best vertex.
                    let b = simplex[0].0.clone();
                    for item in simplex.iter_mut().skip(1) {
                        if evals >= cfg.budget {
                            break;
                        }
                        let z: Vec<f64> = item
                            .0
                            .iter()
                            .zip(&b)
                            .map(|(a, c)| c + 0.5 * (a - c))
                            .collect();
                        let v = eval(&z, &mut evals);
                        *item = (z, v);
                    }
                }
            }
        }
        for (z, v) in &simplex {
            if *v < best {
                best = *v;
                best_z = z.clone();
            }
        }
    }
    SearchResult {
        best_z,
        best_value: best,
        start_value,
        evaluations: evals,
        restarts,
    }
}

/// The dimension of [`perturbation_search`]'s cube for state dimension `n`.
pub const fn perturbation_search_dim(n: usize) -> usize {
    n + 3 + 6 * n + 6
}

/// Maps `z in [0,1]^d` (`d = perturbation_search_dim(N)`) onto a copy of `base` with a new
/// initial state (fractions `(2 z - 1) max_fraction`) and a new perturbation (levels before and
/// after the step, the step time in `[0, t_end]`, every term's amplitudes in `[-1, 1]`, phases,
/// frequencies in `[0, 3]` rad/s and state couplings in `[0, 5]`). `alpha_bar`, `beta`, `Phi` and
/// the gains are kept, so Assumption 1 holds with the base case's constants at every `z`.
pub fn perturbation_search<const N: usize, G: Clone>(
    base: &Case<N, G>,
    z: &[f64],
    max_fraction: f64,
) -> Case<N, G> {
    assert_eq!(z.len(), perturbation_search_dim(N), "search dimension");
    let mut c = base.clone();
    let mut it = z.iter().copied();
    let mut next = || it.next().unwrap_or(0.5).clamp(0.0, 1.0);
    for k in 0..N {
        c.s0[k] = (2.0 * next() - 1.0) * max_fraction;
    }
    let p = &mut c.plant.perturbation;
    p.level_before = next();
    p.level_after = next();
    p.step_time = next() * base.t_end;
    for term in p.terms.iter_mut() {
        for k in 0..N {
            term.amp[k] = 2.0 * next() - 1.0;
        }
        for k in 0..N {
            term.phase[k] = next() * std::f64::consts::TAU;
        }
        term.freq = 3.0 * next();
        term.coupling = 5.0 * next();
    }
    c
}

/// The point of the cube that [`perturbation_search`] maps back onto `base` (up to clamping).
pub fn perturbation_point<const N: usize, G>(base: &Case<N, G>, max_fraction: f64) -> Vec<f64> {
    let mut z = Vec::with_capacity(perturbation_search_dim(N));
    for k in 0..N {
        z.push((base.s0[k] / max_fraction + 1.0) / 2.0);
    }
    let p = &base.plant.perturbation;
    z.push(p.level_before);
    z.push(p.level_after);
    z.push(if base.t_end > 0.0 {
        p.step_time / base.t_end
    } else {
        0.0
    });
    for term in &p.terms {
        for k in 0..N {
            z.push((term.amp[k] + 1.0) / 2.0);
        }
        for k in 0..N {
            z.push(term.phase[k].rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU);
        }
        z.push(term.freq / 3.0);
        z.push(term.coupling / 5.0);
    }
    clamp01(&mut z);
    z
}

/// Uniform random search over `[0, 1]^d`: `cfg.budget` points drawn independently (splitmix64
/// seeded by `cfg.seed`), stopping once the objective is `< cfg.target`; the baseline the
/// falsification literature measures a falsifier against. NaN objectives count as `+inf`.
/// `start_value` is the first point's objective and `restarts` is 0.
///
/// ```
/// use asmc_verify::falsify::{random_search, SearchConfig};
/// let cfg = SearchConfig::new(1000, 1).until_below(0.0);
/// let r = random_search(2, |z| z[0] + z[1] - 0.1, &cfg);
/// assert!(r.best_value < 0.0 && r.evaluations <= 1000);
/// ```
pub fn random_search(
    d: usize,
    mut f: impl FnMut(&[f64]) -> f64,
    cfg: &SearchConfig,
) -> SearchResult {
    let mut rng = SplitMix64::new(cfg.seed ^ RANDOM_STREAM);
    let mut best_z = vec![0.5; d];
    let mut best = f64::INFINITY;
    let mut start_value = f64::INFINITY;
    let mut evals = 0usize;
    while evals < cfg.budget && best >= cfg.target {
        let z: Vec<f64> = (0..d).map(|_| rng.next_f64()).collect();
        let v = f(&z);
        let v = if v.is_nan() { f64::INFINITY } else { v };
        if evals == 0 {
            start_value = v;
        }
        evals += 1;
        if v < best {
            best = v;
            best_z = z;
        }
    }
    SearchResult {
        best_z,
        best_value: best,
        start_value,
        evaluations: evals,
        restarts: 0,
    }
}

/// Counts a search's evaluations and remembers the first that falsified (objective `< 0`):
/// wrap the objective with [`FirstViolation::observe`], and read the count afterwards.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FirstViolation {
    /// Evaluations observed.
    pub evaluations: usize,
    /// The 1-based index of the first evaluation with a negative objective, if any.
    pub index: Option<usize>,
    /// Its point of the cube.
    pub z: Option<Vec<f64>>,
    /// Its objective.
    pub value: Option<f64>,
}

impl FirstViolation {
    /// Nothing observed yet.
    pub fn new() -> Self {
        Self::default()
    }
    /// Records one evaluation of the objective (`value` at `z`) and returns `value`.
    ///
    /// ```
    /// use asmc_verify::falsify::FirstViolation;
    /// let mut seen = FirstViolation::new();
    /// for v in [1.0, 0.5, -0.1, -2.0] {
    ///     seen.observe(&[v], v);
    /// }
    /// assert_eq!((seen.evaluations, seen.index, seen.value), (4, Some(3), Some(-0.1)));
    /// ```
    pub fn observe(&mut self, z: &[f64], value: f64) -> f64 {
        self.evaluations += 1;
        if self.index.is_none() && value < 0.0 {
            self.index = Some(self.evaluations);
            self.z = Some(z.to_vec());
            self.value = Some(value);
        }
        value
    }
}
