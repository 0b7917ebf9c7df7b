//! A small perturbed first-order plant for the core's tests: `xdot = a(t) + beta(t) u`.
#![allow(dead_code)]

use asmc_core::{OutputLost, Plant};
use nalgebra::Vector2;

/// The number of cases of a central property: `ASMC_CASES` if set (e.g. `ASMC_CASES=2000` for
/// a long local run), else `PROPTEST_CASES` if set, else `default` (what CI runs, at least 64).
pub fn case_count(default: u32) -> u32 {
    ["ASMC_CASES", "PROPTEST_CASES"]
        .iter()
        .find_map(|k| std::env::var(k).ok().and_then(|v| v.parse().ok()))
        .unwrap_or(default)
}

/// `xdot = alpha(t) + beta(t) Phi u` with `Phi = I`, latched command in the state.
#[derive(Debug, Clone, Copy)]
pub struct TestPlant {
    pub amp: f64,
    pub beta_min: f64,
}

impl Plant<f64, 2> for TestPlant {
    type State = (Vector2<f64>, Vector2<f64>);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        let alpha = Vector2::new(self.amp * (0.7 * t).sin(), -self.amp * (0.3 * t).cos());
        let beta = self.beta_min + 0.5 * (1.0 + (0.9 * t).sin());
        (alpha + s.1 * beta, Vector2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &Vector2<f64>) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<Vector2<f64>, OutputLost> {
        Ok(s.0)
    }
}

use asmc_constraints::LogisticBox;
use asmc_core::{leakage_law, FnModel, LeakageLaw, LeakageLawParams, Model};
use nalgebra::Matrix2;

/// The controller's model of [`TestPlant`]: `Phi = I`, `alpha0 = 0`, `beta_lo = 0.5`.
pub fn identity_model() -> impl Model<f64, 2> + Copy {
    FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |_x: &Vector2<f64>| 0.0,
        0.5,
    )
    .unwrap()
}

/// The test plant the sim tests share: perturbation amplitude 0.2, `beta >= 0.5`.
pub fn test_plant() -> TestPlant {
    TestPlant {
        amp: 0.2,
        beta_min: 0.5,
    }
}

/// The symmetric logistic box `(-w, w)^2`.
pub fn square_box(w: f64) -> LogisticBox<f64, 2> {
    LogisticBox::new(Vector2::repeat(-w), Vector2::repeat(w)).unwrap()
}

/// The paper's image-plane box `(-0.38, 0.40) x (-0.47, 0.11)`.
pub fn paper_box() -> LogisticBox<f64, 2> {
    LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap()
}

/// Law (9) with the paper's surface and layer but fast adaptation and feedback (`Gamma = I`,
/// `eta = rho = 1`), over the box `(-w, w)^2`, for the identity model: converges within the
/// seconds a simulation test runs.
pub fn fast_law9(w: f64) -> LeakageLaw<f64, 2, impl Model<f64, 2> + Copy, LogisticBox<f64, 2>> {
    leakage_law(identity_model(), square_box(w), &fast_params()).unwrap()
}

/// The gains of [`fast_law9`]: the paper's with `Gamma = I`, `eta = rho = 1`.
pub fn fast_params() -> LeakageLawParams<f64, 2> {
    let mut p = LeakageLawParams::paper();
    p.gamma = Matrix2::identity();
    p.eta = 1.0;
    p.rho = 1.0;
    p
}
