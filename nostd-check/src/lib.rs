//! # nostd-check
//!
//! A `#![no_std]` crate (no allocator either) that composes the paper's law (9) and law (21)
//! over the logistic box (4)-(6) of its experiment and runs their control steps, generic over
//! the scalar so that `f32` and `f64` share one code path. Building it without features is the
//! proof that `asmc-core` and `asmc-constraints` build without the standard library: an
//! inherent float method (`x.sqrt()` on `f64`), a `String` or a `format!` anywhere on the path
//! of the step fails this build.
//!
//! The model is the formation's image-plane regressor at `pi = x + pi_d`, `z = 0.25`,
//! `pi_d = [-0.016, 0.17]` (the benchmarks' model):
//! `Phi = [[u v/z, -u^2 - 1], [v^2/z, -u v]]`, `alpha0 = |v| sqrt(1 + u^2 + v^2)`,
//! `beta_lo = 0.5`.
//!
//! ```
//! let law = nostd_check::law9::<f32>().unwrap();
//! let mut u = [[0.0f32; 2]; 30];
//! nostd_check::trace(&law, &mut u).unwrap();
//! assert!(u.iter().flatten().all(|v| v.is_finite()));
//! ```
#![no_std]
// A no_std `ParamError` carries its texts inline (~250 bytes); only the constructors return it.
#![allow(clippy::result_large_err)]
#![warn(missing_docs)]

use asmc_constraints::LogisticBox;
use asmc_core::real::c;
use asmc_core::{
    barrier_law, leakage_law, BarrierLaw, BarrierLawParams, ControlError, FeedbackController,
    LeakageLaw, LeakageLawParams, Model, ParamError, Real,
};
use nalgebra::{Matrix2, Vector2};

/// The formation's image-plane model (see the crate documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormationModel<T: Real> {
    /// Depth `z` of the feature.
    pub z: T,
    /// Desired image point `pi_d`.
    pub pi_d: Vector2<T>,
    /// Lower bound `beta_lo` of the input gain.
    pub beta_lo: T,
}

impl<T: Real> FormationModel<T> {
    /// The benchmarks' model: `z = 0.25`, `pi_d = [-0.016, 0.17]`, `beta_lo = 0.5`.
    ///
    /// ```
    /// assert_eq!(nostd_check::FormationModel::<f32>::paper().z, 0.25);
    /// ```
    pub fn paper() -> Self {
        Self {
            z: c(0.25),
            pi_d: Vector2::new(c(-0.016), c(0.17)),
            beta_lo: c(0.5),
        }
    }
}

impl<T: Real> Model<T, 2> for FormationModel<T> {
    fn regressor(&self, x: &Vector2<T>) -> Matrix2<T> {
        let (u, v) = (x[0] + self.pi_d[0], x[1] + self.pi_d[1]);
        Matrix2::new(u * v / self.z, -u * u - T::one(), v * v / self.z, -u * v)
    }
    fn alpha0(&self, x: &Vector2<T>) -> T {
        let (u, v) = (x[0] + self.pi_d[0], x[1] + self.pi_d[1]);
        v.abs() * (T::one() + u * u + v * v).sqrt()
    }
    fn beta_lo(&self) -> T {
        self.beta_lo
    }
}

/// Law (9) over the paper's box, the formation model.
pub type Law9<T> = LeakageLaw<T, 2, FormationModel<T>, LogisticBox<T, 2>>;

/// Law (21) over the paper's box, the formation model.
pub type Law21<T> = BarrierLaw<T, 2, FormationModel<T>, LogisticBox<T, 2>>;

/// The paper's image-plane box `(-0.38, 0.40) x (-0.47, 0.11)`.
///
/// ```
/// assert!(nostd_check::paper_box::<f32>().is_ok());
/// ```
pub fn paper_box<T: Real>() -> Result<LogisticBox<T, 2>, ParamError> {
    LogisticBox::new(
        Vector2::new(c(-0.38), c(-0.47)),
        Vector2::new(c(0.40), c(0.11)),
    )
}

/// Law (9) with the paper's gains ([`LeakageLawParams::paper`]).
///
/// ```
/// assert!(nostd_check::law9::<f32>().is_ok());
/// ```
pub fn law9<T: Real>() -> Result<Law9<T>, ParamError> {
    leakage_law(
        FormationModel::paper(),
        paper_box()?,
        &LeakageLawParams::paper(),
    )
}

/// Law (21) with the paper's gains ([`BarrierLawParams::paper`]).
///
/// ```
/// assert!(nostd_check::law21::<f32>().is_ok());
/// ```
pub fn law21<T: Real>() -> Result<Law21<T>, ParamError> {
    barrier_law(
        FormationModel::paper(),
        paper_box()?,
        &BarrierLawParams::paper(),
    )
}

/// The control period of the paper's loop, `1/30 s`.
pub fn period<T: Real>() -> T {
    c(1.0 / 30.0)
}

/// The start of [`trace`]'s loop, `x0 = [0.39, 0.10]`: a hundredth from the box's upper walls
/// (where the map (5) is steepest and its `ln` least forgiving).
pub fn start<T: Real>() -> Vector2<T> {
    Vector2::new(c(0.39), c(0.10))
}

/// One sample of the plant [`trace`] closes the loop with: the model's own regressor, input
/// gain `beta = 0.8` and a constant perturbation `alpha = [0.01, -0.005]`, by forward Euler:
/// `x+ = x + dt (alpha + beta Phi(x) u)`.
pub fn plant_step<T: Real>(
    model: &FormationModel<T>,
    x: &Vector2<T>,
    u: &Vector2<T>,
    dt: T,
) -> Vector2<T> {
    let alpha = Vector2::new(c(0.01), c(-0.005));
    x + (alpha + model.regressor(x) * u * c::<T>(0.8)) * dt
}

/// Runs `law` in closed loop with [`plant_step`] for `u.len()` samples of [`period`] from
/// [`start`] at `t = 0`, advancing its state by [`FeedbackController::step`], and writes the
/// commands into `u`. Allocates nothing.
pub fn trace<T: Real, L: FeedbackController<T, 2>>(
    law: &L,
    u: &mut [[T; 2]],
) -> Result<(), ControlError> {
    let model = FormationModel::paper();
    let dt = period::<T>();
    let mut x = start::<T>();
    let mut state = law.initial_state(T::zero(), &x)?;
    for (k, out) in u.iter_mut().enumerate() {
        let t = dt * c::<T>(k as f64);
        let (ev, next) = law.step(t, &x, &state, dt)?;
        *out = [ev.u[0], ev.u[1]];
        state = next;
        x = plant_step(&model, &x, &ev.u, dt);
    }
    Ok(())
}
