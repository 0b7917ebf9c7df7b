//! Output loss, geometry accessors, feasibility, parameter rejection.

use asmc_core::{Plant, StateSpace};
use asmc_plants::formation::{phase_feasibility, steady_state_ratio};
use asmc_plants::{
    feasibility, ActuatorMode, FormationParams, FormationPlant, LeaderProfile, Pose, RelativePose,
    Scenario, SteadyState,
};
use nalgebra::Vector2;

fn paper() -> FormationParams<f64> {
    FormationParams::paper(Scenario::Constant, ActuatorMode::Lag)
}

fn with_relative(
    plant: &FormationPlant<f64>,
    rel: RelativePose<f64>,
) -> asmc_plants::FormationState<f64> {
    let mut s = plant.initial_state();
    s.follower = rel.follower_pose(&s.leader);
    s
}

#[test]
fn initial_state_and_accessors() {
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    let s = plant.initial_state();
    assert_eq!(plant.leader_pose(&s), Pose::new(0.0, 0.0, 0.0));
    let f = plant.follower_pose(&s);
    assert!((f.x + 1.2).abs() < 1e-15 && (f.y + 0.2).abs() < 1e-15 && f.theta == 0.0);
    let rel = plant.relative_pose(&s);
    assert!((rel.x - 1.2).abs() < 1e-15 && (rel.y - 0.2).abs() < 1e-15 && rel.theta == 0.0);
    let x_d = 0.25 / 0.17;
    let r_d = plant.desired_position();
    assert!((r_d[0] - x_d).abs() < 1e-15 && (r_d[1] + 0.016 * x_d).abs() < 1e-15);
    let e = plant.formation_error(&s);
    assert!((e - (Vector2::new(1.2, 0.2) - r_d)).amax() < 1e-15);
    assert_eq!(plant.actual_velocity(0.0, &s), Vector2::zeros());
    assert_eq!(plant.leader_velocity(0.0, &s), Vector2::new(0.1, 0.07));
    let x = plant.output(0.0, &s).unwrap();
    assert!((x - Vector2::new(0.2 / 1.2 + 0.016, 0.25 / 1.2 - 0.17)).amax() < 1e-15);
    assert_eq!(
        plant.image_point(&s).unwrap(),
        x + Vector2::new(-0.016, 0.17)
    );
    assert_eq!(plant.box_lower(), Vector2::new(-0.38, -0.47));
    assert_eq!(plant.box_upper(), Vector2::new(0.40, 0.11));
    // At r_ij = r_d the output and the formation error vanish together.
    let at_d = with_relative(&plant, RelativePose::new(r_d[0], r_d[1], 0.3));
    assert!(plant.output(0.0, &at_d).unwrap().amax() < 1e-15);
    assert!(plant.formation_error(&at_d).amax() < 1e-15);
}

#[test]
fn output_is_lost_behind_the_camera() {
    let mut p = paper();
    p.lose_outside_box = false;
    let plant = FormationPlant::new(p).unwrap();
    for x_ij in [0.0, -0.5, -3.0] {
        let s = with_relative(&plant, RelativePose::new(x_ij, 0.1, 0.0));
        let e = plant.output(0.0, &s).unwrap_err();
        assert!(e.reason.contains("behind the camera"), "{}", e.reason);
    }
    let s = with_relative(&plant, RelativePose::new(1e-3, 0.0, 0.0));
    assert!(plant.output(0.0, &s).is_ok()); // far outside the box, but the box is off
    let mut s = plant.initial_state();
    s.follower.x = f64::NAN;
    assert!(plant
        .output(0.0, &s)
        .unwrap_err()
        .reason
        .contains("not finite"));
}

#[test]
fn output_is_lost_outside_the_box() {
    let plant = FormationPlant::new(paper()).unwrap();
    let pi_d = Vector2::new(-0.016, 0.17);
    let z = 0.25;
    // Choose pi on and just inside each face of the box, and map back to r_ij.
    let rel_of = |pi: Vector2<f64>| RelativePose::new(z / pi[1], pi[0] * z / pi[1], 0.0);
    let (d1, d2) = (Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11));
    let inside = Vector2::new(0.0, 0.0);
    for k in 0..2 {
        for (face, sign) in [(d1[k], 1.0), (d2[k], -1.0)] {
            let mut x = inside;
            x[k] = face + sign * 1e-6;
            let pi = x + pi_d;
            if pi[1] <= 0.0 {
                continue; // v <= 0: behind the camera, covered above
            }
            let s = with_relative(&plant, rel_of(pi));
            let got = plant.output(0.0, &s).unwrap();
            assert!((got - x).amax() < 1e-9);
            x[k] = face - sign * 1e-6;
            let s = with_relative(&plant, rel_of(x + pi_d));
            let e = plant.output(0.0, &s).unwrap_err();
            assert!(e.reason.contains("left the usable image"), "{}", e.reason);
        }
    }
    // The lower v face (v = 0.17 - 0.47 < 0) is unreachable: the feature is behind the camera
    // first, at v = 0 (reading 10 of `docs/readings.md`).
    let cam = plant.params().camera;
    assert!(cam.pi_d[1] + cam.delta1[1] < 0.0);
    let s = with_relative(&plant, RelativePose::new(-1.0, 0.0, 0.0));
    assert!(plant
        .output(0.0, &s)
        .unwrap_err()
        .reason
        .contains("behind the camera"));
}

