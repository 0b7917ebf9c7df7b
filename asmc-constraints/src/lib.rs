//! # asmc-constraints
//!
//! Constraint maps for asmc's [`ConstraintMap`] trait: the logistic box (4)-(6) of the paper,
//! the identity (no constraint, law (19)), and time-varying prescribed-performance funnels
//! (one shape for all channels, [`FunnelMap`], or one per channel, [`ChannelFunnel`]).
#![cfg_attr(not(feature = "std"), no_std)]
// Without std a `ParamError` carries its texts inline (~250 bytes); it is returned only by
// constructors, never by the control step (which returns the small, `Copy` `ControlError`).
#![cfg_attr(not(feature = "std"), allow(clippy::result_large_err))]
#![warn(missing_docs)]

mod channel_funnel;
mod funnel;
mod identity;
mod logistic;

pub use channel_funnel::{BarrierForm, ChannelFunnel, ChannelFunnelSpec};
pub use funnel::{FunnelMap, FunnelSpec, PerformanceFunction};
pub use identity::IdentityMap;
pub use logistic::{LogisticBox, LogisticBoxSpec};

pub use asmc_core::ConstraintMap;
