//! Falsification beyond random sampling: a deterministic, budgeted search that minimises a
//! claim's robustness margin (its worst `rhs - lhs` along the trajectory), in the manner of
//! S-TaLiRo and Breach.
//!
//! The search runs over the unit cube `[0, 1]^d`; [`perturbation_search`] maps a point of the
//! cube onto the initial state and the perturbation of a base case, so that every point the
//! search visits is an admissible case (Assumption 1 holds by construction). [`minimize`]
//! descends from the start with Nelder-Mead (projected onto the cube) and, once that descent
//! stalls, restarts from uniform random points with a (1+1) evolution strategy; the restart
//! rule is fitted to the budget (a stall is a fixed fraction of the budget without
//! progress, [`FIRST_STALL_FRACTION`] and [`RESTART_STALL_FRACTION`]), so that it fires within
//! any budget in any dimension, and the first descent is given at most a quarter of the budget
//! ([`FIRST_DESCENT_FRACTION`]). The random points come from a splitmix64 generator seeded by
//! the caller: the same seed and budget give the same result. [`random_search`] samples the
//! same cube uniformly (the baseline the falsification literature measures a falsifier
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

/// The first descent (Nelder-Mead from the start) ends once its best value has not improved
/// by a relative [`SIGNIFICANT_IMPROVEMENT`] for this fraction of the budget (at least
/// `d + 1` evaluations), once it has used [`FIRST_DESCENT_FRACTION`] of the budget, or once
/// its simplex has shrunk below `1e-4`.
pub const FIRST_STALL_FRACTION: f64 = 0.2;

/// The most of the budget the first descent may use (its own evaluations, the simplex's
/// construction included; at least `2 (d + 1)`): the rest is the restarts'.
pub const FIRST_DESCENT_FRACTION: f64 = 0.25;

/// A restart ends once it has not improved its own best for this fraction of the budget (at
/// least one evaluation), or its step has fallen below `1e-3`.
pub const RESTART_STALL_FRACTION: f64 = 0.03;

/// The initial step of a restart's evolution strategy, in cube units (per coordinate, the
/// standard deviation of its Gaussian steps).
pub const RESTART_STEP: f64 = 0.5;

/// The relative improvement that counts as progress for the first descent's stall rule.
pub const SIGNIFICANT_IMPROVEMENT: f64 = 1e-3;

/// The search's version: raised whenever [`minimize`] or [`random_search`] would visit other
/// points for the same inputs (1: Nelder-Mead with stall restarts; 2: the budget-fitted first
/// descent, then (1+1)-ES restarts). Campaigns put it in their fingerprint, so results of two
/// searches never merge as one.
pub const SEARCH_VERSION: u32 = 2;

/// The evaluations allowed without progress: `fraction` of `budget`, at least `floor`.
fn stall_limit(fraction: f64, budget: usize, floor: usize) -> usize {
    ((fraction * budget as f64).ceil() as usize).max(floor)
}

/// The objective with its evaluations counted and the best point kept; NaN counts as `+inf`.
struct Tracker<F> {
    f: F,
    evals: usize,
    best: f64,
    best_z: Vec<f64>,
}

impl<F: FnMut(&[f64]) -> f64> Tracker<F> {
    fn eval(&mut self, z: &[f64]) -> f64 {
        self.evals += 1;
        let v = (self.f)(z);
        let v = if v.is_nan() { f64::INFINITY } else { v };
        if v < self.best {
            self.best = v;
            self.best_z = z.to_vec();
        }
        v
    }
}

/// Minimises `f` over `[0, 1]^d` from `z0` within `cfg.budget` evaluations, stopping early once
/// the objective is `< cfg.target`. NaN objectives count as `+inf`.
///
/// After the start (and `cfg.initial_design` uniform points, if any), Nelder-Mead (projected
/// onto the cube, initial edge `cfg.step`) descends from the best point seen until it stalls
/// ([`FIRST_STALL_FRACTION`]) or has used a quarter of the budget ([`FIRST_DESCENT_FRACTION`]);
/// then, until the budget is spent, restarts: each a (1+1)
/// evolution strategy from a uniform random point (Gaussian steps of [`RESTART_STEP`],
/// reflected at the cube's faces, the step grown by 1.5 on success and shrunk by `1.5^(-1/4)`
/// on failure, the one-fifth rule), ended by its own stall ([`RESTART_STALL_FRACTION`]).
/// Deterministic in `cfg.seed`.
///
/// ```
/// use asmc_verify::falsify::{minimize, SearchConfig};
/// // A local minimum at the start (value 0.1), the violation (value < 0) far away.
/// let f = |z: &[f64]| {
///     let near: f64 = z.iter().map(|v| (v - 0.2) * (v - 0.2)).sum();
///     let far: f64 = z.iter().map(|v| (v - 0.8) * (v - 0.8)).sum();
///     (near + 0.1).min(far - 0.05)
/// };
/// let r = minimize(&[0.2; 3], f, &SearchConfig::new(300, 1).until_below(0.0));
/// assert!(r.best_value < 0.0 && r.restarts >= 1 && r.evaluations <= 300);
/// ```
pub fn minimize(z0: &[f64], f: impl FnMut(&[f64]) -> f64, cfg: &SearchConfig) -> SearchResult {
    let d = z0.len();
    let mut rng = SplitMix64::new(cfg.seed);
    let mut start: Vec<f64> = z0.to_vec();
    clamp01(&mut start);
    let mut t = Tracker {
        f,
        evals: 0,
        best: f64::INFINITY,
        best_z: start.clone(),
    };
    let start_value = t.eval(&start);
    let mut design_rng = SplitMix64::new(cfg.seed ^ DESIGN_STREAM);
    for _ in 0..cfg.initial_design {
        if t.evals >= cfg.budget || t.best < cfg.target {
            break;
        }
        let z: Vec<f64> = (0..d).map(|_| design_rng.next_f64()).collect();
        t.eval(&z);
    }
    if t.evals < cfg.budget && t.best >= cfg.target && d > 0 {
        let (centre, value) = (t.best_z.clone(), t.best);
        nelder_mead(&mut t, centre, value, cfg);
    }
    let mut restarts = 0usize;
    while t.evals < cfg.budget && t.best >= cfg.target && d > 0 {
        restarts += 1;
        evolution_strategy(&mut t, &mut rng, d, cfg);
    }
    SearchResult {
        best_z: t.best_z,
        best_value: t.best,
        start_value,
        evaluations: t.evals,
        restarts,
    }
}

