//! Scenario and gains files: a run's plant and settings, and the designs' gains, as JSON a
//! user can edit to run a variant without recompiling.
//!
//! The built-in scenarios `constant` and `varying` are the files `examples/scenarios/*.json`
//! (compiled in with `include_str!` and parsed like any other file), and the paper's gains
//! are `examples/gains/paper.json`.
//!
//! A scenario file holds a name, the plant ([`FormationParams`] in its serde form: camera,
//! leader profile, actuator, initial poses) and the run settings ([`RunSettings`]):
//!
//! ```json
//! {
//!   "name": "constant",
//!   "plant": {
//!     "camera": { "z_i": 0.25, "pi_d": [-0.016, 0.17], "delta1": [-0.38, -0.47], "delta2": [0.4, 0.11] },
//!     "leader": { "Constant": { "b": 0.1, "w": 0.07 } },
//!     "actuator": { "mode": "Lag", "tau": 0.15, "delay": 0.05,
//!                   "beta": { "mean": 0.75, "amplitude": 0.25, "omega": 0.3 }, "limits": null },
//!     "leader_start": { "x": 0.0, "y": 0.0, "theta": 0.0 },
//!     "initial": { "x": 1.2, "y": 0.2, "theta": 0.0 },
//!     "lose_outside_box": true
//!   },
//!   "run": { "t_end": 120.0, "fs": 30.0, "window": 20.0, "noise": true, "noise_std": 0.000819000819000819 }
//! }
//! ```
//!
//! `leader` is `{"Constant": {"b", "w"}}` or `{"Step": {"b0", "w0", "t_step", "b1", "w1"}}`;
//! `actuator.mode` is `Lag`, `Gain` or `LagBeta` (a program's `--actuator` replaces it);
//! `actuator.limits` is `null` or `[b_max, w_max]` and may be left out. With
//! `lose_outside_box: true` the file is rejected unless the initial image point is inside the
//! box; the runs themselves always stop when the image error leaves the box (the simulator's
//! monitor).
//!
//! A gains file maps design keys ([`DESIGN_KEYS`]) to objects of gain names (the names of
//! [`GainOverrides`], see [`gain_defaults`]) and values; designs and gains left out keep the
//! paper's values:
//!
//! ```json
//! { "law9": { "rho": 100.0 }, "ptpb13": { "Tc": 2.0 } }
//! ```
//!
//! `mu` selects a configuration (`--mu`, Table 1's two rows of (9) and (21)), so the shipped
//! file leaves it out; given in a gains file it overrides every configuration of that design.
//!
//! Every error names the field by its JSON path (`plant.actuator.tau`, `law9.eta`), the value
//! and the rule ([`FileError::Field`]); malformed JSON reports serde_json's line and column
//! ([`FileError::Json`]). Unknown fields are rejected.

