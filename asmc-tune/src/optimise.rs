//! The search: argmin's Nelder-Mead over the log-parameterised gains ([`crate::space`]), from
//! a deterministic simplex around the paper's gains, for a bounded number of iterations, each
//! point assessed on every case ([`crate::objective`]), the cases run in parallel.
//!
//! Why argmin's Nelder-Mead: the objective is a closed-loop simulation (no gradient, and
//! non-smooth where a constraint starts to bind), the dimension is small (5 or 6 gains), and
//! argmin is a maintained optimisation library whose Nelder-Mead is deterministic (no random
//! step), so the same settings give the same gains.
//!
//! Bounds are kept by the cost: a point outside them is not simulated and costs
//! `10 x penalty` plus its distance to the bounds, so that no such point can become the best
//! (the start, inside, is cheaper); the result is never worse than the start: if the search
//! does not improve on the paper's gains, the paper's gains are the result.

use crate::error::{positive, TuneError};
use crate::objective::{assess, Assessment, ObjectiveSpec, RunMeasure};
use crate::space::GainSpace;
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runs one case with given gains: the plant-specific part of the tuning.
pub trait Evaluator: Sync {
    /// A case: a scenario and a noise seed, say.
    type Case: Sync;
    /// The measures of `case` run with `gains` (named as the [`GainSpace`] names them). A law
    /// that refuses the gains gives [`RunMeasure::refused`].
    fn evaluate(&self, gains: &[(String, f64)], case: &Self::Case) -> RunMeasure;
}

/// Runs every case with `gains` on `pool`, calling `run_done` after each run, and returns
/// the measures in the cases' order: each run depends only on its own inputs, so the result is
/// the same for any thread count.
pub fn measure_all<E: Evaluator>(
    evaluator: &E,
    gains: &[(String, f64)],
    cases: &[E::Case],
    pool: &rayon::ThreadPool,
    run_done: &(dyn Fn() + Sync),
) -> Vec<RunMeasure> {
    pool.install(|| {
        cases
            .par_iter()
            .map(|case| {
                let m = evaluator.evaluate(gains, case);
                run_done();
                m
            })
            .collect()
    })
}

/// A pool of `jobs` threads (`>= 1`).
pub fn thread_pool(jobs: usize) -> Result<rayon::ThreadPool, TuneError> {
    if jobs == 0 {
        return Err(TuneError::invalid("jobs", 0, "must be >= 1"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| TuneError::Threads {
            jobs,
            message: e.to_string(),
        })
}

/// The optimiser's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TuneConfig {
    /// Nelder-Mead iterations at most (`>= 1`).
    pub max_iters: u64,
    /// Edge of the initial simplex in `ln` units (0.5: each gain `x e^0.5 = x 1.65`).
    pub simplex_step: f64,
    /// Stop once the standard deviation of the simplex's costs is below this.
    pub sd_tolerance: f64,
}

impl TuneConfig {
    /// `max_iters` iterations, a simplex edge of 0.5 and a tolerance of `1e-3`.
    ///
    /// ```
    /// use asmc_tune::TuneConfig;
    /// let cfg = TuneConfig::new(40)?;
    /// assert_eq!((cfg.max_iters, cfg.simplex_step), (40, 0.5));
    /// assert!(TuneConfig::new(0).is_err());
    /// # Ok::<(), asmc_tune::TuneError>(())
    /// ```
    pub fn new(max_iters: u64) -> Result<Self, TuneError> {
        if max_iters == 0 {
            return Err(TuneError::invalid("iterations", 0, "must be >= 1"));
        }
        Ok(Self {
            max_iters,
            simplex_step: 0.5,
            sd_tolerance: 1e-3,
        })
    }

    /// The same with the simplex edge `step > 0` (`ln` units).
    pub fn with_simplex_step(mut self, step: f64) -> Result<Self, TuneError> {
        self.simplex_step = positive("simplex step", step)?;
        Ok(self)
    }
}

/// What the search found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneOutcome {
    /// The paper's gains, assessed on the tuning cases.
    pub start: Assessment,
    /// The result, assessed on the tuning cases (the start's if the search did not improve).
    pub best: Assessment,
    /// The resulting gains, in the space's order.
    pub gains: Vec<f64>,
    /// Whether the result is better than the start (lower cost).
    pub improved: bool,
    /// Iterations made.
    pub iterations: u64,
    /// Points assessed (each on every case), including the final check of the best.
    pub evaluations: usize,
    /// Why the search stopped, in argmin's words.
    pub termination: String,
}

