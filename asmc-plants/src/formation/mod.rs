//! The visual leader-follower formation of Sec. V: kinematics (28)-(30), the plant, the
//! controller's model, parameters and a steady-state feasibility check.

mod feasibility;
pub mod kinematics;
mod model;
mod params;
mod plant;
mod state;

pub use feasibility::{
    feasibility, phase_feasibility, steady_state_ratio, Feasibility, PhaseFeasibility, SteadyState,
};
pub use kinematics::{Pose, RelativePose};
pub use model::{FormationModel, FormationModelSpec};
pub use params::{
    ActuatorMode, ActuatorParams, BetaProfile, CameraParams, FormationParams, LeaderProfile,
    Scenario, UnknownName, CONTROL_RATE_HZ, FOCAL_LENGTH_PX, NOISE_STD, RUN_LENGTH_S,
};
pub use plant::FormationPlant;
pub use state::{CommandQueue, FormationState, QUEUE_CAPACITY};
