//! The formation plant's closed-form flow (`Plant::exact_flow`, `gain` actuator): it agrees
//! with a fine RK4 integration of `Plant::derivative` over random poses, speeds (`w` zero and
//! tiny included), `beta` profiles and segment lengths; it composes; `sinc` and
//! `BetaProfile::integral` are right at and near their removable points; the lag modes are
//! refused; `latch_command`, the in-place latch the exact-flow loop uses, is `apply_command`.

use asmc_core::sim::{integrate, Integrator, StepStats};
use asmc_core::Plant;
use asmc_plants::formation::kinematics::sinc;
use asmc_plants::{
    ActuatorMode, BetaProfile, FormationParams, FormationPlant, FormationState, LeaderProfile,
    Pose, Scenario,
};
use nalgebra::Vector2;
use proptest::prelude::*;

fn plant(b_i: f64, w_i: f64, beta: BetaProfile<f64>) -> FormationPlant<f64> {
    let mut p = FormationParams::paper(Scenario::Constant, ActuatorMode::Gain);
    p.leader = LeaderProfile::Constant { b: b_i, w: w_i };
    p.actuator.beta = beta;
    FormationPlant::new(p).unwrap()
}

fn state(
    p: &FormationPlant<f64>,
    leader: Pose<f64>,
    follower: Pose<f64>,
    u: [f64; 2],
) -> FormationState<f64> {
    let mut s = p.initial_state();
    s.leader = leader;
    s.follower = follower;
    s.active = Vector2::new(u[0], u[1]);
    s
}

/// RK4 of the plant's own vector field, `steps` equal steps.
fn rk4(
    p: &FormationPlant<f64>,
    t0: f64,
    t1: f64,
    s: FormationState<f64>,
    steps: f64,
) -> FormationState<f64> {
    let m = Integrator::Rk4 {
        max_step: (t1 - t0) / steps,
    };
    let (mut h, mut stats) = (0.0, StepStats::default());
    integrate(
        &m,
        t0,
        t1,
        s,
        &mut h,
        &mut stats,
        |t, y: &FormationState<f64>| Ok::<_, ()>(p.derivative(t, y)),
        |_, _| Ok(false),
    )
    .unwrap()
}

fn flowed(
    p: &FormationPlant<f64>,
    t0: f64,
    t1: f64,
    s: FormationState<f64>,
) -> FormationState<f64> {
    let mut y = s;
    p.exact_flow(t0, t1, &mut y).unwrap();
    y
}

fn poses(s: &FormationState<f64>) -> [f64; 6] {
    [
        s.leader.x,
        s.leader.y,
        s.leader.theta,
        s.follower.x,
        s.follower.y,
        s.follower.theta,
    ]
}

/// Largest difference of the poses relative to the displacement scale `1 + |start|`.
fn distance(a: &FormationState<f64>, b: &FormationState<f64>, start: &FormationState<f64>) -> f64 {
    let (a, b, s) = (poses(a), poses(b), poses(start));
    (0..6)
        .map(|i| (a[i] - b[i]).abs() / (1.0 + s[i].abs()))
        .fold(0.0, f64::max)
}

fn angular() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1e-12), Just(-1e-12), -3.0..3.0f64,]
}

fn pose() -> impl Strategy<Value = Pose<f64>> {
    (-10.0..10.0f64, -10.0..10.0f64, -7.0..7.0f64).prop_map(|(x, y, th)| Pose::new(x, y, th))
}

