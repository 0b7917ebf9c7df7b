//! The hostile-input suite of the plants (issue 9, item 6): `FormationPlant::new` with one
//! hostile field, `FormationModel::new` (and its `Deserialize`), the plant's derivative,
//! command and output at hostile states, and law (9) over the formation model at hostile
//! measurements (the regressor is singular at `v -> 0`), each call under `catch_unwind`.
//! Asserted: no panic; a plant accepted only with finite parameters; an output `Ok` only
//! finite and inside the box; a derivative from moderate finite input finite; no `Ok` with a
//! non-finite command. `ASMC_HOSTILE_CASES=N` scales the cases.

#[path = "../../asmc-core/tests/hostile_common/mod.rs"]
mod hostile_common;

use asmc_constraints::LogisticBox;
use asmc_core::{leakage_law, FeedbackController, LeakageLawParams, Plant, StateSpace};
use asmc_plants::formation::{ActuatorMode, FormationParams, LeaderProfile, Scenario};
use asmc_plants::{FormationModel, FormationPlant};
use hostile_common::{all_finite, hostile, near_box, property, Tally, Verdict};
use nalgebra::Vector2;
use proptest::prelude::*;

/// The paper's parameters with field `field` set to `x`.
fn params_with(field: usize, x: f64, mode: ActuatorMode) -> FormationParams<f64> {
    let mut p = FormationParams::paper(Scenario::Varying, mode);
    match field {
        0 => p.camera.z_i = x,
        1 => p.camera.pi_d[0] = x,
        2 => p.camera.pi_d[1] = x,
        3 => p.camera.delta1[0] = x,
        4 => p.camera.delta2[1] = x,
        5 => {
            if let LeaderProfile::Step { b0, .. } = &mut p.leader {
                *b0 = x;
            }
        }
        6 => {
            if let LeaderProfile::Step { t_step, .. } = &mut p.leader {
                *t_step = x;
            }
        }
        7 => {
            if let LeaderProfile::Step { w1, .. } = &mut p.leader {
                *w1 = x;
            }
        }
        8 => p.actuator.tau = x,
        9 => p.actuator.delay = x,
        10 => p.actuator.beta.mean = x,
        11 => p.actuator.beta.amplitude = x,
        12 => p.actuator.beta.omega = x,
        13 => p.actuator.limits = Some(Vector2::new(x, 0.5)),
        14 => p.leader_start.x = x,
        15 => p.leader_start.theta = x,
        16 => p.initial.x = x,
        17 => p.initial.y = x,
        _ => p.initial.theta = x,
    }
    p
}

const MODES: [ActuatorMode; 3] = [ActuatorMode::Lag, ActuatorMode::Gain, ActuatorMode::LagBeta];

#[test]
fn formation_plants_are_refused_or_safe() {
    property(
        "formation plant",
        2000,
        (prop::collection::vec(hostile(), 8), 0usize..19, 0usize..3),
        |t, (v, field, mode)| {
            let what = || format!("field {field} = {}, mode {mode}, {v:?}", v[0]);
            let p = params_with(field, v[0], MODES[mode]);
            let mut made = None;
            t.call(what, || {
                let r = FormationPlant::new(p);
                made = r.as_ref().ok().copied();
                match r {
                    Err(_) => Verdict::Error,
                    Ok(_) if v[0].is_finite() => Verdict::Ok,
                    Ok(_) => Verdict::Bad(format!("accepted field {field} = {}", v[0])),
                }
            });
            let Some(plant) = made else { return };
            let s0 = plant.initial_state();
            t.call(what, || {
                let s = plant.apply_command(v[1], &s0, &Vector2::new(v[2], v[3]));
                let s = s.axpy(v[4], &plant.derivative(v[1], &s));
                Tally::judge(plant.output(v[5], &s), |x| {
                    let (lo, hi) = (plant.box_lower(), plant.box_upper());
                    let inside = (0..2).all(|k| x[k] > lo[k] && x[k] < hi[k]);
                    let ok = all_finite(x.iter()) && (inside || !p.lose_outside_box);
                    (!ok).then(|| format!("output {x:?}"))
                })
            });
            t.call(what, || {
                // Moderate finite parameters, command and time give a finite derivative (a
                // huge or tiny finite parameter, `beta.mean = 1e308` or `tau = 5e-324`, is
                // accepted and can overflow it: the simulator stops such a run with a typed
                // non-finite stop).
                let moderate = |x: f64| x.is_finite() && x.abs() <= 1e3;
                let moderate_param = |x: f64| x == 0.0 || (moderate(x) && x.abs() >= 1e-3);
                let s = plant.apply_command(0.0, &s0, &Vector2::new(v[2], v[3]));
                let d = plant.derivative(v[6], &s);
                if !(moderate_param(v[0]) && moderate(v[2]) && moderate(v[3]) && moderate(v[6])) {
                    return Verdict::Error;
                }
                if d.is_finite() {
                    Verdict::Ok
                } else {
                    Verdict::Bad(format!("derivative {d:?}"))
                }
            });
        },
    );
}

#[test]
fn law9_over_the_formation_model_is_refused_or_safe() {
    let bx = LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap();
    property(
        "formation model",
        2000,
        (
            prop::collection::vec(hostile(), 6),
            prop::collection::vec(near_box(), 2),
        ),
        |t, (v, x)| {
            let what = || format!("{v:?} at {x:?}");
            t.call(what, || {
                let r = FormationModel::new(v[0], Vector2::new(v[1], v[2]), v[3]);
                match r {
                    Err(_) => Verdict::Error,
                    Ok(_) if all_finite(&v[..4]) => Verdict::Ok,
                    Ok(m) => Verdict::Bad(format!("accepted {m:?}")),
                }
            });
            t.call(what, || {
                let json = serde_json::json!({"z_i": v[0], "pi_d": [v[1], v[2]], "beta_lo": v[3]});
                let by_serde = serde_json::from_value::<FormationModel<f64>>(json);
                let by_new = FormationModel::new(v[0], Vector2::new(v[1], v[2]), v[3]);
                match (by_serde, by_new) {
                    (Ok(a), Ok(b)) if a == b => Verdict::Ok,
                    (Err(_), _) => Verdict::Error,
                    (a, b) => Verdict::Bad(format!("serde {a:?} vs new {b:?}")),
                }
            });
            // The paper's model; x near pi_d[1] = -v_d makes v -> 0 and Phi singular.
            let law = leakage_law(FormationModel::paper(), bx, &LeakageLawParams::paper()).unwrap();
            let xm = Vector2::new(
                x[0],
                if v[4] > 1.0 {
                    -0.17 + v[5] * 1e-9
                } else {
                    x[1]
                },
            );
            let s0 = law.initial_state(0.0, &Vector2::new(0.1, -0.1)).unwrap();
            let s = s0.axpy(v[5], &s0);
            t.call(what, || {
                Tally::judge(law.step(0.0, &xm, &s, 1.0 / 30.0), |(ev, next)| {
                    let ok = all_finite(ev.u.iter())
                        && next.is_finite()
                        && law.check_state(0.0, next).is_ok();
                    (!ok).then(|| format!("u = {:?}, next {next:?}", ev.u))
                })
            });
        },
    );
}