use crate::designs::{check_gains, gain_defaults};
use crate::{Design, GainOverrides, RunSpec};
use asmc_core::PForm;
use asmc_plants::formation::{
    ActuatorMode, FormationParams, FormationPlant, LeaderProfile, Scenario,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The shipped `constant` scenario file.
pub const CONSTANT_JSON: &str = include_str!("../scenarios/constant.json");
/// The shipped `varying` scenario file.
pub const VARYING_JSON: &str = include_str!("../scenarios/varying.json");
/// The shipped gains file: the paper's gains.
pub const PAPER_GAINS_JSON: &str = include_str!("../gains/paper.json");

/// The built-in scenarios by name, in Table 1's order.
pub const BUILTIN: [(&str, &str); 2] = [("constant", CONSTANT_JSON), ("varying", VARYING_JSON)];

/// The keys of a gains file, one per design family.
pub const DESIGN_KEYS: [&str; 7] = ["law9", "law19", "law21", "bf12", "ptpb13", "ppc1", "api31"];

pub use crate::file_error::FileError;
use crate::file_error::{from_json, join};

fn read(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(|e| FileError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The run settings of a scenario file (the timing and noise of a [`RunSpec`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// Run length (s), `> 0`.
    pub t_end: f64,
    /// Controller rate (Hz), `> 0`.
    pub fs: f64,
    /// Metrics window at the end of the run (s), `0 < window < t_end`.
    pub window: f64,
    /// Measurement noise on or off.
    pub noise: bool,
    /// Noise standard deviation on each normalised image coordinate, `>= 0`.
    pub noise_std: f64,
}

impl RunSettings {
    /// The settings of `spec`.
    pub fn of(spec: &RunSpec) -> Self {
        Self {
            t_end: spec.t_end,
            fs: spec.fs,
            window: spec.window,
            noise: spec.noise,
            noise_std: spec.noise_std,
        }
    }
}

/// A scenario: a name, the plant and the run settings, as read from a scenario file (unknown
/// fields are refused).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "crate::scenario_text::ScenarioText")]
pub struct ScenarioFile {
    /// Label in outputs (Table 1's "leader" column, figure names).
    pub name: String,
    /// The formation plant.
    pub plant: FormationParams<f64>,
    /// Timing and noise.
    pub run: RunSettings,
}

impl ScenarioFile {
    /// The built-in scenario: the shipped file, parsed.
    pub fn builtin(s: Scenario) -> Self {
        Self::named(s.name()).expect("the shipped scenario files are valid (tests/scenario.rs)")
    }

    /// The built-in scenario called `name` (`constant` or `varying`), parsed from its file.
    pub fn named(name: &str) -> Result<Self, FileError> {
        match BUILTIN.iter().find(|(n, _)| *n == name) {
            Some((_, json)) => Self::parse(json),
            None => Err(FileError::field(
                "scenario",
                format!("\"{name}\""),
                format!(
                    "a built-in scenario: one of {}",
                    BUILTIN.map(|(n, _)| n).join(", ")
                ),
            )),
        }
    }

    /// Reads and checks the scenario file at `path`.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, FileError> {
        Self::parse(&read(path.as_ref())?)
    }

    /// Parses and checks a scenario file's text: JSON syntax, the fields (unknown, missing or
    /// mistyped ones, by JSON path), then the values ([`Self::validate`]).
    pub fn parse(json: &str) -> Result<Self, FileError> {
        let file: Self = from_json(json, "with name, plant and run")?;
        file.validate()?;
        Ok(file)
    }

    /// Checks the values with the plant's own validators ([`FormationPlant::new`]) and the
    /// run's ([`RunSpec::validate`]), naming each field by its JSON path.
    pub fn validate(&self) -> Result<(), FileError> {
        let p = &self.plant;
        p.camera
            .validate()
            .map_err(|e| FileError::param(format!("plant.camera.{}", e.name), e))?;
        p.leader
            .validate()
            .map_err(|e| FileError::param(leader_path(&e.name), e))?;
        p.actuator
            .validate()
            .map_err(|e| FileError::param(actuator_path(&e.name), e))?;
        FormationPlant::new(*p).map_err(|e| FileError::param(plant_path(&e.name), e))?;
        self.spec(1)
            .validate()
            .map_err(|e| FileError::param(format!("run.{}", e.name), e))?;
        Ok(())
    }

    /// The run of this scenario with noise seed `seed` (the plant as an override, its actuator
    /// mode as `actuator`).
    pub fn spec(&self, seed: u64) -> RunSpec {
        RunSpec {
            scenario: match self.plant.leader {
                LeaderProfile::Constant { .. } => Scenario::Constant,
                LeaderProfile::Step { .. } => Scenario::Varying,
            },
            actuator: self.plant.actuator.mode,
            noise: self.run.noise,
            seed,
            t_end: self.run.t_end,
            fs: self.run.fs,
            window: self.run.window,
            noise_std: self.run.noise_std,
            plant: Some(self.plant),
            steps_per_hold: None,
            integrator: crate::run::HoldIntegrator::Rk4,
        }
    }

    /// The same scenario with actuator mode `mode`.
    pub fn with_actuator(mut self, mode: ActuatorMode) -> Self {
        self.plant.actuator.mode = mode;
        self
    }

    /// The same scenario with the drive's velocity limits `|b| <= b_max`, `|w| <= w_max`.
    pub fn with_limits(mut self, b_max: f64, w_max: f64) -> Self {
        self.plant.actuator = self.plant.actuator.with_limits(b_max, w_max);
        self
    }

    /// The built-in scenario this one equals apart from its name, actuator mode and velocity
    /// limits (the robots had limits the paper does not state): the paper's experiment, whose
    /// Table 1 values apply.
    pub fn paper_scenario(&self) -> Option<Scenario> {
        [Scenario::Constant, Scenario::Varying]
            .into_iter()
            .find(|&s| {
                let mut b = Self::builtin(s).with_actuator(self.plant.actuator.mode);
                b.plant.actuator.limits = self.plant.actuator.limits;
                b.plant == self.plant && b.run == self.run
            })
    }

    /// The image box `(delta1, delta2)` on `x = pi - pi_d`.
    pub fn image_box(&self) -> ([f64; 2], [f64; 2]) {
        image_box(&self.spec(1))
    }
}

/// The image box `(delta1, delta2)` of `spec`'s plant.
pub fn image_box(spec: &RunSpec) -> ([f64; 2], [f64; 2]) {
    let cam = match &spec.plant {
        Some(p) => p.camera,
        None => FormationParams::<f64>::paper(spec.scenario, spec.actuator).camera,
    };
    (
        [cam.delta1[0], cam.delta1[1]],
        [cam.delta2[0], cam.delta2[1]],
    )
}

/// The JSON path of a leader-profile parameter named as [`LeaderProfile::validate`] names it.
fn leader_path(name: &str) -> String {
    let field = match name {
        "b_i" => "Constant.b",
        "w_i" => "Constant.w",
        "b_i (before the step)" => "Step.b0",
        "w_i (before the step)" => "Step.w0",
        "t_step" => "Step.t_step",
        "b_i (after the step)" => "Step.b1",
        "w_i (after the step)" => "Step.w1",
        other => return format!("plant.leader ({other})"),
    };
    format!("plant.leader.{field}")
}

/// The JSON path of an actuator parameter named as [`ActuatorParams::validate`](asmc_plants::formation::ActuatorParams::validate) names it.
fn actuator_path(name: &str) -> String {
    const P: &str = "plant.actuator.";
    if name.contains("beta.") {
        // `beta.omega`, or a rule on several fields such as `beta.mean - |beta.amplitude|`.
        name.replace("beta.", &format!("{P}beta."))
    } else {
        // `tau`, `delay`, `limits[0] (b_max)`.
        format!("{P}{}", name.split(' ').next().unwrap_or(name))
    }
}

/// The JSON path of a plant parameter named as [`FormationParams::validate`] names it.
fn plant_path(name: &str) -> String {
    match name {
        "x_ij(0)" => "plant.initial.x".into(),
        "y_ij(0)" => "plant.initial.y".into(),
        "theta_ij(0)" => "plant.initial.theta".into(),
        n if n.starts_with("x(0)[") => format!("plant.initial (which gives {n})"),
        n => format!("plant.{n}"),
    }
}

/// The gains file key of `design`.
pub fn design_key(design: &Design) -> &'static str {
    match design {
        Design::Law9 { .. } => "law9",
        Design::Law19 { .. } => "law19",
        Design::Law21 { .. } => "law21",
        Design::Bf12 { .. } => "bf12",
        Design::Ptpb13 { .. } => "ptpb13",
        Design::Ppc1 => "ppc1",
        Design::AdaptivePi31 => "api31",
    }
}

/// The design of a gains-file key with its defaults (`mu = 1`, the generator's `thetadot`
/// form, each design's default barrier policy).
pub fn design_of_key(key: &str) -> Option<Design> {
    let law = match key {
        "law9" => "9",
        "law19" => "19",
        "law21" => "21",
        "bf12" | "ptpb13" | "ppc1" | "api31" => key,
        _ => return None,
    };
    Design::parse(law, 1.0, PForm::ThetaDot, None).ok()
}

/// The gains of the designs, by design key and gain name (read from an object keyed by design,
/// unknown keys refused; written as that object).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[serde(transparent)]
pub struct GainsFile {
    /// Design key ([`DESIGN_KEYS`]) to gain name to value.
    pub designs: BTreeMap<String, BTreeMap<String, f64>>,
}

impl<'de> Deserialize<'de> for GainsFile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        crate::scenario_text::GainsText::deserialize(d).map(Self::from)
    }
}

