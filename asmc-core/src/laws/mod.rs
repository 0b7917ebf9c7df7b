//! The paper's law and its comparison designs, each as a composition of parts: one file per
//! law, named by its equation or reference.
//!
//! | law | function | parameters | file |
//! |---|---|---|---|
//! | (9), (19) | [`leakage_law`] (logistic box for (9), identity map for (19)) | [`LeakageLawParams`] | `law9.rs` |
//! | (21) | [`barrier_law`] | [`BarrierLawParams`] | `law21.rs` |
//! | \[12\] | [`obeid_law`] | [`ObeidParams`] | `bf12.rs` |
//! | \[13\] | [`ptpb_law`] | [`PtpbParams`] | `ptpb13.rs` |
//! | \[1\] | [`ppc_law`] | [`PpcParams`] | `ppc1.rs` |
//! | \[31\] | [`adaptive_pi_law`] | [`AdaptivePiParams`] | `api31.rs` |
//!
//! Laws (9), (19), (21), \[12\] and \[13\] are the one [`Controller`](crate::Controller); \[1\]
//! and \[31\] share [`FunnelPi`] (`funnel_pi.rs`, which says why). Every law takes plain
//! parameters (public fields, serde) and checks them into a controller whose parts are
//! validated types; nothing here is specific to one constraint map.

mod api31;
mod bf12;
mod funnel_pi;
mod law21;
mod law9;
mod ppc1;
mod ptpb13;

pub use api31::{adaptive_pi_law, AdaptivePiLaw, AdaptivePiParams};
pub use bf12::{obeid_law, ObeidLaw, ObeidParams};
pub use funnel_pi::{FunnelPi, ProportionalForm};
pub use law21::{barrier_law, BarrierLaw, BarrierLawParams};
pub use law9::{leakage_law, LeakageLaw, LeakageLawParams};
pub use ppc1::{ppc_law, PpcLaw, PpcParams};
pub use ptpb13::{ptpb_law, PtpbLaw, PtpbParams};
