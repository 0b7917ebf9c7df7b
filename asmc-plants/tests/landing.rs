//! The landing plant against closed forms: the quaternion's norm under the exact kinematics,
//! hover, free fall, a constant yaw torque with damping, the camera's projection by hand, the
//! image features of a rotated rectangle, the attitude loop at hover, and the refusals of bad
//! settings.

use asmc_plants::landing::{
    heading, image_features, rotation, AttitudeState, BodyCommand, BodyIntegrator, LandingParams,
    LandingPlant, QuadState, QuadVector, Target,
};
use nalgebra::{Vector2, Vector3, Vector4};
use proptest::prelude::*;

fn plant_with(f: impl FnOnce(&mut LandingParams)) -> LandingPlant {
    let mut p = LandingParams::lab();
    f(&mut p);
    LandingPlant::new(p).unwrap()
}

fn state(q: Vector4<f64>, w: Vector3<f64>) -> QuadState {
    let mut v = QuadVector::zeros();
    v[2] = -5.0;
    v.fixed_rows_mut::<4>(3).copy_from(&(q / q.norm()));
    v.fixed_rows_mut::<3>(10).copy_from(&w);
    QuadState(v)
}

proptest! {
    /// Any attitude, rates up to 3 rad/s and torques up to 0.05 N m (rates stay under about
    /// 7 rad/s): after 200 periods of 10 ms the quaternion's norm is 1 within 1e-8 (the
    /// kinematics keep it; only the integrator's local error, of order `(|w| dt)^5` per
    /// step, changes it), and the rotation stays orthonormal.
    #[test]
    fn quaternion_norm_is_kept(
        q in prop::array::uniform4(-1.0f64..1.0),
        w in prop::array::uniform3(-3.0f64..3.0),
        tau in prop::array::uniform3(-0.05f64..0.05),
        integrator in prop::sample::select(vec![BodyIntegrator::Rk5, BodyIntegrator::Rk4]),
    ) {
        let q = Vector4::from(q);
        prop_assume!(q.norm() > 0.1);
        let plant = plant_with(|p| p.integrator = integrator);
        let mut s = state(q, Vector3::from(w));
        let cmd = BodyCommand { torque: Vector3::from(tau), thrust: 20.0 };
        for _ in 0..200 {
            s = plant.step(&s, &cmd);
        }
        let n = s.quaternion().norm();
        prop_assert!((n - 1.0).abs() < 1e-8, "norm {n}");
        let r = s.rotation();
        prop_assert!((r.transpose() * r - nalgebra::Matrix3::identity()).amax() < 1e-12);
    }
}

/// Level, at rest, thrust `m g`, no torque: nothing moves.
#[test]
fn hover_is_an_equilibrium() {
    let plant = plant_with(|_| ());
    let p = *plant.params();
    let s0 = plant.initial_state();
    let cmd = BodyCommand {
        torque: Vector3::zeros(),
        thrust: p.body.mass * p.body.gravity,
    };
    let mut s = s0;
    for _ in 0..1000 {
        s = plant.step(&s, &cmd);
    }
    assert!((s.0 - s0.0).amax() < 1e-12, "{:?}", s.0 - s0.0);
}

/// No thrust, no rates: `p = p0 + g t^2/2 e3`, `v = g t e3` (RK5 and RK4 are exact on a
/// quadratic, up to rounding).
#[test]
fn free_fall_is_the_parabola() {
    for integrator in [BodyIntegrator::Rk5, BodyIntegrator::Rk4] {
        let plant = plant_with(|p| p.integrator = integrator);
        let p = *plant.params();
        let mut s = plant.initial_state();
        let cmd = BodyCommand {
            torque: Vector3::zeros(),
            thrust: 0.0,
        };
        let n = 150;
        for _ in 0..n {
            s = plant.step(&s, &cmd);
        }
        let t = n as f64 * p.dt;
        let g = p.body.gravity;
        let want = p.initial_position + Vector3::new(0.0, 0.0, 0.5 * g * t * t);
        assert!((s.position() - want).amax() < 1e-12, "{integrator:?}");
        assert!((s.velocity() - Vector3::new(0.0, 0.0, g * t)).amax() < 1e-12);
        assert_eq!(s.unit_quaternion(), Vector4::new(1.0, 0.0, 0.0, 0.0));
    }
}