struct Problem<'a, E: Evaluator> {
    space: &'a GainSpace,
    evaluator: &'a E,
    cases: &'a [E::Case],
    spec: &'a ObjectiveSpec,
    pool: &'a rayon::ThreadPool,
    run_done: &'a (dyn Fn() + Sync),
    evaluations: AtomicUsize,
}

impl<E: Evaluator> Problem<'_, E> {
    fn assess(&self, theta: &[f64]) -> Assessment {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let gains = self.space.named(&self.space.gains(theta));
        let runs = measure_all(self.evaluator, &gains, self.cases, self.pool, self.run_done);
        assess(self.spec, &runs)
    }
}

impl<E: Evaluator> CostFunction for Problem<'_, E> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, theta: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        if !self.space.contains(theta) {
            return Ok(10.0 * self.spec.penalty + self.space.excess(theta).min(1e6));
        }
        Ok(self.assess(theta).cost)
    }
}

/// Tunes the gains of `space` on `cases` under `spec`: Nelder-Mead (argmin) in
/// `theta = ln(g / g_paper)` from [`GainSpace::initial_simplex`], at most `cfg.max_iters`
/// iterations, each point's cases run on `pool` (`run_done` after each run: a progress
/// bar's hook). Deterministic: the same inputs give the same outcome for any thread count.
pub fn tune<E: Evaluator>(
    space: &GainSpace,
    evaluator: &E,
    cases: &[E::Case],
    spec: &ObjectiveSpec,
    cfg: &TuneConfig,
    pool: &rayon::ThreadPool,
    run_done: &(dyn Fn() + Sync),
) -> Result<TuneOutcome, TuneError> {
    if cases.is_empty() {
        return Err(TuneError::invalid(
            "cases",
            "[]",
            "at least one case to tune on",
        ));
    }
    let problem = Problem {
        space,
        evaluator,
        cases,
        spec,
        pool,
        run_done,
        evaluations: AtomicUsize::new(0),
    };
    let start_theta = vec![0.0; space.dim()];
    let start = problem.assess(&start_theta);
    let solver = NelderMead::new(space.initial_simplex(cfg.simplex_step)?)
        .with_sd_tolerance(cfg.sd_tolerance)
        .map_err(|e| TuneError::Optimiser(e.to_string()))?;
    let result = Executor::new(problem, solver)
        .configure(|state| state.max_iters(cfg.max_iters))
        .run()
        .map_err(|e| TuneError::Optimiser(e.to_string()))?;
    let state = &result.state;
    let iterations = state.get_iter();
    let termination = match state.get_termination_reason() {
        Some(r) => r.text().to_string(),
        None => "not terminated".into(),
    };
    let best_theta = state
        .get_best_param()
        .cloned()
        .filter(|t| space.contains(t))
        .unwrap_or_else(|| start_theta.clone());
    let problem = result
        .problem
        .problem
        .ok_or_else(|| TuneError::Optimiser("argmin kept no problem".into()))?;
    let best = problem.assess(&best_theta);
    let evaluations = problem.evaluations.load(Ordering::Relaxed);
    let (best, theta, improved) = if best.cost < start.cost {
        (best, best_theta, true)
    } else {
        (start.clone(), start_theta, false)
    };
    Ok(TuneOutcome {
        start,
        best,
        gains: space.gains(&theta),
        improved,
        iterations,
        evaluations,
        termination,
    })
}
