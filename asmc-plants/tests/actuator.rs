//! The follower's actuator: exact input delay (plant events), first-order lag, beta(t).

mod common;

use asmc_core::sim::{run_sampled, Integrator, SampledConfig, Stop};
use asmc_core::Plant;
use asmc_plants::{ActuatorMode, FormationParams, FormationPlant, FormationState, Scenario};
use common::{advance, advance_ignoring_events, dopri, StepCommand};
use nalgebra::Vector2;

const TAU: f64 = 0.15;
const DELAY: f64 = 0.05;

fn lag_closed_form(u: Vector2<f64>, t: f64, t_release: f64) -> Vector2<f64> {
    if t <= t_release {
        Vector2::zeros()
    } else {
        u * (1.0 - (-(t - t_release) / TAU).exp())
    }
}

#[test]
fn paper_actuator_values() {
    let p = FormationParams::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    assert_eq!(p.actuator.tau, TAU);
    assert_eq!(p.actuator.delay, DELAY);
    assert_eq!(p.actuator.beta.value(0.0), 0.75);
    assert_eq!(p.actuator.beta.min(), 0.5);
}

#[test]
fn command_takes_effect_exactly_after_the_delay() {
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    assert!(!plant.memoryless_input());
    let t0 = 0.3;
    let u = Vector2::new(0.2, -0.1);
    let s = advance(&plant, plant.initial_state(), 0.0, t0, &dopri());
    assert_eq!(s.velocity, Vector2::zeros());
    let s = plant.apply_command(t0, &s, &u);
    assert_eq!(plant.last_command(&s), u);
    assert_eq!(s.active, Vector2::zeros());
    assert_eq!(plant.next_event(t0, &s), Some(t0 + DELAY));
    // Up to the release the actuator has not moved at all.
    let before = advance(&plant, s, t0, t0 + DELAY, &dopri());
    assert_eq!(before.velocity, Vector2::zeros());
    assert_eq!(
        plant.command_in_effect(t0 + DELAY, &before),
        Vector2::zeros()
    );
    assert!(plant.command_in_effect(t0 + DELAY + 1e-12, &before) == u);
    // The event makes it active; nothing else is pending.
    let released = plant.on_event(t0 + DELAY, &before);
    assert_eq!(released.active, u);
    assert!(released.queue.is_empty());
    assert_eq!(plant.next_event(t0 + DELAY, &released), None);
}

#[test]
fn lag_response_matches_the_closed_form() {
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    let t0 = 0.3;
    let u = Vector2::new(0.2, -0.1);
    let s = plant.apply_command(t0, &plant.initial_state(), &u);
    for method in [
        dopri(),
        Integrator::Rk4 {
            max_step: 1.0 / 120.0,
        },
    ] {
        for k in 1..=40 {
            let t = t0 + 0.03 * k as f64;
            let got = advance(&plant, s, t0, t, &method).velocity;
            let want = lag_closed_form(u, t, t0 + DELAY);
            assert!(
                (got - want).amax() < 1e-8,
                "t = {t}: {got:?} vs {want:?} ({method:?})"
            );
        }
    }
}

#[test]
fn integrating_across_the_release_is_measurably_worse() {
    // Why the release is an event: RK4 steps straddling it lose accuracy.
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    let (t0, t1) = (0.3, 0.7);
    let u = Vector2::new(0.2, -0.1);
    let s = plant.apply_command(t0, &plant.initial_state(), &u);
    let rk = Integrator::Rk4 { max_step: 0.0199 };
    let want = lag_closed_form(u, t1, t0 + DELAY);
    let with = (advance(&plant, s, t0, t1, &rk).velocity - want).amax();
    let without = (advance_ignoring_events(&plant, s, t0, t1, &rk).velocity - want).amax();
    assert!(with < 1e-6, "{with}");
    assert!(without > 100.0 * with, "{without} vs {with}");
}

