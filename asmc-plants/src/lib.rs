//! # asmc-plants
//!
//! Plants for the asmc framework (Keshavan, Belgaonkar, Murali, "Adaptive Control of a
//! Constrained First Order Sliding Mode for Visual Formation Convergence Applications",
//! IEEE Access):
//!
//! - [`PerturbedPlant`]: the generic perturbed first-order plant (1),
//!   `x' = alpha(x, t) + beta(x, t) Phi(x) u`, from closures, with an optional [`OpenBox`]
//!   outside which the output is lost;
//! - [`FormationPlant`]: the visual leader-follower formation of Sec. V. Two unicycles are
//!   integrated in configuration space; the follower's camera sees a point at height `z_i` on
//!   the leader, and the controlled state is `x = pi - pi_d`, `pi = [y_ij/x_ij, z_i/x_ij]`
//!   ((28)-(30)). The follower's actuator is a first-order lag behind an exact input delay
//!   (plant events), optionally with a time-varying gain `beta(t)`;
//! - [`FormationModel`]: the controller's knowledge of it, `Phi` of (30), `alpha0` and
//!   `beta_lo`;
//! - [`landing`]: the vision-based landing of a quadrotor on a moving pad (the plant of the
//!   authors' lab's PLASMC simulation);
//! - [`GaussianSensor`]: seeded, reproducible measurement noise;
//! - [`feasibility`]: whether a leader phase admits a steady formation at all (the paper's
//!   constant-velocity case does not: `w_i x_d / b_i = 1.029 > 1`).
//!
//! ```
//! use asmc_core::{Model, Plant, Sensor};
//! use asmc_plants::{ActuatorMode, FormationPlant, GaussianSensor, Scenario};
//! let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
//! let s0 = plant.initial_state();
//! let x0 = plant.output(0.0, &s0).unwrap();
//! let model = plant.model();
//! assert!(model.regressor(&x0).determinant() > 0.0);
//! let mut sensor = GaussianSensor::paper(42);
//! let _measured = sensor.measure(0.0, &x0);
//! let e = plant.formation_error(&s0); // r_ij - r_d
//! assert!((e[0] - (1.2 - 0.25 / 0.17)).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

pub mod formation;
pub mod generic;
pub mod ibvs;
pub mod landing;
pub mod sensor;

pub use formation::{
    feasibility, ActuatorMode, ActuatorParams, BetaProfile, CameraParams, Feasibility,
    FormationModel, FormationModelSpec, FormationParams, FormationPlant, FormationState,
    LeaderProfile, PhaseFeasibility, Pose, RelativePose, Scenario, SteadyState, CONTROL_RATE_HZ,
    FOCAL_LENGTH_PX, NOISE_STD, RUN_LENGTH_S,
};
pub use generic::{OpenBox, OpenBoxSpec, PerturbedPlant, PerturbedState};
pub use sensor::GaussianSensor;
