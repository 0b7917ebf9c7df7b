//! The controller configurations of Table 1 by name, with the paper's gains as defaults and
//! every gain overridable by name.

use asmc_constraints::{FunnelMap, IdentityMap, LogisticBox};
use asmc_core::laws::{adaptive_pi_law, ppc_law};
use asmc_core::real::c;
use asmc_core::{
    barrier_law, leakage_law, BarrierPolicy, FeedbackController, ObeidParams, PForm, ParamError,
    PtpbParams, Real,
};
use asmc_core::{obeid_law, ptpb_law};
use asmc_plants::formation::{
    ActuatorParams, BetaProfile, CameraParams, FormationParams, FormationPlant, LeaderProfile,
    Pose, RelativePose,
};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::gains::*;
use crate::run::Recording;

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
    /// Law (21): logistic box + PI surface + time-base generator + barrier gain.
    Law21 {
        /// Surface exponent.
        mu: f64,
        /// Form of the generator's `p(t)`.
        p_form: PForm,
        /// What to do at the barrier.
        policy: BarrierPolicy,
    },
    /// \[12\] Obeid et al. barrier-function ASMC, per image channel.
    Bf12 {
        /// What to do at the barrier.
        policy: BarrierPolicy,
    },
    /// \[13\] prescribed-time prescribed-bound barrier ASMC (reconstruction).
    Ptpb13 {
        /// What to do at the barrier.
        policy: BarrierPolicy,
    },
    /// \[1\] prescribed-performance control (reconstruction): funnel map + gradient law.
    Ppc1,
    /// \[31\] adaptive PI with performance constraints (reconstruction).
    AdaptivePi31,
}

impl Design {
    /// Parses a `--law` value with the given `mu`, generator form (for (21)) and barrier policy
    /// (`None`: each design's default, reject for (21) and \[12\], restart for \[13\] as Remark 8
    /// credits it).
    pub fn parse(
        law: &str,
        mu: f64,
        p_form: PForm,
        policy: Option<BarrierPolicy>,
    ) -> Result<Self, String> {
        let reject = policy.unwrap_or(BarrierPolicy::Reject);
        match law {
            "9" => Ok(Design::Law9 { mu }),
            "21" => Ok(Design::Law21 {
                mu,
                p_form,
                policy: reject,
            }),
            "bf12" => Ok(Design::Bf12 { policy: reject }),
            "ptpb13" => Ok(Design::Ptpb13 {
                policy: policy.unwrap_or(BarrierPolicy::RestartReference),
            }),
            "19" => Ok(Design::Law19 { mu }),
            "ppc1" => Ok(Design::Ppc1),
            "api31" => Ok(Design::AdaptivePi31),
            other => Err(format!(
                "unknown law `{other}`: expected one of {}",
                Self::NAMES.join(", ")
            )),
        }
    }
    /// The accepted `--law` values.
    pub const NAMES: &'static [&'static str] =
        &["9", "19", "21", "bf12", "ptpb13", "ppc1", "api31"];

    /// A short label, as in Table 1.
    pub fn label(&self) -> String {
        match self {
            Design::Law9 { mu } => format!("(9) mu={mu}"),
            Design::Law19 { mu } => format!("(19) mu={mu}"),
            Design::Law21 { mu, p_form, policy } => {
                let mut l = format!("(21) mu={mu}");
                if *p_form == PForm::Printed {
                    l.push_str(" printed p");
                }
                if *policy == BarrierPolicy::RestartReference {
                    l.push_str(" restart");
                }
                l
            }
            Design::Bf12 { policy } => format!(
                "barrier function [12]{}",
                if *policy == BarrierPolicy::RestartReference {
                    " restart"
                } else {
                    ""
                }
            ),
            Design::Ptpb13 { policy } => format!(
                "PTPB [13]{}",
                if *policy == BarrierPolicy::Reject {
                    " reject"
                } else {
                    ""
                }
            ),
            Design::Ppc1 => "PPC [1]".into(),
            Design::AdaptivePi31 => "adaptive PI [31]".into(),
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
            Design::Law21 { mu, .. } if *mu == 1.0 => [Value(17.08, 1.10), Value(22.21, 1.11)],
            Design::Law21 { mu, .. } if *mu == 0.75 => [Value(21.11, 1.48), Value(20.16, 1.20)],
            Design::Ptpb13 { .. } => [Value(162.04, 11.68), Value(257.04, 19.79)],
            Design::Bf12 { .. } => [Value(86.6, 4.6), Lost],
            Design::Ppc1 => [Value(224.23, 21.07), Lost],
            Design::AdaptivePi31 => [Value(17.29, 0.93), Lost],
            _ => [NotReported, NotReported],
        }
    }
    /// The configurations of Table 1 (eight: (9) and (21) with `mu = 1` and `0.75`, \[13\], \[31\],
    /// \[12\], \[1\]) and Fig. 7 ((19)): nine in all.
    pub fn all() -> Vec<Design> {
        let (th, rej, rst) = (
            PForm::ThetaDot,
            BarrierPolicy::Reject,
            BarrierPolicy::RestartReference,
        );
        vec![
            Design::Law9 { mu: 1.0 },
            Design::Law9 { mu: 0.75 },
            Design::Law21 {
                mu: 1.0,
                p_form: th,
                policy: rej,
            },
            Design::Law21 {
                mu: 0.75,
                p_form: th,
                policy: rej,
            },
            Design::Ptpb13 { policy: rst },
            Design::AdaptivePi31,
            Design::Bf12 { policy: rej },
            Design::Ppc1,
            Design::Law19 { mu: 1.0 },
        ]
    }
}