/// One (1+1) evolution strategy from a uniform random point, until it stalls, the budget is
/// spent or the target is met.
fn evolution_strategy<F: FnMut(&[f64]) -> f64>(
    t: &mut Tracker<F>,
    rng: &mut SplitMix64,
    d: usize,
    cfg: &SearchConfig,
) {
    let mut x: Vec<f64> = (0..d).map(|_| rng.next_f64()).collect();
    let mut fx = t.eval(&x);
    let limit = stall_limit(RESTART_STALL_FRACTION, cfg.budget, 1);
    let mut sigma = RESTART_STEP;
    let mut since = 0usize;
    while t.evals < cfg.budget && t.best >= cfg.target && since < limit && sigma > 1e-3 {
        let y: Vec<f64> = x
            .iter()
            .map(|v| {
                // Box-Muller: a standard normal from two uniforms.
                let (u1, u2) = (rng.next_f64().max(f64::MIN_POSITIVE), rng.next_f64());
                let g = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                let w = v + sigma * g;
                // Reflected at the faces (once; a longer step is clamped).
                let w = if w < 0.0 {
                    -w
                } else if w > 1.0 {
                    2.0 - w
                } else {
                    w
                };
                w.clamp(0.0, 1.0)
            })
            .collect();
        let fy = t.eval(&y);
        if fy < fx {
            x = y;
            fx = fy;
            sigma *= 1.5;
            since = 0;
        } else {
            sigma *= 1.5f64.powf(-0.25);
            since += 1;
        }
    }
}

/// Nelder-Mead (projected onto the cube) from `centre` (whose value is `value`), until it
/// stalls ([`FIRST_STALL_FRACTION`]), reaches its share of the budget
/// ([`FIRST_DESCENT_FRACTION`]), the budget is spent or the target is met.
fn nelder_mead<F: FnMut(&[f64]) -> f64>(
    t: &mut Tracker<F>,
    centre: Vec<f64>,
    value: f64,
    cfg: &SearchConfig,
) {
    let d = centre.len();
    let cap = t.evals + stall_limit(FIRST_DESCENT_FRACTION, cfg.budget, 2 * (d + 1));
    let met = |t: &Tracker<F>| t.evals >= cfg.budget || t.best < cfg.target;
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![(centre.clone(), value)];
    for i in 0..d {
        if met(t) {
            return;
        }
        let mut z = centre.clone();
        z[i] = if z[i] + cfg.step <= 1.0 {
            z[i] + cfg.step
        } else {
            z[i] - cfg.step
        };
        let v = t.eval(&z);
        simplex.push((z, v));
    }
    let limit = stall_limit(FIRST_STALL_FRACTION, cfg.budget, d + 1);
    let mut local_best = f64::INFINITY;
    let mut improved_at = t.evals;
    while !met(t) {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        if simplex[0].1 < local_best - SIGNIFICANT_IMPROVEMENT * local_best.abs().min(f64::MAX) {
            local_best = simplex[0].1;
            improved_at = t.evals;
        }
        let stalled = t.evals - improved_at;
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
        if size < 1e-4
            || stalled >= limit
            || t.evals >= cap
            || (spread.abs() < 1e-12 && stalled > 2 * d)
        {
            return;
        }
        let mut centroid = vec![0.0; d];
        for (z, _) in &simplex[..d] {
            for k in 0..d {
                centroid[k] += z[k] / d as f64;
            }
        }
        let worst = simplex[d].clone();
        let along = |s: f64| {
            let mut z: Vec<f64> = (0..d)
                .map(|k| centroid[k] + s * (worst.0[k] - centroid[k]))
                .collect();
            clamp01(&mut z);
            z
        };
        let zr = along(-1.0);
        let vr = t.eval(&zr);
        if vr < simplex[0].1 && !met(t) {
            let ze = along(-2.0);
            let ve = t.eval(&ze);
            simplex[d] = if ve < vr { (ze, ve) } else { (zr, vr) };
        } else if vr < simplex[d - 1].1 {
            simplex[d] = (zr, vr);
        } else if !met(t) {
            let zc = along(if vr < worst.1 { -0.5 } else { 0.5 });
            let vc = t.eval(&zc);
            if vc < worst.1.min(vr) {
                simplex[d] = (zc, vc);
            } else {
                // Shrink towards the best vertex.
                let b = simplex[0].0.clone();
                for item in simplex.iter_mut().skip(1) {
                    if met(t) {
                        return;
                    }
                    let z: Vec<f64> = item
                        .0
                        .iter()
                        .zip(&b)
                        .map(|(a, c)| c + 0.5 * (a - c))
                        .collect();
                    let v = t.eval(&z);
                    *item = (z, v);
                }
            }
        }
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
