//! Gain tuning of constrained sliding-mode controllers, with certification and held-out
//! validation.
//!
//! The crate knows nothing of a particular plant: an [`Evaluator`] runs one closed-loop case
//! (a scenario and a noise seed) with given gains and reports its [`RunMeasure`] (the window
//! RMSE and efforts as Table 1 takes them, and the quantities the constraints need). On top of
//! it:
//!
//! - [`space`]: the gains tuned, their bounds, and the log-parameterisation
//!   `theta_i = ln(g_i / g_i^paper)` the optimiser works in ([`GainSpace`]);
//! - [`objective`]: the stated objective `J = mean RMSE + w (mean effort_b + mean effort_w)`
//!   and the constraints as penalties ([`assess`]);
//! - [`optimise`]: argmin's Nelder-Mead from a deterministic simplex around the paper's gains,
//!   with a bounded iteration budget, the cases evaluated in parallel with rayon
//!   ([`tune`]; the result is the same for any thread count);
//! - [`mod@certify`]: the tuned design attacked by the falsifier
//!   ([`asmc_verify::falsify::minimize`]) over a neighbourhood of the scenarios ([`certify()`]);
//! - [`split`]: tuning and validation seeds, checked disjoint ([`SeedSplit`]);
//! - [`report`]: the report ([`TuneReport`]) as JSON and Markdown.
//!
//! The formation's evaluator, attack and command line are in the `examples` crate
//! (`examples/src/tune.rs`, `asmc tune`).
#![warn(missing_docs)]

pub mod certify;
pub mod error;
pub mod objective;
pub mod optimise;
pub mod report;
pub mod space;
pub mod split;

pub use certify::{
    certify, Attack, Certification, Counterexample, Dimension, Neighbourhood, Verdict,
};
pub use error::TuneError;
pub use objective::{assess, Assessment, ObjectiveSpec, RunMeasure};
pub use optimise::{measure_all, thread_pool, tune, Evaluator, TuneConfig, TuneOutcome};
pub use report::{CertificationRecord, Comparison, GainRow, OptimiserRecord, Status, TuneReport};
pub use space::{GainBound, GainSpace};
pub use split::SeedSplit;