/// A value of the paper's Table 1 (measured on robots).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    /// The overrides in order (a later one of the same name wins).
    pub fn entries(&self) -> &[(String, f64)] {
        &self.entries
    }
    /// `p` with every override applied, through the design's table of gains `knobs`; a name
    /// that is not in the table is refused, listing the table's names.
    fn applied<P>(&self, mut p: P, knobs: &[Knob<P>], design: &str) -> Result<P, ParamError> {
        for (k, v) in &self.entries {
            match knobs.iter().find(|knob| knob.name == k) {
                Some(knob) => (knob.set)(&mut p, *v),
                None => {
                    let names: Vec<&str> = knobs.iter().map(|knob| knob.name).collect();
                    return Err(ParamError::new(
                        k.clone(),
                        v,
                        format!("a gain of {design}: one of {}", names.join(", ")),
                    ));
                }
            }
        }
        Ok(p)
    }
}

/// Receives the built controller (each design is a different type).
pub trait ControllerVisitor<T: Real> {
    /// What the visit returns.
    type Output;
    /// Called with the design's controller.
    fn visit<C: FeedbackController<T, 2>>(self, ctrl: &C) -> Self::Output;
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
    let (lower, upper) = (plant.box_lower(), plant.box_upper());
    match *design {
        Design::Law9 { mu } => {
            let p = gains.applied(leakage_params(mu), &leakage_knobs(), "law (9)")?;
            let law = leakage_law(model, LogisticBox::new(lower, upper)?, &p)?;
            Ok(visitor.visit(&law))
        }
        Design::Law19 { mu } => {
            let p = gains.applied(leakage_params(mu), &leakage_knobs(), "law (19)")?;
            let law = leakage_law(model, IdentityMap, &p)?;
            Ok(visitor.visit(&law))
        }
        Design::Law21 { mu, p_form, policy } => {
            let p = barrier_params(mu, p_form, policy);
            let p = gains.applied(p, &barrier_knobs(), "law (21)")?;
            let law = barrier_law(model, LogisticBox::new(lower, upper)?, &p)?;
            Ok(visitor.visit(&law))
        }
        Design::Bf12 { policy } => {
            let p = ObeidParams::<T, 2>::paper().with_policy(policy);
            let p = gains.applied(p, &obeid_knobs(), "barrier function [12]")?;
            let law = obeid_law(model, IdentityMap, &p)?;
            Ok(visitor.visit(&law))
        }
        Design::Ptpb13 { policy } => {
            let p = PtpbParams::<T>::paper().with_policy(policy);
            let p = gains.applied(p, &ptpb_knobs(), "PTPB [13]")?;
            let law = ptpb_law(model, IdentityMap, &p)?;
            Ok(visitor.visit(&law))
        }
        Design::Ppc1 => {
            let p = gains.applied(ppc_params(), &ppc_knobs(), "PPC [1]")?;
            let map = FunnelMap::over_box(lower, upper, &p.funnel)?;
            let law = ppc_law(model, map, &p.law)?;
            Ok(visitor.visit(&law))
        }
        Design::AdaptivePi31 => {
            let p = gains.applied(
                adaptive_pi_params(),
                &adaptive_pi_knobs(),
                "adaptive PI [31]",
            )?;
            let map = FunnelMap::over_box(lower, upper, &p.funnel)?;
            let law = adaptive_pi_law(model, map, &p.law)?;
            Ok(visitor.visit(&law))
        }
    }
}

struct Build;

impl<T: Real> ControllerVisitor<T> for Build {
    type Output = ();
    fn visit<C: FeedbackController<T, 2>>(self, _ctrl: &C) {}
}

/// Builds `design` on `plant` with `gains` and discards it: checks that every gain name is the
/// design's and every value is in range.
pub fn check_gains<T: Real>(
    design: &Design,
    plant: &FormationPlant<T>,
    gains: &GainOverrides,
) -> Result<(), ParamError> {
    with_controller(design, plant, gains, Build)
}

