//! Shared code of the example programs: running any controller on the visual leader-follower
//! formation (Sec. V), the Table 1 metrics, the designs by name, the command lines ([`cli`])
//! and the programs themselves ([`program`]).
#![warn(missing_docs)]

pub mod atomic;
pub mod cli;
pub mod designs;
pub mod file_error;
mod gains;
pub mod ibvs;
pub mod ibvs_plots;
pub mod landing;
pub mod landing_plots;
pub mod link;
pub mod output;
pub mod plots;
pub mod program;
pub mod progress;
pub mod run;
pub mod scenario;
mod scenario_text;
pub mod shard;
pub mod table;
pub mod tune;

pub use designs::{Design, GainOverrides};
pub use run::{simulate, Metrics, RunResult, RunSpec, TraceRow};
