//! Hybrid simulation: a sampled controller with zero-order hold over a continuous plant, and a
//! continuous-time mode in which the controller's states are integrated with the plant.
//!
//! Sampled mode, per sample `k` at `t_k = t0 + k/fs`: the plant's output is measured (through a
//! [`Sensor`]), the controller is evaluated, the command is latched into the plant, and the hold
//! interval `[t_k, t_k+1]` is integrated on its own (split at plant events), so no integrator
//! stage ever sees the next command. The controller's states advance by one forward-Euler step
//! per sample ([`ControllerUpdate::ForwardEuler`], what a deployed discrete controller does) or,
//! as an explicit alternative, are integrated with the plant over the hold with the true state
//! ([`ControllerUpdate::IntegratedOverHold`], an analogue integrator behind a sampled command).

mod config;
mod continuous;
mod integrate;
mod monitor;
mod observe;
mod progress;
mod sampled;
mod stop;

pub use config::{ContinuousConfig, ControllerUpdate, SampledConfig};
pub use continuous::{run_continuous, ContinuousSimulator};
pub use integrate::{integrate, Integrator, StepStats};
pub use monitor::BoxMonitor;
pub use observe::{IntoControlFlow, Observer, Record, Recorder, Sample};
pub use progress::Status;
pub use sampled::{run_sampled, SampledSimulator};
pub use stop::{Outcome, Stop};