#[test]
fn state_space_integrates_only_the_continuous_part() {
    let plant = FormationPlant::<f64>::paper(Scenario::Varying, ActuatorMode::Lag);
    let s = plant.apply_command(0.0, &plant.initial_state(), &Vector2::new(0.1, 0.2));
    let mut d = plant.derivative(0.0, &s);
    d.active = Vector2::new(9.0, 9.0);
    d.last_command = Vector2::new(9.0, 9.0);
    d.leader_stepped = true;
    let n = s.axpy(0.5, &d);
    assert_eq!(n.active, s.active);
    assert_eq!(n.last_command, s.last_command);
    assert_eq!(n.queue, s.queue);
    assert!(!n.leader_stepped);
    assert!((n.leader.x - 0.05).abs() < 1e-15); // 0.5 s at 0.1 m/s
    let mut acc = (0.0, 0);
    s.accumulate_error(&d, &n, 1.0, 0.0, &mut acc);
    assert_eq!(acc.1, 8);
    assert!(s.is_finite());
}

#[test]
fn paper_constant_case_has_no_steady_state() {
    let x_d = 0.25 / 0.17;
    let r: f64 = steady_state_ratio(0.1, 0.07, x_d);
    assert!((r - 1.0294).abs() < 1e-4, "{r}");
    assert!((r - 0.07 * 0.25 / (0.1 * 0.17)).abs() < 1e-15);
    let plant = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag);
    let f = plant.feasibility();
    assert_eq!(f.phases.len(), 1);
    let p = f.phases[0];
    assert_eq!(p.steady_state, SteadyState::Absent);
    assert!(!f.steady_state_exists());
    assert!(p.theta_ij.is_none() && p.follower_velocity.is_none());
    // theta_ij' = w_i - (b_i/x_d) sin(theta_ij) > 0: one revolution takes
    // 2 pi / sqrt(0.07^2 - 0.068^2) = 378 s.
    let period = p.rotation_period.unwrap();
    assert!(
        (period - 2.0 * std::f64::consts::PI / (0.07f64.powi(2) - 0.068f64.powi(2)).sqrt()).abs()
            < 1e-9
    );
    assert!((period - 378.2).abs() < 0.1, "{period}");
}