#[test]
fn successive_commands_are_released_in_order() {
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    let (u1, u2) = (Vector2::new(0.1, 0.0), Vector2::new(0.3, 0.2));
    let dt = 1.0 / 30.0;
    let s = plant.apply_command(0.0, &plant.initial_state(), &u1);
    let s = advance(&plant, s, 0.0, dt, &dopri());
    let s = plant.apply_command(dt, &s, &u2);
    assert_eq!(s.queue.len(), 2);
    assert_eq!(plant.next_event(dt, &s), Some(DELAY));
    assert_eq!(plant.next_event(DELAY, &s), Some(dt + DELAY));
    let mid = advance(&plant, s, dt, DELAY + 0.01, &dopri());
    assert_eq!(mid.active, u1);
    assert_eq!(plant.command_in_effect(dt + DELAY, &mid), u1);
    let late = advance(&plant, s, dt, dt + DELAY + 0.01, &dopri());
    assert_eq!(late.active, u2);
    assert!(late.queue.is_empty());
}

#[test]
fn overdue_releases_are_caught_up_when_a_command_is_applied() {
    // A release exactly at a hold boundary is not an interior event; the next apply_command
    // (at that boundary) must activate it before queueing the new command.
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    let u1 = Vector2::new(0.1, 0.05);
    let s = plant.apply_command(0.0, &plant.initial_state(), &u1);
    let s = advance(&plant, s, 0.0, DELAY, &dopri());
    assert_eq!(s.active, Vector2::zeros()); // release at the segment's end: not yet taken
    let s = plant.apply_command(DELAY, &s, &Vector2::new(0.0, 0.0));
    assert_eq!(s.active, u1);
    assert_eq!(s.queue.len(), 1);
}

#[test]
fn sampled_run_applies_the_delay_exactly() {
    // The real simulator path: 30 Hz sampled loop, step command from the sample at t = 1 s.
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    let ctrl = StepCommand {
        t_on: 0.99,
        u_on: Vector2::new(0.1, 0.05),
    };
    let mut rows: Vec<(f64, Vector2<f64>, Vector2<f64>)> = Vec::new();
    let mut obs = |s: &asmc_core::sim::Sample<'_, f64, 2, FormationState<f64>, ()>| {
        rows.push((s.t, s.plant.velocity, s.eval.u));
    };
    let cfg = SampledConfig::new(3.0, 30.0).unwrap();
    let out = run_sampled(
        &plant,
        &ctrl,
        &mut asmc_core::PerfectSensor,
        &mut obs,
        plant.initial_state(),
        &cfg,
    )
    .unwrap();
    assert_eq!(out.stop, Stop::Completed);
    let t_on = rows.iter().find(|r| r.2 != Vector2::zeros()).unwrap().0;
    assert!((t_on - 1.0).abs() < 1e-12);
    for (t, v, _) in &rows {
        let want = lag_closed_form(ctrl.u_on, *t, t_on + DELAY);
        assert!((v - want).amax() < 1e-7, "t = {t}: {v:?} vs {want:?}");
    }
    // The samples at 1.0 and 1.0333 precede the release at 1.05 and see exactly zero; the
    // one at 1.0667 sees the lag 1/60 s into its response.
    let at = |t: f64| rows.iter().find(|r| (r.0 - t).abs() < 1e-9).unwrap().1;
    assert_eq!(at(1.0 + 1.0 / 30.0), Vector2::zeros());
    let v = at(1.0 + 2.0 / 30.0);
    assert!((v[0] - 0.1 * (1.0 - (-(1.0 / 60.0) / TAU).exp())).abs() < 1e-9);
}

#[test]
fn lag_beta_scales_the_delayed_command_entering_the_lag() {
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::LagBeta);
    assert!(!plant.memoryless_input());
    let beta = plant.params().actuator.beta;
    let (m, a, w) = (beta.mean, beta.amplitude, beta.omega);
    let t0 = 10.0;
    let t1 = t0 + DELAY;
    let u = Vector2::new(0.2, 0.1);
    let s = plant.apply_command(t0, &plant.initial_state(), &u);
    // v(t) = int_t1^t e^{-(t-s)/tau}/tau beta(s) ds * u, in closed form.
    let k = 1.0 / TAU;
    let f = |t: f64, s: f64| {
        (-(t - s) * k).exp() * (k * (w * s).sin() - w * (w * s).cos()) / (k * k + w * w)
    };
    let closed = |t: f64| m * (1.0 - (-(t - t1) * k).exp()) + a * k * (f(t, t) - f(t, t1));
    for i in 1..=30 {
        let t = t0 + 0.1 * i as f64;
        let got = advance(&plant, s, t0, t, &dopri()).velocity;
        let want = u * if t > t1 { closed(t) } else { 0.0 };
        assert!((got - want).amax() < 1e-8, "t = {t}: {got:?} vs {want:?}");
    }
    // beta actually matters here: beta(10.5..13) is far from 1.
    assert!((closed(t0 + 3.0) - (1.0 - (-(3.0 - DELAY) * k).exp())).abs() > 0.05);
}

