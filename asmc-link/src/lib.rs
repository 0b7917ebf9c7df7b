//! The controller as a process: a controller runs in its own process and closes the loop with
//! the plant over UDP on loopback, in a versioned frame format ([`frame`]), with stated fault
//! policies on both sides.
//!
//! - [`serve`] (controller side) steps any [`asmc_core::FeedbackController`] once per
//!   measurement frame and answers with a command frame of the same sequence number.
//! - [`RemoteController`] (plant side) is a `FeedbackController` whose step is one exchange
//!   over the link, so that `asmc-core`'s sampled simulator runs the plant against a remote
//!   controller unchanged: with no faults and [`Clock::Virtual`] the run across processes is
//!   the run in one process, bit for bit.
//! - [`relay`] injects faults between the two, for tests and measurements.
//!
//! # Fault policies
//!
//! | fault | controller ([`serve`]) | plant ([`RemoteController`]) |
//! |---|---|---|
//! | corrupt frame (any bit) | discarded (`Discards::corrupt`) | discarded (`corrupt`) |
//! | NaN / infinite value | discarded (`Discards::non_finite`); never steps on it | not sent (`non_finite_measurements`); a NaN command cannot be received |
//! | duplicate | discarded (`duplicate`) | discarded (`stale`: not the pending sample) |
//! | out of order, late | discarded (`stale`) | discarded (`stale`) |
//! | dropped measurement | the gap is bridged by at most `hold_max` steps on the last measurement | no command: hold |
//! | dropped or late command | — | last command held for at most `hold_max` samples, then zero, safe stop latched ([`SafeStop::NoCommand`]) |
//! | non-finite command from the law | zero command sent, session ends ([`SessionEnd::SafeStopNonFinite`]) | — |
//! | sensor silent | after `silence`: one zero command, session ends ([`SessionEnd::SafeStopSilence`]) | — |
//! | controller lost (process gone) | — | hold, then zero ([`SafeStop::NoCommand`]) |
//! | controller stops (stop frame) | — | zero at once ([`SafeStop::PeerStopped`]) |
//! | plant restarts (new session) | previous session ends ([`SessionEnd::Restarted`]), controller re-initialised | — |
//! | plant lost | after `idle` without a session the loop ends ([`LoopEnd::Idle`]) | — |
//! | control step fails | error sent ([`Kind::ControllerError`]), session ends | the run stops with the same [`asmc_core::ControlError`] |
#![warn(missing_docs)]

mod controller;
mod crc;
pub mod frame;
mod plant;
pub mod relay;
mod wire;

pub use controller::{
    serve, ControllerConfig, ControllerReport, Discards, LoopEnd, SessionEnd, SessionReport,
};
pub use crc::crc32;
pub use frame::{DecodeError, EncodeError, Frame, Kind, MAX_FRAME_LEN, MAX_VALUES, VERSION};
pub use plant::{send_raw, Clock, PlantLinkConfig, PlantLinkReport, RemoteController, SafeStop};
pub use wire::{
    decode_control_error, encode_control_error, GAIN_LAW_UNNAMED, INADMISSIBLE_RULE,
    INADMISSIBLE_WHAT, NON_FINITE_FALLBACK, NON_FINITE_WHAT, STEP_RULE,
};

/// A failure of the link itself (not a fault it tolerates).
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// A socket operation failed.
    #[error("socket: {0}")]
    Io(#[from] std::io::Error),
    /// A frame could not be built.
    #[error("frame: {0}")]
    Encode(#[from] EncodeError),
    /// The controller refuses the period.
    #[error("{0}")]
    Param(#[from] asmc_core::ParamError),
    /// More channels than a frame carries.
    #[error("n = {n} channels: must be at most {MAX_VALUES} (the values of one frame)")]
    TooManyChannels {
        /// The channel count.
        n: usize,
    },
}
