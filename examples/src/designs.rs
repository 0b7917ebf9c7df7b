//! The controller configurations of Table 1 by name, with the paper's gains as defaults and
//! every gain overridable by name.

use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::real::c;
use asmc_core::{leakage_law, FeedbackController, LeakageLawParams, ParamError, Real};
use asmc_plants::formation::{FormationParams, FormationPlant};
use nalgebra::{Matrix2, Vector2};
use serde::Serialize;

/// A controller configuration of Table 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Design {
    /// Law (9): logistic box + PI surface + leakage gain + saturation.
    Law9 {
        /// Surface exponent.
        mu: f64,
    },
    /// Law (19): law (9) with the identity map (no constraint).
    Law19 {
        /// Surface exponent.
        mu: f64,
    },
}

impl Design {
    /// Parses a `--law` value with the given `mu`.
    pub fn parse(law: &str, mu: f64) -> Result<Self, String> {
        match law {
            "9" => Ok(Design::Law9 { mu }),
            "19" => Ok(Design::Law19 { mu }),
            other => Err(format!(
                "unknown law `{other}`: expected one of {}",
                Self::NAMES.join(", ")
            )),
        }
    }
    /// The accepted `--law` values.
    pub const NAMES: &'static [&'static str] = &["9", "19"];

    /// A short label, as in Table 1.
    pub fn label(&self) -> String {
        match self {
            Design::Law9 { mu } => format!("(9) mu={mu}"),
            Design::Law19 { mu } => format!("(19) mu={mu}"),
        }
    }
    /// What the paper reports (Table 1, Figs. 3-15) for (constant, varying).
    pub fn paper_values(&self) -> [PaperEntry; 2] {
        use PaperEntry::{Lost, NotReported, Value};
        match self {
            Design::Law9 { mu } if *mu == 1.0 => [Value(13.13, 0.65), Value(13.00, 0.69)],
            Design::Law9 { mu } if *mu == 0.75 => [Value(15.80, 0.82), Value(16.82, 0.78)],
            // Fig. 7: (19) loses the feature in the constant case; the varying case is not shown.
            Design::Law19 { .. } => [Lost, NotReported],
            _ => [NotReported, NotReported],
        }
    }
    /// The ten configurations of Table 1 and Fig. 7 available in this build.
    pub fn all() -> Vec<Design> {
        vec![
            Design::Law9 { mu: 1.0 },
            Design::Law9 { mu: 0.75 },
            Design::Law19 { mu: 1.0 },
        ]
    }
}

/// A value of the paper's Table 1 (measured on robots).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum PaperEntry {
    /// `(RMSE mm, MAPE %)`.
    Value(f64, f64),
    /// The formation was lost.
    Lost,
    /// Not in the paper.
    NotReported,
}

/// Gain overrides `NAME=VALUE`; every name must be used by the design.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct GainOverrides {
    entries: Vec<(String, f64)>,
}

impl GainOverrides {
    /// Parses `NAME=VALUE`.
    pub fn push_arg(&mut self, arg: &str) -> Result<(), String> {
        let (k, v) = arg
            .split_once('=')
            .ok_or_else(|| format!("--gain expects NAME=VALUE, got `{arg}`"))?;
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| format!("--gain {k}: `{v}` is not a number"))?;
        self.entries.push((k.trim().to_string(), v));
        Ok(())
    }
    /// Adds an override.
    pub fn set(&mut self, name: &str, value: f64) {
        self.entries.push((name.to_string(), value));
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
    fn apply<T: Real>(&self, known: &mut [(&str, &mut T)], design: &str) -> Result<(), ParamError> {
        for (k, v) in &self.entries {
            match known.iter_mut().find(|(n, _)| *n == k) {
                Some((_, slot)) => **slot = c(*v),
                None => {
                    let names: Vec<&str> = known.iter().map(|(n, _)| *n).collect();
                    return Err(ParamError::new(
                        k.clone(),
                        v,
                        format!("a gain of {design}: one of {}", names.join(", ")),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Receives the built controller (each design is a different type).
pub trait ControllerVisitor<T: Real> {
    /// What the visit returns.
    type Output;
    /// Called with the design's controller.
    fn visit<C: FeedbackController<T, 2>>(self, ctrl: &C) -> Self::Output;
}

fn leakage_params<T: Real>(
    mu: f64,
    gains: &GainOverrides,
    name: &str,
) -> Result<LeakageLawParams<T, 2>, ParamError> {
    let p = LeakageLawParams::<T, 2>::paper().with_mu(c(mu));
    let (mut omega, mut gamma) = (p.omega[0], p.gamma[(0, 0)]);
    let (mut eta, mut rho, mut eps, mut kbar0, mut mu_) = (p.eta, p.rho, p.eps, p.kbar0, p.mu);
    gains.apply(
        &mut [
            ("Omega", &mut omega),
            ("Gamma", &mut gamma),
            ("eta", &mut eta),
            ("rho", &mut rho),
            ("eps", &mut eps),
            ("Kbar0", &mut kbar0),
            ("mu", &mut mu_),
        ],
        name,
    )?;
    Ok(LeakageLawParams {
        omega: Vector2::repeat(omega),
        gamma: Matrix2::identity() * gamma,
        eta,
        rho,
        eps,
        kbar0,
        mu: mu_,
    })
}

/// Builds `design` for `plant` with the paper's gains and `gains` applied, and hands it to
/// `visitor`.
pub fn with_controller<T: Real, V: ControllerVisitor<T>>(
    design: &Design,
    plant: &FormationPlant<T>,
    gains: &GainOverrides,
    visitor: V,
) -> Result<V::Output, ParamError> {
    let model = plant.model();
    match *design {
        Design::Law9 { mu } => {
            let map = LogisticBox::new(plant.box_lower(), plant.box_upper())?;
            let law = leakage_law(model, map, &leakage_params(mu, gains, "law (9)")?)?;
            Ok(visitor.visit(&law))
        }
        Design::Law19 { mu } => {
            let law = leakage_law(model, IdentityMap, &leakage_params(mu, gains, "law (19)")?)?;
            Ok(visitor.visit(&law))
        }
    }
}

struct Simulate<'a, T: Real> {
    label: String,
    plant: &'a FormationPlant<T>,
    spec: &'a crate::RunSpec,
}

impl<T: Real> ControllerVisitor<T> for Simulate<'_, T> {
    type Output = crate::RunResult;
    fn visit<C: FeedbackController<T, 2>>(self, ctrl: &C) -> crate::RunResult {
        crate::simulate(&self.label, ctrl, self.plant, self.spec)
    }
}

/// The paper's formation plant for `spec`'s scenario and actuator. The image box is enforced by
/// the simulator's monitor (after every integrator step, reported as a constraint violation
/// with the component and value) rather than by the plant's output.
pub fn formation_plant<T: Real>(spec: &crate::RunSpec) -> Result<FormationPlant<T>, ParamError> {
    let mut p = FormationParams::paper(spec.scenario, spec.actuator);
    p.lose_outside_box = false;
    FormationPlant::new(p)
}

/// Runs `design` on the formation plant of `spec`'s scenario and actuator.
pub fn run_design<T: Real>(
    design: &Design,
    gains: &GainOverrides,
    spec: &crate::RunSpec,
) -> Result<crate::RunResult, ParamError> {
    let plant = formation_plant::<T>(spec)?;
    with_controller(
        design,
        &plant,
        gains,
        Simulate {
            label: design.label(),
            plant: &plant,
            spec,
        },
    )
}
