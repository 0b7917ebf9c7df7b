//! The image-plane kinematics (30) against the geometry: finite differences of
//! `pi(t) = [y_ij/x_ij, z_i/x_ij]` computed from exactly integrated unicycles, eq. (28).

use asmc_core::{Model, Plant, StateSpace};
use asmc_plants::formation::kinematics::{alpha0, drift, image_rate, regressor};
use asmc_plants::{
    ActuatorMode, FormationModel, FormationParams, FormationPlant, Pose, RelativePose, Scenario,
};
use nalgebra::Vector2;
use proptest::prelude::*;

/// The exact pose of a unicycle after `t` at constant `(b, w)` (independent of the crate).
///
/// Written with `sin(th1) - sin(th) = 2 cos(mid) sin(w t/2)` (and likewise for cos) so that a
/// tiny `w` does not cancel catastrophically: `b/w (sin(th1) - sin(th))` loses all accuracy when
/// `w t` is near the rounding of `th`.
fn pose_at(p: (f64, f64, f64), b: f64, w: f64, t: f64) -> (f64, f64, f64) {
    let (x, y, th) = p;
    let half = 0.5 * w * t;
    let mid = th + half;
    // b t sin(half)/half -> b t as w -> 0 (sinc).
    let chord = if half.abs() < 1e-8 {
        b * t * (1.0 - half * half / 6.0)
    } else {
        b * t * half.sin() / half
    };
    (x + chord * mid.cos(), y + chord * mid.sin(), th + w * t)
}

/// (28) written out independently: `r_ij = R(th_j) (r_i - r_j)` and `pi`.
fn geometric_pi(leader: (f64, f64, f64), follower: (f64, f64, f64), z: f64) -> Vector2<f64> {
    let (s, c) = follower.2.sin_cos();
    let (dx, dy) = (leader.0 - follower.0, leader.1 - follower.1);
    let x_ij = c * dx + s * dy;
    let y_ij = -s * dx + c * dy;
    Vector2::new(y_ij / x_ij, z / x_ij)
}

#[derive(Debug, Clone)]
struct Case {
    leader: (f64, f64, f64),
    follower: (f64, f64, f64),
    z: f64,
    vi: (f64, f64),
    vj: (f64, f64),
}

impl Case {
    fn new(
        rel: (f64, f64, f64),
        th_j: f64,
        r_j: (f64, f64),
        z: f64,
        vi: (f64, f64),
        vj: (f64, f64),
    ) -> Self {
        // Leader from the follower: r_i = r_j + R(th_j)^T r_ij, th_i = th_j + th_ij.
        let (s, c) = th_j.sin_cos();
        let leader = (
            r_j.0 + c * rel.0 - s * rel.1,
            r_j.1 + s * rel.0 + c * rel.1,
            th_j + rel.2,
        );
        Self {
            leader,
            follower: (r_j.0, r_j.1, th_j),
            z,
            vi,
            vj,
        }
    }
    fn pi_at(&self, t: f64) -> Vector2<f64> {
        geometric_pi(
            pose_at(self.leader, self.vi.0, self.vi.1, t),
            pose_at(self.follower, self.vj.0, self.vj.1, t),
            self.z,
        )
    }
    fn fd_rate(&self) -> Vector2<f64> {
        let h = 1e-5;
        (self.pi_at(h) - self.pi_at(-h)) / (2.0 * h)
    }
    fn pi(&self) -> Vector2<f64> {
        self.pi_at(0.0)
    }
    fn theta_ij(&self) -> f64 {
        self.leader.2 - self.follower.2
    }
}

fn close(a: &Vector2<f64>, b: &Vector2<f64>, tol: f64) -> bool {
    (a - b).amax() <= tol * (1.0 + b.amax())
}