#[test]
fn gain_mode_has_no_lag_and_no_delay() {
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Gain);
    assert!(plant.memoryless_input());
    let beta = plant.params().actuator.beta;
    let t0 = 2.0;
    let u = Vector2::new(0.1, 0.2);
    let s = plant.apply_command(t0, &plant.initial_state(), &u);
    assert_eq!(plant.next_event(t0, &s), None);
    assert_eq!(plant.actual_velocity(t0, &s), u * beta.value(t0));
    assert_eq!(plant.beta(t0), 0.75 + 0.25 * (0.3f64 * 2.0).sin());
    // The follower's heading integrates w_cmd * beta(t) from t0 on.
    let t = 9.0;
    let end = advance(&plant, s, t0, t, &dopri());
    let (m, a, w) = (beta.mean, beta.amplitude, beta.omega);
    let int_beta = m * (t - t0) - a / w * ((w * t).cos() - (w * t0).cos());
    let th0 = s.follower.theta;
    assert!((end.follower.theta - th0 - u[1] * int_beta).abs() < 1e-9);
    assert_eq!(end.velocity, Vector2::zeros());
}

#[test]
fn lag_mode_has_unit_gain_and_zero_delay_is_memoryless() {
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    assert_eq!(plant.beta(7.0), 1.0);
    let mut p = FormationParams::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    p.actuator.delay = 0.0;
    let plant = FormationPlant::new(p).unwrap();
    assert!(plant.memoryless_input());
    let u = Vector2::new(0.2, 0.1);
    let s = plant.apply_command(1.0, &plant.initial_state(), &u);
    assert_eq!(s.active, u);
    assert!(s.queue.is_empty());
    let v = advance(&plant, s, 1.0, 1.3, &dopri()).velocity;
    assert!((v - lag_closed_form(u, 1.3, 1.0)).amax() < 1e-9);
}

#[test]
fn leader_step_is_an_event_and_is_taken_exactly() {
    let plant = FormationPlant::<f64>::paper(Scenario::Varying, ActuatorMode::Lag);
    let s0 = plant.initial_state();
    assert_eq!(plant.next_event(0.0, &s0), Some(39.0));
    assert_eq!(plant.leader_velocity(38.0, &s0), Vector2::new(0.1, 0.07));
    let rk = Integrator::Rk4 { max_step: 0.7 };
    let end = advance(&plant, s0, 0.0, 45.0, &rk);
    assert!(end.leader_stepped);
    assert_eq!(plant.leader_velocity(45.0, &end), Vector2::new(0.25, 0.17));
    let want = 0.07 * 39.0 + 0.17 * 6.0;
    assert!((end.leader.theta - want).abs() < 1e-12);
    // Leader position on its two circular arcs (radius b/w, centre at (0, b0/w0)).
    let (r0, r1) = (0.1 / 0.07, 0.25 / 0.17);
    let th_s: f64 = 0.07 * 39.0;
    let (xs, ys) = (r0 * th_s.sin(), r0 * (1.0 - th_s.cos()));
    let xe = xs + r1 * (want.sin() - th_s.sin());
    let ye = ys - r1 * (want.cos() - th_s.cos());
    let err = ((end.leader.x - xe).powi(2) + (end.leader.y - ye).powi(2)).sqrt();
    assert!(err < 1e-6, "{err}");
    // Straddling the step with the same steps is visibly worse.
    let bad = advance_ignoring_events(&plant, s0, 0.0, 45.0, &rk);
    let err_bad = ((bad.leader.x - xe).powi(2) + (bad.leader.y - ye).powi(2)).sqrt();
    assert!(err_bad > 100.0 * err, "{err_bad} vs {err}");
}