#[test]
fn paper_varying_case_is_marginal_after_the_step() {
    let plant = FormationPlant::<f64>::paper(Scenario::Varying, ActuatorMode::Lag);
    let f = plant.feasibility();
    assert_eq!(f.phases.len(), 2);
    assert_eq!(f.phases[0].steady_state, SteadyState::Absent);
    assert_eq!(f.phases[1].t_start, 39.0);
    // 0.17 * (0.25/0.17) / 0.25 = 1: the turning radius equals x_d.
    assert!((f.phases[1].ratio - 1.0).abs() < 1e-12);
    assert_eq!(f.phases[1].steady_state, SteadyState::Marginal);
    let th = f.phases[1].theta_ij.unwrap();
    assert!((th - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
    assert!(!f.steady_state_exists());
    // f32 agrees on the classification.
    let f32_plant = FormationPlant::<f32>::paper(Scenario::Varying, ActuatorMode::Lag);
    let g = f32_plant.feasibility();
    assert_eq!(g.phases[1].steady_state, SteadyState::Marginal);
    assert_eq!(g.phases[0].steady_state, SteadyState::Absent);
}

#[test]
fn feasible_phase_has_a_consistent_steady_state() {
    // A wider circle: ratio 0.5.
    let x_d = 1.5;
    let y_d = -0.03;
    let p = phase_feasibility(0.0, 0.2, 0.2 * 0.5 / x_d, x_d, y_d);
    assert_eq!(p.steady_state, SteadyState::Exists);
    let th = p.theta_ij.unwrap();
    let (b_j, w_j) = p.follower_velocity.unwrap();
    // At r_ij = r_d with these velocities, (29) and theta_ij' vanish.
    let rate = RelativePose::new(x_d, y_d, th).rate(p.b_i, p.w_i, b_j, w_j);
    assert!(rate.x.abs() < 1e-15 && rate.y.abs() < 1e-15 && rate.theta.abs() < 1e-15);
    let f = feasibility(&LeaderProfile::Constant { b: 0.0, w: 0.0 }, x_d, y_d);
    assert_eq!(f.phases[0].ratio, 0.0);
    assert!(f.steady_state_exists());
    let spin = phase_feasibility(0.0, 0.0, 0.1, x_d, y_d);
    assert_eq!(spin.steady_state, SteadyState::Absent);
}

fn rejected(p: FormationParams<f64>, name: &str) {
    let e = FormationPlant::new(p).unwrap_err();
    assert_eq!(e.name, name, "{e}");
    assert!(!e.allowed.is_empty() && !e.value.is_empty());
}

#[test]
fn invalid_parameters_are_rejected_with_their_names() {
    let mut p = paper();
    p.camera.z_i = 0.0;
    rejected(p, "z_i");
    let mut p = paper();
    p.camera.z_i = f64::NAN;
    rejected(p, "z_i");
    let mut p = paper();
    p.actuator.tau = 0.0;
    rejected(p, "tau");
    let mut p = paper();
    p.actuator.tau = f64::INFINITY;
    rejected(p, "tau");
    let mut p = paper();
    p.actuator.delay = -0.01;
    rejected(p, "delay");
    let mut p = paper();
    p.actuator.beta.amplitude = 0.8;
    rejected(p, "beta.mean - |beta.amplitude|");
    let mut p = paper();
    p.actuator.beta.omega = f64::NAN;
    rejected(p, "beta.omega");
    let mut p = paper();
    p.initial.x = 0.0;
    rejected(p, "x_ij(0)");
    let mut p = paper();
    p.initial.x = -1.2;
    rejected(p, "x_ij(0)");
    let mut p = paper();
    p.initial.y = f64::NAN;
    rejected(p, "y_ij(0)");
    let mut p = paper();
    p.initial.x = 0.4; // v(0) = 0.625: x[1] = 0.455 > 0.11
    p.initial.y = 0.0;
    rejected(p, "x(0)[1] = pi(0)[1] - pi_d[1]");
    let mut p = paper();
    p.initial.y = 0.6; // u(0) = 0.5: x[0] = 0.516 > 0.40
    rejected(p, "x(0)[0] = pi(0)[0] - pi_d[0]");
    let mut p = paper();
    p.camera.pi_d[1] = -0.17;
    rejected(p, "pi_d[1]");
    let mut p = paper();
    p.camera.delta1[0] = 0.1;
    rejected(p, "delta1[0]");
    let mut p = paper();
    p.camera.delta2[1] = -0.1;
    rejected(p, "delta2[1]");
    let mut p = paper();
    p.leader = LeaderProfile::Constant {
        b: f64::NAN,
        w: 0.07,
    };
    rejected(p, "b_i");
    let mut p = FormationParams::paper(Scenario::Varying, ActuatorMode::Lag);
    p.leader = LeaderProfile::Step {
        b0: 0.1,
        w0: 0.07,
        t_step: -1.0,
        b1: 0.2,
        w1: 0.1,
    };
    rejected(p, "t_step");
    let mut p = paper();
    p.leader_start.theta = f64::INFINITY;
    rejected(p, "leader_start.theta");
    // Outside the box is fine when the box does not cut the output.
    let mut p = paper();
    p.initial.x = 0.4;
    p.lose_outside_box = false;
    assert!(FormationPlant::new(p).is_ok());
    // The message names parameter, value and range.
    let mut p = paper();
    p.actuator.tau = -0.15;
    assert_eq!(
        FormationPlant::new(p).unwrap_err().to_string(),
        "invalid parameter `tau` = -0.15: must be > 0"
    );
}

#[test]
fn model_rejects_invalid_parameters() {
    use asmc_plants::FormationModel;
    let pi_d = Vector2::new(-0.016, 0.17);
    assert_eq!(
        FormationModel::new(0.25, pi_d, 0.0).unwrap_err().name,
        "beta_lo"
    );
    assert_eq!(
        FormationModel::new(0.25, pi_d, -0.5).unwrap_err().name,
        "beta_lo"
    );
    assert_eq!(
        FormationModel::new(0.25, pi_d, f64::NAN).unwrap_err().name,
        "beta_lo"
    );
    assert_eq!(
        FormationModel::new(-0.25, pi_d, 0.5).unwrap_err().name,
        "z_i"
    );
    assert_eq!(
        FormationModel::new(0.25, Vector2::new(f64::NAN, 0.17), 0.5)
            .unwrap_err()
            .name,
        "pi_d[0]"
    );
    let m = FormationPlant::<f64>::paper(Scenario::Constant, ActuatorMode::Lag).model();
    assert_eq!(m, FormationModel::paper());
}

#[test]
fn names_parse() {
    assert_eq!("constant".parse::<Scenario>().unwrap(), Scenario::Constant);
    assert_eq!("Varying".parse::<Scenario>().unwrap(), Scenario::Varying);
    assert!("circle".parse::<Scenario>().is_err());
    assert_eq!("lag".parse::<ActuatorMode>().unwrap(), ActuatorMode::Lag);
    assert_eq!("gain".parse::<ActuatorMode>().unwrap(), ActuatorMode::Gain);
    assert_eq!(
        "lag+beta".parse::<ActuatorMode>().unwrap(),
        ActuatorMode::LagBeta
    );
    let e = "delay".parse::<ActuatorMode>().unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown actuator mode `delay`: expected one of lag, gain, lag+beta"
    );
    for m in [ActuatorMode::Lag, ActuatorMode::Gain, ActuatorMode::LagBeta] {
        assert_eq!(m.name().parse::<ActuatorMode>().unwrap(), m);
    }
    for s in [Scenario::Constant, Scenario::Varying] {
        assert_eq!(s.name().parse::<Scenario>().unwrap(), s);
    }
}