fn case_strategy() -> impl Strategy<Value = Case> {
    (
        (0.3f64..5.0, -3.0f64..3.0, -3.2f64..3.2),
        -3.2f64..3.2,
        (-10.0f64..10.0, -10.0f64..10.0),
        0.05f64..1.0,
        (-0.5f64..0.5, -0.5f64..0.5),
        (-0.5f64..0.5, -0.5f64..0.5),
    )
        .prop_map(|(rel, th_j, r_j, z, vi, vj)| Case::new(rel, th_j, r_j, z, vi, vj))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// pi' = alpha + Phi [b_j, w_j], with (30)'s alpha and Phi as printed.
    #[test]
    fn eq30_matches_the_geometry(c in case_strategy()) {
        let pi = c.pi();
        let model = image_rate(c.z, &pi, c.theta_ij(), c.vi.0, &Vector2::new(c.vj.0, c.vj.1));
        let fd = c.fd_rate();
        prop_assert!(close(&model, &fd, 1e-6), "(30) {model:?} vs geometry {fd:?}");
    }

    /// The drift alone: a moving leader seen from a follower at rest.
    #[test]
    fn eq30_alpha_is_the_leader_induced_motion(mut c in case_strategy()) {
        c.vj = (0.0, 0.0);
        let a = drift(c.z, &c.pi(), c.theta_ij(), c.vi.0);
        let fd = c.fd_rate();
        prop_assert!(close(&a, &fd, 1e-6), "alpha {a:?} vs geometry {fd:?}");
        // The leader's turning rate does not enter the image motion of a point on its axis.
        c.vi.1 = -c.vi.1;
        prop_assert!(close(&a, &c.fd_rate(), 1e-6));
    }

    /// The regressor alone: a leader at rest seen from a moving follower.
    #[test]
    fn eq30_phi_is_the_follower_induced_motion(mut c in case_strategy()) {
        c.vi = (0.0, 0.0);
        let p = regressor(c.z, &c.pi()) * Vector2::new(c.vj.0, c.vj.1);
        let fd = c.fd_rate();
        prop_assert!(close(&p, &fd, 1e-6), "Phi u {p:?} vs geometry {fd:?}");
        let det = regressor(c.z, &c.pi()).determinant();
        let v = c.pi()[1];
        prop_assert!((det - v * v / c.z).abs() <= 1e-12 * (1.0 + det.abs()));
    }

    /// Assumption 1 for this plant: ||alpha|| <= alpha0(pi) |b_i| / z_i.
    #[test]
    fn alpha0_bounds_the_drift(c in case_strategy()) {
        let pi = c.pi();
        let a = drift(c.z, &pi, c.theta_ij(), c.vi.0).norm();
        let bound = alpha0(&pi) * c.vi.0.abs() / c.z;
        prop_assert!(a <= bound * (1.0 + 1e-12) + 1e-300, "{a} > {bound}");
    }

    /// (29) against finite differences of (28).
    #[test]
    fn eq29_matches_the_geometry(c in case_strategy()) {
        let rel_at = |t: f64| {
            let l = pose_at(c.leader, c.vi.0, c.vi.1, t);
            let f = pose_at(c.follower, c.vj.0, c.vj.1, t);
            RelativePose::between(&Pose::new(l.0, l.1, l.2), &Pose::new(f.0, f.1, f.2))
        };
        let h = 1e-5;
        let (p, m) = (rel_at(h), rel_at(-h));
        let fd = [(p.x - m.x) / (2.0 * h), (p.y - m.y) / (2.0 * h), (p.theta - m.theta) / (2.0 * h)];
        let r = rel_at(0.0).rate(c.vi.0, c.vi.1, c.vj.0, c.vj.1);
        for (a, b) in [r.x, r.y, r.theta].iter().zip(fd) {
            prop_assert!((a - b).abs() <= 1e-7 * (1.0 + b.abs()));
        }
        // And the plant's inverse of (28) round-trips.
        let rel = rel_at(0.0);
        let leader = Pose::new(c.leader.0, c.leader.1, c.leader.2);
        let back = RelativePose::between(&leader, &rel.follower_pose(&leader));
        prop_assert!((back.x - rel.x).abs() < 1e-9 && (back.y - rel.y).abs() < 1e-9);
        prop_assert!((back.theta - rel.theta).abs() < 1e-12);
    }

    /// The plant's truth and the controller's model agree: along the plant's vector field,
    /// x' = alpha + beta(t) Phi(x) u in the gain mode and x' = alpha + Phi(x) [b_j, w_j] with
    /// the lag's output in the lag mode.
    #[test]
    fn plant_output_rate_is_eq30_with_the_models_phi(
        c in case_strategy(), t in 0.0f64..100.0, u in (-0.5f64..0.5, -0.5f64..0.5), lag in any::<bool>()
    ) {
        let mode = if lag { ActuatorMode::Lag } else { ActuatorMode::Gain };
        let mut p = FormationParams::<f64>::paper(Scenario::Constant, mode);
        p.camera.z_i = c.z;
        p.leader = asmc_plants::LeaderProfile::Constant { b: c.vi.0, w: c.vi.1 };
        p.lose_outside_box = false;
        let plant = FormationPlant::new(p).unwrap();
        let mut s = plant.initial_state();
        s.leader = Pose::new(c.leader.0, c.leader.1, c.leader.2);
        s.follower = Pose::new(c.follower.0, c.follower.1, c.follower.2);
        let u = Vector2::new(u.0, u.1);
        s = plant.apply_command(t, &s, &u);
        s.velocity = Vector2::new(c.vj.0, c.vj.1);
        let d = plant.derivative(t, &s);
        let h = 1e-6;
        let fd = (plant.output(t, &s.axpy(h, &d)).unwrap() - plant.output(t, &s.axpy(-h, &d)).unwrap()) / (2.0 * h);
        let model = FormationModel::new(c.z, p.camera.pi_d, 0.5).unwrap();
        let x = plant.output(t, &s).unwrap();
        let input = if lag { s.velocity } else { u * p.actuator.beta.value(t) };
        let expect = drift(c.z, &(x + p.camera.pi_d), c.theta_ij(), c.vi.0) + model.regressor(&x) * input;
        prop_assert!(close(&expect, &fd, 1e-5), "{expect:?} vs {fd:?}");
        prop_assert!((model.alpha0(&x) - alpha0(&c.pi())).abs() < 1e-12 * (1.0 + alpha0(&c.pi())));
    }
}