#[test]
fn leader_step_is_exact_in_a_sampled_run() {
    // 39 s is a sample instant at 30 Hz: the step is caught up by apply_command there.
    let plant = FormationPlant::<f64>::paper(Scenario::Varying, ActuatorMode::Lag);
    let ctrl = StepCommand {
        t_on: 0.0,
        u_on: Vector2::new(0.1, 0.07),
    };
    let mut worst: f64 = 0.0;
    let mut n = 0;
    let mut obs = |s: &asmc_core::sim::Sample<'_, f64, 2, FormationState<f64>, ()>| {
        let t = s.t;
        let want = 0.07 * (t.min(39.0) - 38.0) + 0.17 * (t - 39.0).max(0.0);
        worst = worst.max((s.plant.leader.theta - want).abs());
        n += 1;
    };
    let mut cfg = SampledConfig::new(40.0, 30.0).unwrap();
    cfg.t0 = 38.0;
    let mut p = *plant.params();
    p.lose_outside_box = false;
    let plant = FormationPlant::new(p).unwrap();
    let out = run_sampled(
        &plant,
        &ctrl,
        &mut asmc_core::PerfectSensor,
        &mut obs,
        plant.initial_state(),
        &cfg,
    )
    .unwrap();
    assert_eq!(out.stop, Stop::Completed, "{}", out.stop);
    assert_eq!(n, 61);
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn velocity_limits_clip_what_the_drive_executes_but_not_the_recorded_command() {
    let mut p = FormationParams::<f64>::paper(Scenario::Constant, ActuatorMode::Gain);
    p.actuator = p.actuator.with_limits(0.3, 1.0);
    let plant = FormationPlant::new(p).unwrap();
    let s = plant.apply_command(0.0, &plant.initial_state(), &Vector2::new(5.0, -4.0));
    assert_eq!(plant.last_command(&s), Vector2::new(5.0, -4.0));
    assert_eq!(plant.command_in_effect(0.0, &s), Vector2::new(0.3, -1.0));
    // Inside the limits nothing changes.
    let s = plant.apply_command(0.1, &s, &Vector2::new(0.1, 0.5));
    assert_eq!(plant.command_in_effect(0.1, &s), Vector2::new(0.1, 0.5));
    // Through the delay line too.
    let mut q = FormationParams::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    q.actuator = q.actuator.with_limits(0.3, 1.0);
    let plant = FormationPlant::new(q).unwrap();
    let s = plant.apply_command(0.0, &plant.initial_state(), &Vector2::new(-2.0, 2.0));
    assert_eq!(
        plant.command_in_effect(0.0, &s),
        Vector2::zeros(),
        "not before the delay"
    );
    assert_eq!(
        plant.command_in_effect(DELAY + 1e-9, &s),
        Vector2::new(-0.3, 1.0)
    );
}

#[test]
fn velocity_limits_must_be_positive() {
    for (b, w, name) in [
        (0.0, 1.0, "limits[0] (b_max)"),
        (0.3, -1.0, "limits[1] (w_max)"),
        (f64::NAN, 1.0, "limits[0] (b_max)"),
    ] {
        let mut p = FormationParams::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
        p.actuator = p.actuator.with_limits(b, w);
        let e = FormationPlant::new(p).unwrap_err();
        assert_eq!(e.name, name, "{e}");
    }
}

#[test]
fn rates_that_would_overflow_the_delay_line_are_refused() {
    let lag = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    assert!(lag.check_sampling(30.0).is_ok());
    assert!(lag.check_sampling(600.0).is_ok());
    // The bound the message states is the one the rule applies: 619.9 Hz runs, 620 Hz does not.
    assert!(lag.check_sampling(619.9).is_ok());
    assert!(lag.check_sampling(620.0).is_err());
    let e = lag.check_sampling(700.0).unwrap_err();
    assert_eq!(e.name, "fs");
    assert!(e.allowed.starts_with("< 620 Hz"), "{e}");
    // Through the simulator: a typed error before the run, not a starved actuator.
    let cfg = SampledConfig::<f64, 2>::new(1.0, 1000.0).unwrap();
    let err = run_sampled(
        &lag,
        &StepCommand {
            t_on: 0.0,
            u_on: Vector2::new(0.1, 0.0),
        },
        &mut asmc_core::PerfectSensor,
        &mut (),
        lag.initial_state(),
        &cfg,
    )
    .unwrap_err();
    assert_eq!(err.name, "fs");
    // Without a delay there is no line to fill.
    let gain = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Gain);
    assert!(gain.check_sampling(1e5).is_ok());
}