impl GainsFile {
    /// The shipped file: the paper's gains.
    pub fn paper() -> Self {
        Self::parse(PAPER_GAINS_JSON).expect("the shipped gains file is valid (tests/scenario.rs)")
    }

    /// Reads and checks the gains file at `path`.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, FileError> {
        Self::parse(&read(path.as_ref())?)
    }

    /// Parses and checks a gains file's text: JSON syntax, design keys, numbers (by JSON
    /// path), then every design's gains by building the design with them ([`Self::validate`]).
    pub fn parse(json: &str) -> Result<Self, FileError> {
        let keys = DESIGN_KEYS.join(", ");
        let file: Self = from_json(json, &format!("keyed by design: {keys}"))?;
        file.validate()?;
        Ok(file)
    }

    /// Builds every design of the file with its gains on the paper's plant: every name must be
    /// a gain of the design and every value in its range.
    pub fn validate(&self) -> Result<(), FileError> {
        let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
        for key in self.designs.keys() {
            let design = design_of_key(key).ok_or_else(|| {
                FileError::field(
                    key.as_str(),
                    "{…}",
                    format!("a design key: one of {}", DESIGN_KEYS.join(", ")),
                )
            })?;
            check_gains(&design, &plant, &self.overrides(&design))
                .map_err(|e| FileError::param(join(key, &e.name), e))?;
        }
        Ok(())
    }

    /// The overrides this file gives `design` (none if its key is absent).
    pub fn overrides(&self, design: &Design) -> GainOverrides {
        let mut g = GainOverrides::default();
        if let Some(gains) = self.designs.get(design_key(design)) {
            for (name, v) in gains {
                g.set(name, *v);
            }
        }
        g
    }

    /// The file's overrides for `design` followed by `extra` (e.g. `--gain` options), which
    /// win over the file's.
    pub fn overrides_then(&self, design: &Design, extra: &GainOverrides) -> GainOverrides {
        let mut g = self.overrides(design);
        for (name, v) in extra.entries() {
            g.set(name, *v);
        }
        g
    }

    /// The paper's gains of every design, generated from the code's defaults
    /// ([`gain_defaults`]) without `mu`: what `examples/gains/paper.json` holds.
    pub fn defaults() -> Self {
        let designs = DESIGN_KEYS
            .iter()
            .map(|k| {
                let d = design_of_key(k).expect("every key names a design");
                let gains = gain_defaults(&d)
                    .expect("the paper's gains are valid")
                    .into_iter()
                    .filter(|(n, _)| n != "mu")
                    .collect();
                (k.to_string(), gains)
            })
            .collect();
        Self { designs }
    }
}

/// A file-name-safe form of a label: ASCII letters and digits kept, runs of anything else
/// turned into one `_`.
pub fn slug(label: &str) -> String {
    let mut s = String::new();
    for ch in label.chars() {
        if ch.is_ascii_alphanumeric() {
            s.push(ch.to_ascii_lowercase());
        } else if !s.is_empty() && !s.ends_with('_') {
            s.push('_');
        }
    }
    s.trim_end_matches('_').to_string()
}

/// The figure file stem of a run: design label, scenario name and seed, e.g.
/// `9_mu_1_constant_seed1` for `(9) mu=1` on `constant` with seed 1.
pub fn figure_stem(design_label: &str, scenario: &str, seed: u64) -> String {
    format!("{}_{}_seed{seed}", slug(design_label), slug(scenario))
}
