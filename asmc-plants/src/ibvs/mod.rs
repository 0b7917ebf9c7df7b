//! Image-based visual servoing (IBVS) of a 6-DOF camera on three point features: the paper's
//! motivating application, as a second plant of the framework.
//!
//! - the controlled state is `x = s - s*`, `s in R^6` the normalised image coordinates of the
//!   three points; the input is the camera twist `u = [v; omega]` in the camera frame;
//! - `Phi(s) = [L_1; L_2; L_3]`, the stacked point interaction matrices of Chaumette and
//!   Hutchinson (2006) ([`point_interaction`]);
//! - **depth**: known depth by default ([`IbvsModel::known_depth`]: the plant's output
//!   publishes the true depths on a [`DepthFeed`] the model reads, as an RGB-D camera's depth
//!   channel read with the image), or the desired-depth approximation `Z = Z*`
//!   ([`IbvsModel::desired_depth`]), which Theorems 1 and 2 do not cover ([`DepthSource`]);
//! - a field-of-view box on every feature coordinate ([`IbvsPlant::box_lower`],
//!   [`IbvsPlant::box_upper`]: the constraint map's box on `x`);
//! - a static target or one moving at a constant velocity, unknown to the controller (the
//!   plant's `alpha`, [`IbvsPlant::target_drift`]);
//! - singular configurations (a point behind the camera, collinear image points, an
//!   ill-conditioned `Phi`) are typed errors ([`IbvsError`], [`check_interaction`]).
//!
//! Camera noise is [`GaussianSensor`](crate::GaussianSensor) with `N = 6`.
//!
//! ```
//! use asmc_core::{Model, Plant};
//! use asmc_plants::ibvs::{IbvsModel, IbvsPlant};
//! let plant = IbvsPlant::<f64>::standard();
//! let x0 = plant.output(0.0, &plant.initial_state()).unwrap();
//! let model = IbvsModel::known_depth(&plant);
//! let phi = model.regressor(&x0); // 6 x 6
//! assert!(phi.try_inverse().is_some());
//! ```

mod geometry;
mod model;
mod plant;
mod state;

pub use geometry::{
    check_in_image, check_interaction, image_triangle_area, point_interaction, project,
    reciprocal_condition, stacked_box, stacked_interaction, IbvsError, COLLINEAR_AREA_MIN,
    MIN_DEPTH, POINTS, RCOND_MIN,
};
pub use model::{input_gain_margin, DepthSource, IbvsModel};
pub use plant::{DepthFeed, IbvsParams, IbvsPlant};
pub use state::CameraState;