/// A constant yaw torque from rest with the damping `d`: `w(t) = tau/(J d) (1 - e^{-d t})`,
/// the heading `psi(t) = tau/(J d) (t - (1 - e^{-d t})/d)`, the quaternion `(cos psi/2, 0, 0,
/// sin psi/2)`; with the damping off, `psi = tau t^2 / (2 J)`.
#[test]
fn constant_yaw_torque_matches_the_closed_form() {
    for damping in [0.02, 0.0] {
        let plant = plant_with(|p| p.body.damping = Vector3::new(0.05, 0.05, damping));
        let p = *plant.params();
        let tau = 0.3;
        let jz = p.body.inertia.z;
        let cmd = BodyCommand {
            torque: Vector3::new(0.0, 0.0, tau),
            thrust: p.body.mass * p.body.gravity,
        };
        let mut s = plant.initial_state();
        let n = 200;
        for _ in 0..n {
            s = plant.step(&s, &cmd);
        }
        let t = n as f64 * p.dt;
        let (w, psi) = if damping > 0.0 {
            let a = tau / (jz * damping);
            let decay = (-damping * t).exp();
            (a * (1.0 - decay), a * (t - (1.0 - decay) / damping))
        } else {
            (tau / jz * t, 0.5 * tau / jz * t * t)
        };
        assert!(
            (s.rates() - Vector3::new(0.0, 0.0, w)).amax() < 1e-9,
            "d = {damping}"
        );
        let q = s.unit_quaternion();
        let want = Vector4::new((psi / 2.0).cos(), 0.0, 0.0, (psi / 2.0).sin());
        assert!((q - want).amax() < 1e-9, "d = {damping}: {q:?} vs {want:?}");
        // The heading of the virtual plane is psi wrapped to (-pi, pi].
        let wrapped = (psi.sin()).atan2(psi.cos());
        assert!((heading(&q) - wrapped).abs() < 1e-9);
    }
}

/// The camera by hand: level at `(0, 0, -5)` over the pad at the origin, a point `(a, b, 0)`
/// is at `(a, b, 5)` in the camera frame and at `135 / (5 + 0.1) (a, b)` pixels; turned by
/// 90 degrees about `z` it is at `(b, -a)` scaled the same.
#[test]
fn projection_matches_a_hand_computation() {
    let plant = plant_with(|_| ());
    let p = *plant.params();
    let target = Target {
        velocity: Vector3::zeros(),
        ..Target::lab()
    };
    let level = state(Vector4::new(1.0, 0.0, 0.0, 0.0), Vector3::zeros());
    let pts = p.camera.image_points(&level, &target, 0.0);
    let scale = 135.0 / 5.1;
    for (img, pad) in pts.iter().zip(&target.points) {
        assert!((img - Vector2::new(pad.x, pad.y) * scale).amax() < 1e-12);
    }
    let h = std::f64::consts::FRAC_PI_4; // half of 90 degrees
    let turned = state(Vector4::new(h.cos(), 0.0, 0.0, h.sin()), Vector3::zeros());
    let pts = p.camera.image_points(&turned, &target, 0.0);
    for (img, pad) in pts.iter().zip(&target.points) {
        assert!((img - Vector2::new(pad.y, -pad.x) * scale).amax() < 1e-12);
    }
    // The view's depth and flow: hovering still over a pad moving at v_t, h = v_t / 5.1.
    let moving = Target::lab();
    let view = p.camera.virtual_view(&level, &moving, 0.0);
    assert!((view.depth - 5.1).abs() < 1e-12);
    assert!((view.flow - moving.velocity / 5.1).amax() < 1e-15);
}

