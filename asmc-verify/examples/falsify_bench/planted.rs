//! The planted failures of the falsification benchmark: case families with a known cause of
//! violation, each a base case that holds and a search space (the perturbation and `x(0)` of
//! [`perturbation_search`]) in which some admissible inputs violate.
//!
//! Shared by `examples/falsify_bench` and `tests/falsify_bench.rs` (included by path).

use asmc_core::{BarrierLawParams, LeakageLawParams};
use asmc_verify::case::{law21, law9, Case};
use asmc_verify::falsify::{perturbation_point, perturbation_search, perturbation_search_dim};
use asmc_verify::sampled::{check_sampled, sampled_band, SampledCheckConfig};
use asmc_verify::{Theorem1, Theorem2, TrajectoryReport};

/// The largest `|s_k|` of the initial state's fractions the search may choose.
pub const MAX_FRACTION: f64 = 0.9;

/// Family (b)'s settling time (s): the band is `sup ||sigma||` after it.
pub const T_SETTLE: f64 = 5.0;

/// Family (b)'s stated ultimate band on `||sigma||` after [`T_SETTLE`].
pub const ULTIMATE_BAND: f64 = 0.78;

/// The dimension of every family's search space.
pub const DIM: usize = perturbation_search_dim(2);

/// A planted failure's family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Law (21) with `eps_t` too narrow for the perturbation bound: the barrier is reached.
    NarrowBarrier,
    /// Law (9) with a leakage `rho` so large that `Kbar` cannot rise to dominate the
    /// perturbation: the box is left.
    StrongLeakage,
    /// Law (9) at high gains sampled too slowly: the forward-Euler step overshoots and the
    /// box is left.
    SlowSampling,
}

/// Every family, in the table's order.
pub const FAMILIES: [Family; 3] = [
    Family::NarrowBarrier,
    Family::StrongLeakage,
    Family::SlowSampling,
];

fn law9_base() -> Case<2, LeakageLawParams<f64, 2>> {
    serde_json::from_str(include_str!("../../tests/data/law9_standard_0.json")).unwrap()
}

fn law21_base() -> Case<2, BarrierLawParams<f64, 2>> {
    serde_json::from_str(include_str!("../../tests/data/law21_standard_0.json")).unwrap()
}

/// One evaluation: the objective the searches minimise (negative exactly when the case
/// violates) and the report.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// The smallest worst margin of the family's claims; `< 0` exactly when one of them is
    /// violated (a violation with a non-negative margin, such as a run stopped by the
    /// controller at the barrier, counts as `-f64::MIN_POSITIVE`).
    pub objective: f64,
    /// Whether the family's requirement is violated.
    pub violated: bool,
    /// How the run stopped.
    pub stop: String,
}