fn beta() -> impl Strategy<Value = BetaProfile<f64>> {
    (
        0.5..1.5f64,
        -0.45..0.45f64,
        prop_oneof![Just(0.0), Just(1e-9), 0.0..5.0f64],
    )
        .prop_map(|(mean, amplitude, omega)| BetaProfile {
            mean,
            amplitude,
            omega,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The flow is the solution of the plant's ODE: a 4,000-step RK4 of `derivative` agrees
    /// to 1e-10 of the pose scale, straight lines (w = 0) and near-straight ones included.
    #[test]
    fn the_flow_agrees_with_a_fine_rk4(
        leader in pose(),
        follower in pose(),
        b_i in -2.0..2.0f64,
        w_i in angular(),
        b_j in -2.0..2.0f64,
        w_j in angular(),
        beta in beta(),
        t0 in 0.0..200.0f64,
        span in prop_oneof![1e-6..1e-3f64, 1e-3..0.5f64],
    ) {
        let p = plant(b_i, w_i, beta);
        let s = state(&p, leader, follower, [b_j, w_j]);
        let exact = flowed(&p, t0, t0 + span, s);
        let fine = rk4(&p, t0, t0 + span, s, 4000.0);
        let d = distance(&exact, &fine, &s);
        prop_assert!(d <= 1e-10, "distance {d:e}: {exact:?} against {fine:?}");
        // The discrete part and the lag's velocity are left alone.
        prop_assert_eq!(exact.active, s.active);
        prop_assert_eq!(exact.velocity, s.velocity);
        prop_assert_eq!(exact.queue, s.queue);
    }

    /// `flow(t0, t2) = flow(t1, t2) o flow(t0, t1)` to round-off, for any split point.
    #[test]
    fn the_flow_composes(
        leader in pose(),
        follower in pose(),
        b_i in -2.0..2.0f64,
        w_i in angular(),
        b_j in -2.0..2.0f64,
        w_j in angular(),
        beta in beta(),
        t0 in 0.0..200.0f64,
        span in 1e-6..0.5f64,
        split in 0.0..1.0f64,
    ) {
        let p = plant(b_i, w_i, beta);
        let s = state(&p, leader, follower, [b_j, w_j]);
        let (t1, t2) = (t0 + split * span, t0 + span);
        let whole = flowed(&p, t0, t2, s);
        let composed = flowed(&p, t1, t2, flowed(&p, t0, t1, s));
        let d = distance(&whole, &composed, &s);
        prop_assert!(d <= 1e-13, "distance {d:e}");
        // An empty span is the identity, and the backward flow the inverse.
        prop_assert_eq!(flowed(&p, t0, t0, s), s);
        let back = flowed(&p, t2, t0, whole);
        let d = distance(&back, &s, &s);
        prop_assert!(d <= 1e-13, "back: distance {d:e}");
    }

    /// `latch_command` (in place, what the exact-flow loop uses) is `apply_command` bit for bit,
    /// in every actuator mode, with commands in flight and around the leader's step.
    #[test]
    fn latching_in_place_is_applying(
        mode in prop::sample::select(vec![ActuatorMode::Lag, ActuatorMode::Gain, ActuatorMode::LagBeta]),
        commands in prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 1..6),
        t0 in 0.0..80.0f64,
    ) {
        let p = FormationPlant::<f64>::paper(Scenario::Varying, mode);
        let mut applied = p.initial_state();
        let mut latched = applied;
        for (k, (b, w)) in commands.iter().enumerate() {
            let t = t0 + k as f64 / 30.0;
            let u = Vector2::new(*b, *w);
            applied = p.apply_command(t, &applied, &u);
            p.latch_command(t, &mut latched, &u);
            prop_assert_eq!(applied, latched);
        }
    }

    /// Below the threshold `sinc` is its series; it equals `sin(x) / x` to round-off there and
    /// is even.
    #[test]
    fn sinc_is_sin_over_x(x in prop_oneof![1e-9..1e-3f64, 1e-3..0.1f64, 0.1..10.0f64]) {
        let direct = x.sin() / x;
        prop_assert!((sinc(x) - direct).abs() <= 2.0 * f64::EPSILON, "{x:e}");
        prop_assert_eq!(sinc(-x), sinc(x));
    }

    /// `int beta dt` against the cosine form where that has no cancellation, and against a
    /// composite Simpson rule.
    #[test]
    fn the_beta_integral_is_right(beta in beta(), t0 in 0.0..200.0f64, span in 1e-4..2.0f64) {
        let t1 = t0 + span;
        let i = beta.integral(t0, t1);
        let n = 2000;
        let h = span / n as f64;
        let simpson = (0..=n)
            .map(|k| {
                let w = if k == 0 || k == n { 1.0 } else if k % 2 == 1 { 4.0 } else { 2.0 };
                w * beta.value(t0 + k as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0;
        prop_assert!((i - simpson).abs() <= 1e-12 * span, "{i} against {simpson}");
        if beta.omega > 1e-3 && span > 0.1 {
            let cosine = beta.mean * span
                + beta.amplitude * ((beta.omega * t0).cos() - (beta.omega * t1).cos()) / beta.omega;
            prop_assert!((i - cosine).abs() <= 1e-12 * (1.0 + t1), "{i} against {cosine}");
        }
    }
}

#[test]
fn sinc_at_zero_and_at_the_threshold() {
    assert_eq!(sinc(0.0_f64), 1.0);
    assert_eq!(sinc(0.0_f32), 1.0);
    // Both sides of the threshold agree to round-off.
    // Just below the threshold (the series) and at it (sin(x) / x): both sin(x) / x to
    // round-off.
    let at = 0.1_f64;
    let below = f64::from_bits(at.to_bits() - 1);
    for x in [below, at] {
        assert!((sinc(x) - x.sin() / x).abs() <= 2.0 * f64::EPSILON, "{x:e}");
    }
    // A straight line at w = 0: b ds along the heading.
    let p = Pose::new(1.0, 2.0, 0.5);
    let q = p.flowed(2.0, 0.0, 3.0);
    assert!((q.x - (1.0 + 6.0 * 0.5f64.cos())).abs() < 1e-15);
    assert!((q.y - (2.0 + 6.0 * 0.5f64.sin())).abs() < 1e-15);
    assert_eq!(q.theta, 0.5);
    // A half circle of radius b / w: from (0, 0) heading +x to (0, 2 b / w) heading -x.
    let c = Pose::new(0.0, 0.0, 0.0).flowed(1.0, 2.0, std::f64::consts::FRAC_PI_2);
    assert!(c.x.abs() < 1e-15 && (c.y - 1.0).abs() < 1e-15);
    assert_eq!(c.theta, std::f64::consts::PI);
}

#[test]
fn the_lag_modes_have_no_exact_flow() {
    for mode in [ActuatorMode::Lag, ActuatorMode::LagBeta] {
        let p = FormationPlant::<f64>::paper(Scenario::Constant, mode);
        let mut s = p.initial_state();
        let before = s;
        let e = p.exact_flow(0.0, 0.1, &mut s).unwrap_err();
        assert!(e.reason.contains("gain"), "{e}");
        assert_eq!(s, before);
        // Also for an empty span: the answer does not depend on the span.
        assert!(p.exact_flow(0.0, 0.0, &mut s).is_err());
    }
    let p = FormationPlant::<f64>::paper(Scenario::Varying, ActuatorMode::Gain);
    let mut s = p.initial_state();
    assert!(p.exact_flow(0.0, 0.0, &mut s).is_ok());
}

/// Both sides of the leader's step: a segment that ends at the step moves at the old
/// velocity, one that starts there at the new one (the simulator splits at the step).
#[test]
fn the_leader_moves_at_the_velocity_of_its_phase() {
    let p = FormationPlant::<f64>::paper(Scenario::Varying, ActuatorMode::Gain);
    let LeaderProfile::Step {
        b0,
        w0,
        t_step,
        b1,
        w1,
    } = p.params().leader
    else {
        panic!("the varying scenario has a step");
    };
    let s = p.initial_state();
    let t_a = t_step - 0.01;
    let before = flowed(&p, t_a, t_step, s);
    assert_eq!(before.leader, s.leader.flowed(b0, w0, t_step - t_a));
    let t_b = t_step + 0.01;
    let after = flowed(&p, t_step, t_b, s);
    assert_eq!(after.leader, s.leader.flowed(b1, w1, t_b - t_step));
    assert_ne!(before.leader, s.leader.flowed(b1, w1, t_step - t_a));
}
