//! The sampled loop's exact-flow hold path (`Integrator::ExactFlow`) against a reference loop
//! written here from the documented semantics alone (`asmc_core::sim`'s module docs): at each
//! sample instant `t_k = k / fs` the plant's checked output, the sensor's measurement (the one
//! taken at `t0` for sample 0), one forward-Euler controller step, the observation; then the
//! command latched and the hold moved by the plant's closed-form flow, split at plant events,
//! the output checked at each piece's end. Over random formation plants in the `gain` mode
//! (constant and stepping leaders, a step on or off the grid, random `beta`, monitors that some
//! runs leave, the output lost outside the image or not), random rates, lengths and noise
//! seeds, every observation (time, whole plant state, output, measurement, the whole
//! evaluation) agrees bit for bit, and so do the sample and flow counts and how the run ended
//! (a stop inside a hold located in that hold to the event tolerance, at a state that fails
//! the check).

use asmc_constraints::LogisticBox;
use asmc_core::sim::{BoxMonitor, Integrator, Sample, SampledConfig, SampledSimulator, Stop};
use asmc_core::{leakage_law, FeedbackController, LeakageLawParams, Plant, Sensor, StateSpace};
use asmc_plants::{
    ActuatorMode, BetaProfile, FormationParams, FormationPlant, FormationState, GaussianSensor,
    LeaderProfile, Scenario,
};
use nalgebra::Vector2;
use proptest::prelude::*;

/// One observation, every part as its `Debug` text (which tells every two `f64`s apart but
/// NaNs and distinguishes `-0.0`).
type Row = String;

fn row<PS: core::fmt::Debug, CS: core::fmt::Debug>(
    t: f64,
    plant: &PS,
    x: &Vector2<f64>,
    measured: &Vector2<f64>,
    eval: &asmc_core::Evaluation<f64, 2, CS>,
) -> Row {
    format!(
        "t={:?} plant={:?} x={:?} measured={:?} eval={:?}",
        t.to_bits(),
        plant,
        x,
        measured,
        eval
    )
}

/// The check the loop makes at an output instant: a finite state, the plant's output, the
/// monitor's box.
fn checked(
    plant: &FormationPlant<f64>,
    monitor: &BoxMonitor<f64, 2>,
    t: f64,
    s: &FormationState<f64>,
) -> Result<Vector2<f64>, Stop> {
    if !s.is_finite() {
        return Err(Stop::NonFinite {
            t,
            what: "plant state",
        });
    }
    let x = plant.output(t, s).map_err(|e| Stop::OutputLost {
        t,
        reason: e.reason,
    })?;
    match monitor.violation(t, &x) {
        Some(stop) => Err(stop),
        None => Ok(x),
    }
}

/// How the reference run ended.
#[derive(Debug)]
enum End {
    /// At the last sample.
    Completed,
    /// The check failed at `t0`.
    AtStart(Stop),
    /// The controller refused sample `k`'s measurement.
    Controller(asmc_core::ControlError),
    /// The check failed at the end `t1` of the piece `[t0, t1]` of a hold, which started from
    /// `start`.
    InHold {
        t0: f64,
        t1: f64,
        start: Box<FormationState<f64>>,
    },
}

struct Reference {
    rows: Vec<Row>,
    flows: usize,
    end: End,
}

/// The reference loop over samples `0..=last`.
fn reference<C: FeedbackController<f64, 2>>(
    plant: &FormationPlant<f64>,
    ctrl: &C,
    monitor: &BoxMonitor<f64, 2>,
    mut sensor: GaussianSensor<f64, 2>,
    fs: f64,
    last: usize,
) -> Reference
where
    C::State: core::fmt::Debug,
{
    let dt = 1.0 / fs;
    let mut rows = Vec::new();
    let mut flows = 0;
    let mut ps = plant.initial_state();
    let done = |rows, flows, end| Reference { rows, flows, end };
    let x0 = match checked(plant, monitor, 0.0, &ps) {
        Ok(x) => x,
        Err(stop) => return done(rows, flows, End::AtStart(stop)),
    };
    let m0 = sensor.measure(0.0, &x0);
    let mut cs = match ctrl.initial_state(0.0, &m0) {
        Ok(cs) => cs,
        Err(e) => return done(rows, flows, End::Controller(e)),
    };
    for k in 0..=last {
        let t = 0.0 + dt * k as f64;
        let x = checked(plant, monitor, t, &ps).expect("checked at the end of the hold");
        let meas = if k == 0 { m0 } else { sensor.measure(t, &x) };
        let (ev, next) = match ctrl.step(t, &meas, &cs, dt) {
            Ok(r) => r,
            Err(e) => return done(rows, flows, End::Controller(e)),
        };
        rows.push(row(t, &ps, &x, &meas, &ev));
        if k == last {
            break;
        }
        let t_next = 0.0 + dt * (k + 1) as f64;
        plant.latch_command(t, &mut ps, &ev.u);
        let mut ta = t;
        loop {
            let event = plant
                .next_event(ta, &ps)
                .filter(|&te| te > ta && te < t_next);
            let tb = event.unwrap_or(t_next);
            if tb > ta {
                let start = Box::new(ps);
                plant
                    .exact_flow(ta, tb, &mut ps)
                    .expect("the gain mode's flow");
                flows += 1;
                if checked(plant, monitor, tb, &ps).is_err() {
                    let end = End::InHold {
                        t0: ta,
                        t1: tb,
                        start,
                    };
                    return done(rows, flows, end);
                }
            }
            match event {
                Some(te) => ps = plant.on_event(te, &ps),
                None => break,
            }
            ta = tb;
        }
        cs = next;
    }
    done(rows, flows, End::Completed)
}

