//! # asmc-core
//!
//! The vocabulary of asmc: the model a controller knows ([`Model`]), the plant a simulation
//! integrates ([`Plant`]), constraint maps ([`ConstraintMap`]), sliding surfaces
//! ([`SlidingSurface`]), references ([`Reference`]), gain laws ([`GainLaw`]) and switching
//! functions ([`Switching`]), composed by one generic [`Controller`]; the paper's laws as
//! compositions ([`laws`]); and, with the `std` feature, a hybrid simulator (`sim`).
//!
//! Features: `std` (default; the simulator, `String` fields in [`ParamError`], std's float
//! functions) and `serde` (default). Without `std` the crate is `no_std` and allocation-free,
//! its float functions from `libm` (README, "Deploying a controller: no_std").
//!
//! Everything is generic over the scalar (`f32`, `f64`) and a static dimension `N`; a control
//! step ([`FeedbackController::evaluate`]) allocates nothing. Parameters are immutable and
//! validated at construction: plain parameters (public fields, serde) are checked into
//! validated types with private fields, and a validated type deserialises through its
//! constructor's checks (its `...Spec`), never around them; states are explicit values passed
//! in and returned. The checks are the shared ones of [`validate`].
//!
//! Where the paper's printed formulas cannot be taken literally, a doc comment cites a
//! *reading* by number: reading N is section N of `docs/readings.md` in the repository, which
//! says what is printed, what is implemented instead, and the test that checks it. The
//! comparison designs' reconstructions are in `docs/reconstructions.md`.
#![cfg_attr(not(feature = "std"), no_std)]
// Without std a `ParamError` carries its texts inline (~250 bytes); it is returned only by
// constructors, never by the control step (which returns the small, `Copy` `ControlError`).
#![cfg_attr(not(feature = "std"), allow(clippy::result_large_err))]
#![warn(missing_docs)]
// Negated comparisons (`!(x > 0)`) are deliberate throughout: they reject NaN as well.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod controller;
pub mod error;
pub mod gain;
pub mod generator;
pub mod known_drift;
pub mod laws;
pub mod map;
pub mod metrics;
pub mod model;
pub mod plant;
pub mod real;
pub mod reference;
pub mod signals;
#[cfg(feature = "std")]
pub mod sim;
pub mod state;
pub mod surface;
pub mod switching;
pub mod validate;

/// The nalgebra this crate is built with: use `asmc_core::nalgebra::{SVector, ..}` in your
/// crate so that its vectors and matrices are the types asmc's traits take (a different
/// nalgebra version in a dependent crate gives E0308, "multiple versions of crate").
pub use nalgebra;

pub use controller::{
    AnalyticRate, BarrierPolicy, Cascade, CascadeState, CascadeStateOf, CascadeStep, CascadeStepOf,
    ConstraintPolicy, Controller, ControllerBuilder, ControllerParams, ControllerState,
    DifferenceFilter, DifferenceState, Evaluation, ExternalDrift, FeedbackController, InputMap,
    InputScaling, LawRules, ReferenceRate, Signals, Step,
};
pub use error::{ControlError, ParamError};
pub use gain::{
    AdaptivePiGain, AdaptivePiGainSpec, BarrierGain, BarrierGainSpec, ConstantGain,
    ConstantGainSpec, GainContext, GainLaw, LeakageGain, LeakageGainSpec, ObeidGain, ObeidGainSpec,
    ObeidState, PerChannelLeakageGain, PerChannelLeakageGainSpec,
};
pub use generator::{GeneratorState, PForm, TimeBaseGenerator, TimeBaseGeneratorSpec};
pub use known_drift::WithKnownDrift;
pub use laws::{
    adaptive_pi_law, barrier_law, leakage_law, obeid_law, ppc_law, ptpb_law, AdaptivePiLaw,
    AdaptivePiParams, BarrierLaw, BarrierLawParams, FunnelPi, LeakageLaw, LeakageLawParams,
    ObeidLaw, ObeidParams, PpcLaw, PpcParams, ProportionalForm, PtpbLaw, PtpbParams,
};
pub use map::ConstraintMap;
pub use model::{FnModel, Model};
pub use plant::{OutputLost, OutputRateError, PerfectSensor, Plant, Sensor};
pub use real::Real;
pub use reference::{Reference, ZeroReference};
pub use state::StateSpace;
pub use surface::{PiSurface, PiSurfaceSpec, PlainSurface, SlidingSurface};
pub use switching::{
    Gain, Linear, PerChannelSaturation, PerChannelSaturationSpec, Saturation, SaturationSpec, Sign,
    Switching, UnitVector,
};

/// Guide: write your own gain law and constraint map, compose them, check the sampling rate
/// (`docs/guide.md`; its code blocks run as doctests).
#[doc = include_str!("../../docs/guide.md")]
pub mod guide {}

/// The README's Rust examples, compiled and run as doctests so they cannot go stale.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;
