//! Hybrid simulation: a sampled controller with zero-order hold over a continuous plant, and a
//! continuous-time mode in which the controller's states are integrated with the plant.
//!
//! # The hybrid loop
//!
//! Sampled mode ([`SampledSimulator`], [`run_sampled`]), per sample `k` at `t_k = t0 + k/fs`:
//! the plant's output is measured (through a [`Sensor`](crate::Sensor)), the controller is
//! evaluated, the observer sees the sample, the command is latched into the plant, and the hold
//! interval `[t_k, t_k+1]` is integrated on its own (split at plant events), so no integrator
//! stage ever sees the next command. The controller's states advance by one forward-Euler step
//! per sample ([`ControllerUpdate::ForwardEuler`], what a deployed discrete controller does) or,
//! as an explicit alternative, are integrated with the plant over the hold with the true state
//! ([`ControllerUpdate::IntegratedOverHold`], an analogue integrator behind a sampled command).
//! With [`Integrator::ExactFlow`] (forward-Euler controller only) each hold segment is moved by
//! the plant's closed-form flow ([`Plant::exact_flow`](crate::Plant::exact_flow)) instead of
//! integrator steps, with the same monitor checks and event location; a plant without one is
//! refused before the run.
//!
//! Continuous mode ([`ContinuousSimulator`], [`run_continuous`]): the controller is evaluated at
//! every integrator stage and its states are integrated with the plant's; discrete transitions
//! (phase switches, restarts) are taken after every accepted step; the observer sees the loop at
//! the record instants `t_k = t0 + k record_dt`, interpolated inside Dopri5's steps for a
//! controller without discrete transitions (dense output, `ContinuousConfig::dense_output`)
//! or else where the integrator also stops.
//!
//! In both modes a [`BoxMonitor`] may check the output after every integrator step, and the
//! step-size memory of the adaptive integrator ([`Integrator::Dopri5`]) is carried from one
//! segment to the next. A run ends at its last grid instant `t_k <= t_end`
//! ([`Stop::Completed`]) or earlier at a stop event: a violated monitor, a lost output, a
//! non-finite state, a controller error, or an [`Observer`] that breaks; or at a limit: a step
//! that cannot advance time, or the [`WorkBudget`] used up. How it ended is an [`Outcome`]; an
//! `Err` is only ever an invalid setting.
//!
//! # Bounded work and located events
//!
//! Every run's work is bounded: the configs refuse non-finite spans and rates, integrator
//! settings that cannot advance time or cannot be met in floating point, and work that can be
//! predicted beyond the [`WorkBudget`] (samples or record instants, RK4's fixed steps,
//! Dopri5's fewest steps); what cannot be predicted (Dopri5's adaptive steps) is a typed stop.
//!
//! A stop event inside an integrator step is located there to the config's
//! `event_tolerance` (default [`DEFAULT_EVENT_TOLERANCE`] = `1e-9` s), by bisection on the
//! step's own solution: one step of the same method, from the failed step's start, of the
//! probed length (for RK4 one RK4 step, for Dopri5 one Dormand-Prince step). The run stops at
//! the located time, which the [`Stop`] and [`Outcome::t_end`] report, with the simulator's
//! plant (and integrated controller) state the located one. See [`Stop`] for the semantics.
//!
//! # Advancing in pieces
//!
//! A simulator value holds the loop's whole state between calls (time, grid index, plant and
//! controller states, counters, step-size memory, the evaluation at the last step's end), and
//! rests only at grid instants, with that instant's sample or record pending, so that a hold
//! interval or record segment is never split: `advance_to(t1)`, `advance_to(t2)`, ... gives
//! exactly, bit for bit, the run of one `advance_to(t_end)`. The one-call drivers
//! [`run_sampled`] and [`run_continuous`] are such a simulator run to its end.

mod config;
mod continuous;
mod dopri5;
mod exact;
mod integrate;
mod locate;
mod monitor;
mod observe;
mod progress;
mod sampled;
mod stop;

pub use config::{
    ContinuousConfig, ControllerUpdate, SampledConfig, WorkBudget, DEFAULT_EVENT_TOLERANCE,
    DEFAULT_MAX_SAMPLES, DEFAULT_MAX_STEPS,
};
pub use continuous::{run_continuous, ContinuousSimulator};
pub use integrate::{integrate, IntegrateError, IntegrationLimit, Integrator, StepStats};
pub use monitor::BoxMonitor;
pub use observe::{observer, IntoControlFlow, Observer, Record, Recorder, Sample};
pub use progress::Status;
pub use sampled::{run_sampled, SampledSimulator};
pub use stop::{ClampReport, Outcome, Stop};