impl Family {
    /// Its name in the table.
    pub fn name(self) -> &'static str {
        match self {
            Family::NarrowBarrier => "(a) barrier too narrow",
            Family::StrongLeakage => "(b) leakage too strong",
            Family::SlowSampling => "(c) sampling too slow",
        }
    }
    /// Its identifier in the JSON.
    pub fn id(self) -> &'static str {
        match self {
            Family::NarrowBarrier => "narrow_barrier",
            Family::StrongLeakage => "strong_leakage",
            Family::SlowSampling => "slow_sampling",
        }
    }
    /// What is planted, for the table.
    pub fn cause(self) -> &'static str {
        match self {
            Family::NarrowBarrier => "law (21), eps_t = 0.13 (stored 1.40), 100 Hz: ||e|| < eps_t",
            Family::StrongLeakage => {
                "law (9), rho = 50 (stored 2.34), 200 Hz: ||sigma|| <= 0.78 after 5 s, box"
            }
            Family::SlowSampling => "law (9), Gamma = 30 I, eps = 1e-3, 430 Hz: box",
        }
    }
    /// The checked claims whose violation is the planted failure (`horizon` as well: a run
    /// the controller stops, e.g. at the barrier, is a violation). Family (b) is measured by
    /// [`sampled_band`] instead: its band after [`T_SETTLE`] against [`ULTIMATE_BAND`], and the
    /// box.
    pub fn claims(self) -> &'static [&'static str] {
        match self {
            Family::NarrowBarrier => &["T2.barrier", "horizon"],
            Family::StrongLeakage => &[],
            Family::SlowSampling => &["invariance", "horizon"],
        }
    }
    /// The sampling rate (Hz).
    pub fn fs(self) -> f64 {
        match self {
            Family::NarrowBarrier => 100.0,
            Family::StrongLeakage => 200.0,
            Family::SlowSampling => 430.0,
        }
    }
    /// The horizon (s).
    pub fn t_end(self) -> f64 {
        10.0
    }
    fn law9_case(self) -> Case<2, LeakageLawParams<f64, 2>> {
        let mut c = law9_base();
        c.t_end = self.t_end();
        match self {
            Family::StrongLeakage => {
                c.gains.rho = 50.0;
            }
            _ => {
                c.gains.eps = 1e-3;
                c.gains.gamma = nalgebra::Matrix2::identity() * 30.0;
                c.gains.rho = 0.05;
                c.gains.eta = 4.0;
            }
        }
        c
    }
    fn law21_case(self) -> Case<2, BarrierLawParams<f64, 2>> {
        let mut c = law21_base();
        c.t_end = self.t_end();
        c.gains.eps_t = 0.13;
        c
    }
    /// The base case's point of the cube (the falsifier's start).
    pub fn base_point(self) -> Vec<f64> {
        match self {
            Family::NarrowBarrier => perturbation_point(&self.law21_case(), MAX_FRACTION),
            _ => perturbation_point(&self.law9_case(), MAX_FRACTION),
        }
    }
    /// The case at `z` as JSON (to replay a counterexample).
    pub fn case_json(self, z: &[f64]) -> String {
        match self {
            Family::NarrowBarrier => {
                serde_json::to_string(&perturbation_search(&self.law21_case(), z, MAX_FRACTION))
            }
            _ => serde_json::to_string(&perturbation_search(&self.law9_case(), z, MAX_FRACTION)),
        }
        .unwrap()
    }
    /// Runs the sampled loop on the case at `z` and scores the family's requirement.
    pub fn evaluate(self, z: &[f64]) -> Evaluation {
        match self {
            Family::NarrowBarrier => {
                let c = perturbation_search(&self.law21_case(), z, MAX_FRACTION);
                let law = law21(&c).unwrap();
                let cert = Theorem2::new(&law, &c.plant.assumptions()).unwrap();
                let plant = c.plant.plant();
                let cfg =
                    SampledCheckConfig::<f64, 2>::new(c.t_end, self.fs()).with_constraint(c.bx);
                let r = check_sampled(&plant, &law, &cert, plant.state(c.x0()), &cfg).unwrap();
                self.score(&r)
            }
            Family::StrongLeakage => {
                let c = perturbation_search(&self.law9_case(), z, MAX_FRACTION);
                let law = law9(&c).unwrap();
                let plant = c.plant.plant();
                let b = sampled_band(
                    &plant,
                    &law,
                    &c.bx,
                    plant.state(c.x0()),
                    self.fs(),
                    c.t_end,
                    T_SETTLE,
                )
                .unwrap();
                let margin = (ULTIMATE_BAND - b.band).min(b.min_box_margin);
                let violated = !b.completed || margin.is_nan() || margin <= 0.0;
                Evaluation {
                    objective: objective(margin, violated),
                    violated,
                    stop: format!("{} band {:.4}", b.stop, b.band),
                }
            }
            Family::SlowSampling => {
                let c = perturbation_search(&self.law9_case(), z, MAX_FRACTION);
                let law = law9(&c).unwrap();
                let cert = Theorem1::new(&law, &c.plant.assumptions()).unwrap();
                let plant = c.plant.plant();
                let cfg =
                    SampledCheckConfig::<f64, 2>::new(c.t_end, self.fs()).with_constraint(c.bx);
                let r = check_sampled(&plant, &law, &cert, plant.state(c.x0()), &cfg).unwrap();
                self.score(&r)
            }
        }
    }
    fn score(self, r: &TrajectoryReport) -> Evaluation {
        let mut margin = f64::INFINITY;
        let mut violated = false;
        for name in self.claims() {
            let c = r.claim(name).unwrap();
            violated |= c.outcome.is_violated();
            if *name != "horizon" && c.worst_margin.is_finite() {
                margin = margin.min(c.worst_margin);
            }
        }
        Evaluation {
            objective: objective(margin, violated),
            violated,
            stop: r.stop.clone(),
        }
    }
}

/// `margin`, forced negative on a violation and non-negative otherwise.
fn objective(margin: f64, violated: bool) -> f64 {
    if violated {
        if margin < 0.0 {
            margin
        } else {
            -f64::MIN_POSITIVE
        }
    } else if margin < 0.0 || margin.is_nan() {
        0.0
    } else {
        margin
    }
}