/// The gains `design` accepts, by name, with their defaults (the paper's values), in the order
/// [`with_controller`] lists them. Includes `mu` where the design has it. Read from the
/// design's table of gains; never fails (the `Result` is kept for callers).
pub fn gain_defaults(design: &Design) -> Result<Vec<(String, f64)>, ParamError> {
    Ok(match *design {
        Design::Law9 { mu } | Design::Law19 { mu } => {
            listed(&leakage_params::<f64>(mu), &leakage_knobs())
        }
        Design::Law21 { mu, p_form, policy } => {
            listed(&barrier_params::<f64>(mu, p_form, policy), &barrier_knobs())
        }
        Design::Bf12 { policy } => listed(
            &ObeidParams::<f64, 2>::paper().with_policy(policy),
            &obeid_knobs(),
        ),
        Design::Ptpb13 { policy } => listed(
            &PtpbParams::<f64>::paper().with_policy(policy),
            &ptpb_knobs(),
        ),
        Design::Ppc1 => listed(&ppc_params::<f64>(), &ppc_knobs()),
        Design::AdaptivePi31 => listed(&adaptive_pi_params::<f64>(), &adaptive_pi_knobs()),
    })
}

struct Simulate<'a, T: Real> {
    label: String,
    plant: &'a FormationPlant<T>,
    spec: &'a crate::RunSpec,
    recording: Recording,
}

impl<T: Real> ControllerVisitor<T> for Simulate<'_, T> {
    type Output = Result<crate::RunResult, ParamError>;
    fn visit<C: FeedbackController<T, 2>>(self, ctrl: &C) -> Self::Output {
        crate::run::simulate_recording(&self.label, ctrl, self.plant, self.spec, self.recording)
    }
}

/// The formation plant of `spec`: its [`plant`](crate::RunSpec::plant) override or the paper's
/// for its scenario, with `spec.actuator` as the actuator mode. The image box is enforced by
/// the simulator's monitor (after every integrator step, reported as a constraint violation
/// with the component and value) rather than by the plant's output.
pub fn formation_plant<T: Real>(spec: &crate::RunSpec) -> Result<FormationPlant<T>, ParamError> {
    let mut p = match &spec.plant {
        Some(p) => params_as::<T>(p),
        None => FormationParams::paper(spec.scenario, spec.actuator),
    };
    p.actuator.mode = spec.actuator;
    p.lose_outside_box = false;
    FormationPlant::new(p)
}

/// `p` in precision `T`.
fn params_as<T: Real>(p: &FormationParams<f64>) -> FormationParams<T> {
    let v = |x: &Vector2<f64>| Vector2::new(c::<T>(x[0]), c::<T>(x[1]));
    let (a, s, i) = (&p.actuator, &p.leader_start, &p.initial);
    FormationParams {
        camera: CameraParams {
            z_i: c(p.camera.z_i),
            pi_d: v(&p.camera.pi_d),
            delta1: v(&p.camera.delta1),
            delta2: v(&p.camera.delta2),
        },
        leader: match p.leader {
            LeaderProfile::Constant { b, w } => LeaderProfile::Constant { b: c(b), w: c(w) },
            LeaderProfile::Step {
                b0,
                w0,
                t_step,
                b1,
                w1,
            } => LeaderProfile::Step {
                b0: c(b0),
                w0: c(w0),
                t_step: c(t_step),
                b1: c(b1),
                w1: c(w1),
            },
        },
        actuator: ActuatorParams {
            mode: a.mode,
            tau: c(a.tau),
            delay: c(a.delay),
            beta: BetaProfile {
                mean: c(a.beta.mean),
                amplitude: c(a.beta.amplitude),
                omega: c(a.beta.omega),
            },
            limits: a.limits.as_ref().map(v),
        },
        leader_start: Pose::new(c(s.x), c(s.y), c(s.theta)),
        initial: RelativePose::new(c(i.x), c(i.y), c(i.theta)),
        lose_outside_box: p.lose_outside_box,
    }
}

/// Runs `design` on the formation plant of `spec` ([`formation_plant`]), after checking the
/// spec ([`crate::RunSpec::validate`]), keeping the trace ([`Recording::Trace`]).
pub fn run_design<T: Real>(
    design: &Design,
    gains: &GainOverrides,
    spec: &crate::RunSpec,
) -> Result<crate::RunResult, ParamError> {
    run_design_recording::<T>(design, gains, spec, Recording::Trace)
}

/// [`run_design`], keeping of the samples what `recording` says.
pub fn run_design_recording<T: Real>(
    design: &Design,
    gains: &GainOverrides,
    spec: &crate::RunSpec,
    recording: Recording,
) -> Result<crate::RunResult, ParamError> {
    spec.validate()?;
    let plant = formation_plant::<T>(spec)?;
    with_controller(
        design,
        &plant,
        gains,
        Simulate {
            label: design.label(),
            plant: &plant,
            spec,
            recording,
        },
    )?
}
