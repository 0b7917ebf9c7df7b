//! The file form of the plant types (their serde form, with unknown fields refused), read
//! into [`FormationParams`].

use crate::file_error::object;
use crate::scenario::RunSettings;
use asmc_plants::formation::{
    ActuatorMode, ActuatorParams, BetaProfile, CameraParams, FormationParams, LeaderProfile, Pose,
    RelativePose,
};
use nalgebra::Vector2;
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioText {
    name: String,
    #[serde(deserialize_with = "object")]
    plant: PlantText,
    #[serde(deserialize_with = "object")]
    run: RunSettings,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlantText {
    #[serde(deserialize_with = "object")]
    camera: CameraText,
    leader: LeaderText,
    #[serde(deserialize_with = "object")]
    actuator: ActuatorText,
    #[serde(deserialize_with = "object")]
    leader_start: PoseText,
    #[serde(deserialize_with = "object")]
    initial: PoseText,
    lose_outside_box: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraText {
    z_i: f64,
    pi_d: Pair,
    delta1: Pair,
    delta2: Pair,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
enum LeaderText {
    Constant {
        b: f64,
        w: f64,
    },
    Step {
        b0: f64,
        w0: f64,
        t_step: f64,
        b1: f64,
        w1: f64,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ActuatorText {
    mode: ActuatorMode,
    tau: f64,
    delay: f64,
    #[serde(deserialize_with = "object")]
    beta: BetaText,
    #[serde(default)]
    limits: Option<Pair>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BetaText {
    mean: f64,
    amplitude: f64,
    omega: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseText {
    x: f64,
    y: f64,
    theta: f64,
}

/// Two numbers `[a, b]`; any other array or value is named as "an array of 2 numbers"
/// (serde's arrays name a wrong length only when it is too short).
struct Pair([f64; 2]);

impl<'de> Deserialize<'de> for Pair {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Two;
        impl<'de> serde::de::Visitor<'de> for Two {
            type Value = Pair;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("an array of 2 numbers")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Pair, A::Error> {
                let mut v = Vec::with_capacity(2);
                while let Some(x) = seq.next_element::<f64>()? {
                    v.push(x);
                }
                <[f64; 2]>::try_from(v.as_slice())
                    .map(Pair)
                    .map_err(|_| serde::de::Error::invalid_length(v.len(), &self))
            }
        }
        d.deserialize_seq(Two)
    }
}

fn v2(p: Pair) -> Vector2<f64> {
    Vector2::new(p.0[0], p.0[1])
}

impl From<ScenarioText> for crate::scenario::ScenarioFile {
    fn from(f: ScenarioText) -> Self {
        let p = f.plant;
        let (cam, act, s, i) = (p.camera, p.actuator, p.leader_start, p.initial);
        let plant = FormationParams {
            camera: CameraParams {
                z_i: cam.z_i,
                pi_d: v2(cam.pi_d),
                delta1: v2(cam.delta1),
                delta2: v2(cam.delta2),
            },
            leader: match p.leader {
                LeaderText::Constant { b, w } => LeaderProfile::Constant { b, w },
                LeaderText::Step {
                    b0,
                    w0,
                    t_step,
                    b1,
                    w1,
                } => LeaderProfile::Step {
                    b0,
                    w0,
                    t_step,
                    b1,
                    w1,
                },
            },
            actuator: ActuatorParams {
                mode: act.mode,
                tau: act.tau,
                delay: act.delay,
                beta: BetaProfile {
                    mean: act.beta.mean,
                    amplitude: act.beta.amplitude,
                    omega: act.beta.omega,
                },
                limits: act.limits.map(v2),
            },
            leader_start: Pose::new(s.x, s.y, s.theta),
            initial: RelativePose::new(i.x, i.y, i.theta),
            lose_outside_box: p.lose_outside_box,
        };
        Self {
            name: f.name,
            plant,
            run: f.run,
        }
    }
}

/// A gains file: an object keyed by design, each an object of gain names and numbers.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GainsText {
    law9: Option<Gains>,
    law19: Option<Gains>,
    law21: Option<Gains>,
    bf12: Option<Gains>,
    ptpb13: Option<Gains>,
    ppc1: Option<Gains>,
    api31: Option<Gains>,
}

type Gains = std::collections::BTreeMap<String, f64>;

impl From<GainsText> for crate::scenario::GainsFile {
    fn from(g: GainsText) -> Self {
        let keyed = [
            ("law9", g.law9),
            ("law19", g.law19),
            ("law21", g.law21),
            ("bf12", g.bf12),
            ("ptpb13", g.ptpb13),
            ("ppc1", g.ppc1),
            ("api31", g.api31),
        ];
        let designs = keyed
            .into_iter()
            .filter_map(|(k, gains)| Some((k.to_string(), gains?)))
            .collect();
        Self { designs }
    }
}