proptest! {
    /// The virtual image plane does not see roll and pitch: a tilted body has the virtual
    /// points of the level body with the same heading and position.
    #[test]
    fn virtual_plane_ignores_tilt(
        roll in -0.5f64..0.5, pitch in -0.5f64..0.5, yaw in -3.0f64..3.0,
        x in -2.0f64..2.0, y in -2.0f64..2.0, z in -8.0f64..-1.0,
    ) {
        let (cr, sr) = ((roll / 2.0).cos(), (roll / 2.0).sin());
        let (cp, sp) = ((pitch / 2.0).cos(), (pitch / 2.0).sin());
        let (cy, sy) = ((yaw / 2.0).cos(), (yaw / 2.0).sin());
        // q = q_z(yaw) q_y(pitch) q_x(roll)
        let q = Vector4::new(
            cy * cp * cr + sy * sp * sr,
            cy * cp * sr - sy * sp * cr,
            cy * sp * cr + sy * cp * sr,
            sy * cp * cr - cy * sp * sr,
        );
        let mut tilted = state(q, Vector3::zeros());
        tilted.0.fixed_rows_mut::<3>(0).copy_from(&Vector3::new(x, y, z));
        let mut level = state(Vector4::new(cy, 0.0, 0.0, sy), Vector3::zeros());
        level.0.fixed_rows_mut::<3>(0).copy_from(&Vector3::new(x, y, z));
        prop_assert!((heading(&tilted.unit_quaternion()) - yaw).abs() < 1e-12);
        let plant = plant_with(|_| ());
        let cam = plant.params().camera;
        let t = Target::lab();
        let a = cam.virtual_points(&tilted, &t, 0.7);
        let b = cam.virtual_points(&level, &t, 0.7);
        for (a, b) in a.iter().zip(&b) {
            prop_assert!((a - b).amax() < 1e-9);
        }
        let r = rotation(&tilted.unit_quaternion());
        prop_assert!((r - tilted.rotation()).amax() == 0.0);
    }
}

/// The features of a 2 x 1 rectangle centred at `(0.1, -0.2)`, turned by 30 degrees: the
/// centroid is its centre and `alpha` is 30 degrees; axis-aligned, `alpha = 0`.
#[test]
fn image_features_of_a_rotated_rectangle() {
    let (s, c) = (30f64.to_radians()).sin_cos();
    let centre = Vector2::new(0.1, -0.2);
    let corners = [(1.0, 0.5), (-1.0, 0.5), (-1.0, -0.5), (1.0, -0.5)];
    let pts = corners.map(|(x, y)| centre + Vector2::new(c * x - s * y, s * x + c * y));
    let f = image_features(&pts);
    assert!((f.xy() - centre).amax() < 1e-15);
    assert_eq!(f.z, 1.0);
    assert!((f.w - 30f64.to_radians()).abs() < 1e-12);
    let aligned = corners.map(|(x, y)| centre + Vector2::new(x, y));
    assert_eq!(image_features(&aligned).w, 0.0);
}

/// At hover (level, at rest, `a_cd = -g e3`, no heading error) the attitude loops command
/// the weight and no torque.
#[test]
fn attitude_loop_holds_hover() {
    let plant = plant_with(|_| ());
    let p = *plant.params();
    let lp = plant.attitude_loop();
    let s = plant.initial_state();
    let a = Vector3::new(0.0, 0.0, -p.body.gravity);
    let (out, next) = lp.step(&AttitudeState::default(), &s, &a, 0.0).unwrap();
    assert!((out.command.thrust - p.body.mass * p.body.gravity).abs() < 1e-12);
    assert_eq!(out.command.torque, Vector3::zeros());
    assert!(!out.saturated);
    let (out2, _) = lp.step(&next, &s, &a, 0.0).unwrap();
    assert_eq!(out2.command.torque, Vector3::zeros());
    // A demanded forward acceleration pitches the nose down (theta_d < 0 for +x in NED).
    let (fwd, _) = lp
        .step(
            &AttitudeState::default(),
            &s,
            &Vector3::new(1.0, 0.0, -p.body.gravity),
            0.0,
        )
        .unwrap();
    assert!(fwd.attitude_desired.y < 0.0 && fwd.attitude_desired.x == 0.0);
    assert!(fwd.command.torque.y < 0.0);
}