fn beta() -> impl Strategy<Value = BetaProfile<f64>> {
    (
        0.3..1.5f64,
        0.0..0.9f64,
        prop_oneof![Just(0.0), 0.01..3.0f64],
    )
        .prop_map(|(mean, a, omega)| BetaProfile {
            mean,
            amplitude: a * mean,
            omega,
        })
}

/// A leader phase's `(b, w)`: the paper's, or nearby.
fn phase() -> impl Strategy<Value = (f64, f64)> {
    prop_oneof![Just((0.1, 0.07)), (0.05..0.2f64, -0.15..0.15f64)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn the_exact_hold_path_is_the_reference_loop_bit_for_bit(
        (b0, w0) in phase(),
        (b1, w1) in phase(),
        stepping in any::<bool>(),
        step_on_grid in any::<bool>(),
        step_frac in 0.05..0.95f64,
        beta in beta(),
        fs in 13.0..60.0f64,
        samples in 1usize..240,
        seed in any::<u64>(),
        noise in prop_oneof![Just(0.0), 1e-4..3e-3f64, 0.02..0.1f64],
        tight in prop_oneof![Just(None), (0.01..1.0f64).prop_map(Some)],
        lose_outside_box in any::<bool>(),
    ) {
        let dt = 1.0 / fs;
        let t_end = dt * samples as f64;
        let mut p = FormationParams::paper(Scenario::Constant, ActuatorMode::Gain);
        p.leader = if stepping {
            let t_step = if step_on_grid {
                dt * ((step_frac * samples as f64).floor().max(1.0))
            } else {
                step_frac * t_end
            };
            LeaderProfile::Step { b0, w0, t_step, b1, w1 }
        } else {
            LeaderProfile::Constant { b: b0, w: w0 }
        };
        p.actuator.beta = beta;
        p.lose_outside_box = lose_outside_box;
        let plant = FormationPlant::new(p).unwrap();
        let (lo, hi) = (plant.box_lower(), plant.box_upper());
        // The image box, or a box around the start that the transient may leave.
        let x0 = plant.output(0.0, &plant.initial_state()).unwrap();
        let monitor = match tight {
            None => BoxMonitor::new(lo, hi),
            Some(a) => BoxMonitor::new(x0 + (lo - x0) * a, x0 + (hi - x0) * a),
        }
        .unwrap();
        let law = leakage_law(
            plant.model(),
            LogisticBox::new(lo, hi).unwrap(),
            &LeakageLawParams::paper(),
        )
        .unwrap();
        let sensor = GaussianSensor::isotropic(noise, seed).unwrap();

        let mut cfg = SampledConfig::new(t_end, fs).unwrap();
        cfg.integrator = Integrator::ExactFlow;
        cfg.monitor = Some(monitor);
        let mut rows = Vec::new();
        let record = |s: &Sample<'_, f64, 2, FormationState<f64>, _>| {
            rows.push(row(s.t, s.plant, &s.x, &s.measured, s.eval));
        };
        let mut sim = SampledSimulator::new(
            &plant, &law, sensor.clone(), record, plant.initial_state(), &cfg,
        )
        .unwrap();
        let out = sim.finish();
        let stopped_state = *sim.plant_state();
        drop(sim);

        let r = reference(&plant, &law, &monitor, sensor, fs, samples);
        prop_assert_eq!(rows.len(), r.rows.len(), "observations; run ended {:?}", out.stop);
        for (k, (a, b)) in rows.iter().zip(&r.rows).enumerate() {
            prop_assert_eq!(a, b, "sample {}", k);
        }
        prop_assert_eq!(out.samples, r.rows.len());
        prop_assert_eq!(out.steps.accepted, r.flows);
        prop_assert_eq!(out.steps.rejected, 0);
        match r.end {
            End::Completed => {
                prop_assert_eq!(out.stop, Stop::Completed);
                prop_assert_eq!(out.t_end, t_end);
            }
            End::AtStart(stop) => prop_assert_eq!(out.stop, stop),
            End::Controller(e) => prop_assert_eq!(out.stop, Stop::Controller(e)),
            End::InHold { t0, t1, start } => {
                prop_assert!(
                    matches!(
                        out.stop,
                        Stop::ConstraintViolated { .. } | Stop::OutputLost { .. } | Stop::NonFinite { .. }
                    ),
                    "{:?}",
                    out.stop
                );
                prop_assert!(out.t_end > t0 && out.t_end <= t1, "{} in ({}, {}]", out.t_end, t0, t1);
                prop_assert!(checked(&plant, &monitor, out.t_end, &stopped_state).is_err());
                // Located: the flow from the piece's start passes the check one event
                // tolerance before the stop.
                let before = (out.t_end - 1.01 * cfg.event_tolerance).max(t0);
                let mut s = *start;
                plant.exact_flow(t0, before, &mut s).unwrap();
                prop_assert!(
                    checked(&plant, &monitor, before, &s).is_ok(),
                    "not located: {} in ({}, {}]",
                    out.t_end,
                    t0,
                    t1
                );
            }
        }
    }
}