/// A wrong sign anywhere in (30) would be caught: the check above is not vacuous.
#[test]
fn finite_difference_check_detects_a_sign_error() {
    let c = Case::new(
        (1.4, 0.3, 0.6),
        0.4,
        (1.0, -2.0),
        0.25,
        (0.1, 0.07),
        (0.2, -0.1),
    );
    let pi = c.pi();
    let vj = Vector2::new(c.vj.0, c.vj.1);
    let good = image_rate(c.z, &pi, c.theta_ij(), c.vi.0, &vj);
    let bad = -drift(c.z, &pi, c.theta_ij(), c.vi.0) + regressor(c.z, &pi) * vj;
    let fd = c.fd_rate();
    assert!(close(&good, &fd, 1e-6));
    assert!(!close(&bad, &fd, 1e-3));
}

/// The model evaluates (30)'s Phi at pi = x + pi_d, not at x.
#[test]
fn model_regressor_is_evaluated_at_pi() {
    let m = FormationModel::<f64>::paper();
    let x = Vector2::new(0.05, -0.02);
    let pi = x + m.pi_d();
    assert_eq!(m.regressor(&x), regressor(0.25, &pi));
    assert_eq!(m.alpha0(&x), alpha0(&pi));
    assert_eq!(m.beta_lo(), 0.5);
    assert_eq!(m.with_beta_lo(0.7).unwrap().beta_lo(), 0.7);
}