type Edit = Box<dyn Fn(&mut LandingParams)>;

/// Bad settings are refused with the parameter's name, value and rule.
#[test]
fn bad_settings_are_refused() {
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(|p| p.body.mass = 0.0), "body.mass"),
        (Box::new(|p| p.body.inertia.y = f64::NAN), "body.inertia[1]"),
        (
            Box::new(|p| p.limits.thrust_max = -1.0),
            "limits.thrust_max",
        ),
        (
            Box::new(|p| p.limits.thrust_min = 70.0),
            "limits.thrust_max",
        ),
        (
            Box::new(|p| p.limits.rate_max.z = 0.0),
            "limits.rate_max[2]",
        ),
        (Box::new(|p| p.camera.focal_px = -135.0), "camera.focal_px"),
        (
            Box::new(|p| p.target.points[2].z = 0.1),
            "target.points[2][2]",
        ),
        (
            Box::new(|p| {
                p.target.points = [
                    Vector3::new(-1.0, 0.0, 0.0),
                    Vector3::new(-0.5, 0.0, 0.0),
                    Vector3::new(0.5, 0.0, 0.0),
                    Vector3::new(1.0, 0.0, 0.0),
                ]
            }),
            "not collinear",
        ),
        (Box::new(|p| p.attitude.wp.x = -5.0), "attitude.wp[0]"),
        (Box::new(|p| p.dt = 0.0), "dt"),
        (
            Box::new(|p| p.initial_position.z = 1.0),
            "initial_position[2]",
        ),
        (Box::new(|p| p.t_end = f64::INFINITY), "t_end"),
    ];
    for (edit, name) in cases {
        let mut p = LandingParams::lab();
        edit(&mut p);
        let e = LandingPlant::new(p).unwrap_err().to_string();
        assert!(e.contains(name), "{e} should name {name}");
    }
}

/// The geometric attitude loop: the hover force `-m g e3` from level at rest commands the
/// weight and no torque; a force tilted towards `+x` (north) makes the desired body `z` lean
/// back, so the loop pitches the nose down (negative pitch torque); the thrust is `||F||`
/// within the limits.
#[test]
fn geometric_attitude_holds_hover_and_tilts_towards_the_force() {
    use asmc_plants::landing::{geometric_attitude, GeometricGains};
    let plant = plant_with(|_| ());
    let p = *plant.params();
    let s = plant.initial_state();
    let weight = p.body.mass * p.body.gravity;
    let hover = Vector3::new(0.0, 0.0, -weight);
    let out = geometric_attitude(&p.body, &p.limits, &GeometricGains::lab(), &s, &hover, 0.0);
    assert!((out.command.thrust - weight).abs() < 1e-12);
    assert_eq!(out.command.torque, Vector3::zeros());
    let lean = Vector3::new(2.0, 0.0, -weight);
    let out = geometric_attitude(&p.body, &p.limits, &GeometricGains::lab(), &s, &lean, 0.0);
    assert!((out.command.thrust - lean.norm()).abs() < 1e-12);
    assert!(out.command.torque.y < 0.0 && out.command.torque.x.abs() < 1e-12);
    let huge = Vector3::new(0.0, 0.0, -1e3);
    let out = geometric_attitude(&p.body, &p.limits, &GeometricGains::lab(), &s, &huge, 0.0);
    assert_eq!(out.command.thrust, p.limits.thrust_max);
}
