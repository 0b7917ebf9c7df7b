//! The sampling pre-flight: the issue's case (a 3-state rigid-body velocity loop under law (9)
//! with eta 2, rho 1, eps 0.05 at 100 Hz, which left its box within the first samples) is
//! refused with its numbers; and
//! whenever the pre-flight passes, the first hold of a sampled run stays inside the box (the
//! only hold it guarantees). The worst-side prediction, a moving box and the gain jump on the
//! last hold are checked against hand computations.
use asmc_constraints::{FunnelMap, LogisticBox};
use asmc_core::controller::{PreflightConfig, PreflightError, PreflightWarning};
use asmc_core::{
    leakage_law, ControlError, FeedbackController, FnModel, Gain, GainContext, GainLaw,
    LeakageLawParams,
};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use proptest::prelude::*;

const INERTIA: [f64; 3] = [0.010, 0.012, 0.015];

/// The rigid body's rate loop: `J wdot = -w x J w + tau`, so `x = w`, `Phi = J^{-1}`,
/// `alpha = -J^{-1}(w x J w)`, `beta = 1`.
fn rigid_body_rate(x: &Vector3<f64>) -> Vector3<f64> {
    let j = Matrix3::from_diagonal(&Vector3::from(INERTIA));
    -(j.try_inverse().unwrap() * x.cross(&(j * x)))
}

/// The issue's friction point 7, reproduced: law (9) with eta 2, rho 1, eps 0.05 on a
/// 3-state rigid-body rate loop at 100 Hz, started 0.1 from a wall. The loop's gain jumps by
/// three orders of magnitude in the first Euler step and the state leaves the box in the
/// second hold; the pre-flight refuses the rate at that step, with the numbers.
#[test]
fn the_issues_gains_at_100_hz_are_refused_with_the_numbers() {
    let j_inv = Matrix3::from_diagonal(&Vector3::from(INERTIA).map(|v| 1.0 / v));
    let model = FnModel::new(
        move |_x: &Vector3<f64>| j_inv,
        |x: &Vector3<f64>| 5.0 * x.norm_squared(),
        0.8,
    )
    .unwrap();
    let boxed = LogisticBox::new(Vector3::repeat(-1.0), Vector3::repeat(1.0)).unwrap();
    let p = LeakageLawParams {
        omega: Vector3::repeat(0.2),
        mu: 1.0,
        gamma: Matrix3::identity() * 0.0005,
        eta: 2.0,
        rho: 1.0,
        eps: 0.05,
        kbar0: 0.01,
    };
    let law = leakage_law(model, boxed, &p).unwrap();
    let x0 = Vector3::new(0.9, -0.7, 0.5);
    // What a sampled loop does: RK4 over each hold (8 steps), the controller stepped by Euler.
    let dt = 0.01;
    let (mut x, mut s) = (x0, law.initial_state(0.0, &x0).unwrap());
    let mut gains = Vec::new();
    let mut left_at = None;
    'run: for k in 0..10 {
        let t = k as f64 * dt;
        let (ev, next) = law.step(t, &x, &s, dt).unwrap();
        gains.push(ev.signals.gain.magnitude(&ev.signals.e));
        let f = |x: &Vector3<f64>| rigid_body_rate(x) + j_inv * ev.u;
        let h = dt / 8.0;
        for i in 0..8 {
            let k1 = f(&x);
            let k2 = f(&(x + k1 * (h / 2.0)));
            let k3 = f(&(x + k2 * (h / 2.0)));
            let k4 = f(&(x + k3 * h));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            if x.amax() >= 1.0 {
                left_at = Some(t + (i + 1) as f64 * h);
                break 'run;
            }
        }
        s = next;
    }
    let left_at = left_at.expect("the loop leaves the box");
    assert!(left_at <= 0.02, "left at {left_at}");
    assert!(gains[1] > 1000.0 * gains[0], "{gains:?}");
    // The pre-flight says so before any run: beta = 1, and ||alpha|| <= ||J^-1|| ||J|| ||w||^2
    // = 1.5 ||w||^2 = alpha0(w) alpha_bar with alpha_bar = 0.3.
    let cfg = PreflightConfig::new(100.0, 0.3, 1.0).unwrap();
    match law.preflight(0.0, &x0, &cfg) {
        Err(PreflightError::LeavesBox {
            step,
            channel,
            move_bound,
            distance,
            fs,
            ..
        }) => {
            assert_eq!((step, channel, fs), (1, 0, 100.0));
            assert!(move_bound > distance, "{move_bound} vs {distance}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    // At 1 kHz with the paper's slow adaptation the same loop passes.
    let slow = LeakageLawParams {
        eta: 0.025,
        rho: 500.0,
        eps: 0.1,
        ..p
    };
    let law = leakage_law(*law.model(), *law.map(), &slow).unwrap();
    let ok = law
        .preflight(0.0, &x0, &PreflightConfig::new(1000.0, 0.3, 1.0).unwrap())
        .unwrap();
    assert!(ok.worst_wall_ratio < 1.0);
}

#[test]
fn the_step_rule_and_the_bounds_are_checked_first() {
    let model = FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |_x: &Vector2<f64>| 0.0,
        0.5,
    )
    .unwrap();
    let boxed = LogisticBox::new(Vector2::repeat(-1.0), Vector2::repeat(1.0)).unwrap();
    let law = leakage_law(model, boxed, &LeakageLawParams::paper()).unwrap();
    let x0 = Vector2::new(0.1, 0.1);
    // rho eta = 12.5: a forward-Euler step at 10 Hz makes Kbar negative.
    let e = law.preflight(0.0, &x0, &PreflightConfig::new(10.0, 0.1, 1.0).unwrap());
    assert!(
        matches!(e, Err(PreflightError::Parameter(ref p)) if p.name() == "fs"),
        "{e:?}"
    );
    let e = law.preflight(0.0, &x0, &PreflightConfig::new(30.0, 0.1, 0.4).unwrap());
    assert!(
        matches!(e, Err(PreflightError::Parameter(ref p)) if p.name() == "beta_hi"),
        "{e:?}"
    );
    assert!(e.unwrap_err().to_string().contains("beta_lo"));
    let cfg = PreflightConfig::new(30.0, 0.1, 1.0).unwrap();
    assert_eq!(cfg.with_steps(0).unwrap_err().name(), "steps");
    assert_eq!(
        cfg.with_warn_fraction(0.0).unwrap_err().name(),
        "warn_fraction"
    );
    assert_eq!(
        cfg.with_warn_fraction(f64::NAN).unwrap_err().name(),
        "warn_fraction"
    );
    assert_eq!(
        cfg.with_max_gain_ratio(0.5).unwrap_err().name(),
        "max_gain_ratio"
    );
    assert_eq!(
        cfg.with_max_gain_ratio(f64::INFINITY).unwrap_err().name(),
        "max_gain_ratio"
    );
    assert_eq!(
        PreflightConfig::new(30.0, -1.0, 1.0).unwrap_err().name(),
        "alpha_bar"
    );
    assert_eq!(
        PreflightConfig::new(30.0, 0.1, 0.0).unwrap_err().name(),
        "beta_hi"
    );
}

/// A tighter warning threshold turns the paper-like pass into a warning with its numbers.
#[test]
fn a_close_wall_warns() {
    let model = FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |_x: &Vector2<f64>| 0.0,
        0.5,
    )
    .unwrap();
    let boxed = LogisticBox::new(Vector2::repeat(-1.0), Vector2::repeat(1.0)).unwrap();
    let law = leakage_law(model, boxed, &LeakageLawParams::paper()).unwrap();
    let x0 = Vector2::new(0.9, 0.0);
    let cfg = PreflightConfig::new(30.0, 0.5, 1.0).unwrap();
    let report = law.preflight(0.0, &x0, &cfg).unwrap();
    assert!(
        report.worst_wall_ratio > 0.1 && report.worst_wall_ratio < 1.0,
        "{report:?}"
    );
    let tight = cfg.with_warn_fraction(0.1).unwrap();
    match law.preflight(0.0, &x0, &tight).unwrap().warning {
        Some(PreflightWarning::NearWall {
            step: 0,
            channel: 0,
            move_bound,
            distance,
            ..
        }) => {
            assert!(move_bound > 0.1 * distance && move_bound < distance);
        }
        other => panic!("expected a near-wall warning, got {other:?}"),
    }
}

fn cases() -> u32 {
    std::env::var("ASMC_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        // About half the drawn loops are refused or rejected: allow for it.
        max_global_rejects: 8 * cases(),
        ..ProptestConfig::default()
    })]

    /// Whenever the pre-flight passes, a sampled run on a plant that meets the bounds stays
    /// inside the box over the first hold: the guarantee of the pre-flight (its module's
    /// "Limits"; later holds follow one predicted point and are not guaranteed, so they are
    /// not asserted). The plant has a constant `Phi` (`alpha0 = 0`, so `h = 1`), and over the
    /// hold a constant `alpha` on the bound `||alpha|| = alpha_bar` and a constant `beta` in
    /// `[beta_lo, beta_hi]`: the drawn pair and every extreme one (`beta_lo`, `beta_hi`;
    /// `alpha` along each axis, both signs). Its state moves on a straight line over the hold,
    /// so the hold's end is where it could leave the (convex) box.
    #[test]
    fn a_passed_preflight_keeps_the_first_hold_inside(
        fs in 10.0f64..400.0,
        eta in 0.01f64..5.0,
        rho_eta in 0.01f64..0.9,
        eps in 0.02f64..0.5,
        kbar0 in 0.001f64..2.0,
        omega in 0.05f64..2.0,
        phi in prop::array::uniform4(-1.0f64..1.0),
        alpha_dir in prop::array::uniform2(-1.0f64..1.0),
        alpha_bar in 0.0f64..2.0,
        beta_frac in 0.0f64..1.0,
        half in prop::array::uniform2(0.1f64..2.0),
        x_frac in prop::array::uniform2(-0.95f64..0.95),
    ) {
        let phi = Matrix2::new(1.0 + phi[0], phi[1], phi[2], 1.0 + phi[3]);
        prop_assume!(phi.determinant().abs() > 0.2);
        let (beta_lo, beta_hi) = (0.5, 1.5);
        let model = FnModel::new(move |_x: &Vector2<f64>| phi, |_x: &Vector2<f64>| 0.0, beta_lo).unwrap();
        let upper = Vector2::new(half[0], half[1]);
        let boxed = LogisticBox::new(-upper, upper).unwrap();
        let p = LeakageLawParams {
            omega: Vector2::repeat(omega),
            mu: 1.0,
            gamma: Matrix2::identity() * 0.01,
            eta,
            rho: rho_eta * fs / eta,
            eps,
            kbar0,
        };
        let law = leakage_law(model, boxed, &p).unwrap();
        let x0 = Vector2::new(x_frac[0] * half[0], x_frac[1] * half[1]);
        let cfg = PreflightConfig::new(fs, alpha_bar, beta_hi).unwrap();
        prop_assume!(law.preflight(0.0, &x0, &cfg).is_ok());
        let dt = 1.0 / fs;
        let s = law.initial_state(0.0, &x0).unwrap();
        let (ev, _) = law.step(0.0, &x0, &s, dt).unwrap();
        let dir = Vector2::from(alpha_dir);
        let drawn = if dir.norm() > 0.0 { dir * (alpha_bar / dir.norm()) } else { dir };
        let alphas = [
            drawn,
            Vector2::new(alpha_bar, 0.0),
            Vector2::new(-alpha_bar, 0.0),
            Vector2::new(0.0, alpha_bar),
            Vector2::new(0.0, -alpha_bar),
        ];
        let betas = [beta_lo + beta_frac * (beta_hi - beta_lo), beta_lo, beta_hi];
        for alpha in alphas {
            for beta in betas {
                let x = x0 + (alpha + phi * ev.u * beta) * dt;
                prop_assert!(x.iter().zip(upper.iter()).all(|(v, u)| v.abs() < *u),
                    "left the box at the end of hold 0: x = {x}, box +-{upper}, alpha {alpha}, beta {beta}");
            }
        }
    }
}

/// A model with `Phi = I`, `alpha0 = 0` and `beta_lo = 0.5`.
fn unit_model() -> impl asmc_core::Model<f64, 2> + Copy {
    FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |_x: &Vector2<f64>| 0.0,
        0.5,
    )
    .unwrap()
}

/// Rule 5: the next sample is the end of the reachable interval nearer its wall. From
/// `x0 = (0.6, -0.2)` the law drives channel 0 away from its nearer (upper) wall: the worst
/// side there is the slowest drive, `beta_lo`, plus the perturbation toward the wall, not
/// `beta_hi` (the point farthest from it). From that point the second hold can reach the
/// wall, and the pre-flight refuses at step 1 with the hand-computed distance; from the
/// `beta_hi` point it would have passed.
#[test]
fn the_next_sample_is_predicted_on_the_worst_side() {
    let boxed = LogisticBox::new(Vector2::repeat(-1.0), Vector2::repeat(1.0)).unwrap();
    let p = LeakageLawParams {
        kbar0: 0.2,
        ..LeakageLawParams::paper()
    };
    let law = leakage_law(unit_model(), boxed, &p).unwrap();
    let x0 = Vector2::new(0.6, -0.2);
    let (fs, alpha_bar, beta_lo, beta_hi) = (15.0, 3.0, 0.5, 1.5);
    let dt = 1.0 / fs;
    let cfg = PreflightConfig::new(fs, alpha_bar, beta_hi)
        .unwrap()
        .with_steps(2)
        .unwrap();
    // By hand: hold 0 from x0, then hold 1 from the worst-side point.
    let s0 = law.initial_state(0.0, &x0).unwrap();
    let (ev0, s1) = law.step(0.0, &x0, &s0, dt).unwrap();
    let d = ev0.u; // Phi = I
    assert!(
        d[0] < 0.0,
        "the law drives channel 0 away from its upper wall: {d}"
    );
    let mut x1 = x0;
    for i in 0..2 {
        let (slow, fast) = (beta_lo * d[i], beta_hi * d[i]);
        let low_end = x0[i] + dt * (slow.min(fast) - alpha_bar);
        let high_end = x0[i] + dt * (slow.max(fast) + alpha_bar);
        x1[i] = if 1.0 - high_end < low_end + 1.0 {
            high_end
        } else {
            low_end
        };
    }
    assert_eq!(x1[0], x0[0] + dt * (beta_lo * d[0] + alpha_bar));
    let (ev1, _) = law.step(dt, &x1, &s1, dt).unwrap();
    let move_at = |u: f64| dt * (alpha_bar + beta_hi * u.abs());
    match law.preflight(0.0, &x0, &cfg) {
        Err(PreflightError::LeavesBox {
            step: 1,
            channel: 0,
            move_bound,
            distance,
            ..
        }) => {
            assert!(
                (distance - (1.0 - x1[0])).abs() < 1e-12,
                "{distance} vs {x1}"
            );
            assert!((move_bound - move_at(ev1.u[0])).abs() < 1e-12);
        }
        other => panic!("expected a refusal at step 1, got {other:?}"),
    }
    // From the beta_hi point (what a prediction with beta_hi alone gives) hold 1 passes.
    let mut hi = x1;
    hi[0] = x0[0] + dt * (beta_hi * d[0] + alpha_bar);
    let (ev_hi, _) = law.step(dt, &hi, &s1, dt).unwrap();
    assert!(move_at(ev_hi.u[0]) < 1.0 - hi[0]);
}

/// A moving box is read over the whole hold: a funnel that shrinks past the state within the
/// first hold is refused at step 0 although the state is far inside the funnel at `t = 0`.
#[test]
fn a_funnel_that_shrinks_past_the_state_within_a_hold_is_refused() {
    let s = Vector2::repeat(1.0);
    // rho(t) = 0.9 exp(-50 t) + 0.1: the walls at +-1 at t = 0, +-0.174 at t = 0.05.
    let funnel = FunnelMap::new(s, s, 1.0, 0.1, 50.0).unwrap();
    let law = leakage_law(unit_model(), funnel, &LeakageLawParams::paper()).unwrap();
    let x0 = Vector2::new(0.5, 0.0);
    match law.preflight(0.0, &x0, &PreflightConfig::new(20.0, 0.1, 1.5).unwrap()) {
        Err(PreflightError::LeavesBox {
            step: 0,
            channel: 0,
            distance,
            ..
        }) => {
            let wall = 0.9 * (-50.0f64 * 0.05).exp() + 0.1;
            assert!((distance - (wall - 0.5)).abs() < 1e-9, "{distance}");
        }
        other => panic!("expected a refusal at step 0, got {other:?}"),
    }
    // A slowly moving funnel passes from the same state.
    let slow = FunnelMap::new(s, s, 1.0, 0.1, 0.01).unwrap();
    let law = leakage_law(unit_model(), slow, &LeakageLawParams::paper()).unwrap();
    assert!(law
        .preflight(0.0, &x0, &PreflightConfig::new(20.0, 0.1, 1.5).unwrap())
        .is_ok());
}

/// Rule 4 on the last hold: with one step followed, the gain formed at the sample after it is
/// compared too (the issue's loop: its gain jumps by three orders of magnitude in the first
/// Euler step).
#[test]
fn the_gain_jump_of_the_last_hold_warns() {
    let j_inv = Matrix3::from_diagonal(&Vector3::from(INERTIA).map(|v| 1.0 / v));
    let model = FnModel::new(
        move |_x: &Vector3<f64>| j_inv,
        |x: &Vector3<f64>| 5.0 * x.norm_squared(),
        0.8,
    )
    .unwrap();
    let boxed = LogisticBox::new(Vector3::repeat(-1.0), Vector3::repeat(1.0)).unwrap();
    let p = LeakageLawParams {
        omega: Vector3::repeat(0.2),
        mu: 1.0,
        gamma: Matrix3::identity() * 0.0005,
        eta: 2.0,
        rho: 1.0,
        eps: 0.05,
        kbar0: 0.01,
    };
    let law = leakage_law(model, boxed, &p).unwrap();
    let cfg = PreflightConfig::new(100.0, 0.3, 1.0)
        .unwrap()
        .with_steps(1)
        .unwrap()
        .with_warn_fraction(1.0)
        .unwrap();
    let report = law
        .preflight(0.0, &Vector3::new(0.9, -0.7, 0.5), &cfg)
        .unwrap();
    match report.warning {
        Some(PreflightWarning::GainJump {
            step: 1, from, to, ..
        }) => {
            assert!(to > 1000.0 * from, "{from} -> {to}");
        }
        other => panic!("expected a gain jump at step 1, got {other:?}"),
    }
    assert!(report.worst_gain_ratio > 1000.0, "{report:?}");
}

/// A gain that starts at zero: `K_1 / K_0` has no value, so the jump is measured against the
/// absolute `gain_floor` (default 0: any growth from zero warns).
#[derive(Debug, Clone, Copy)]
struct RampGain {
    rate: f64,
}

impl GainLaw<f64, 2> for RampGain {
    type State = f64;
    type Error = ControlError;
    fn initial_state(&self) -> f64 {
        0.0
    }
    fn gain(&self, _ctx: &GainContext<f64, 2>, k: &f64) -> Result<Gain<f64, 2>, ControlError> {
        Ok(Gain::Scalar(*k))
    }
    fn state_derivative(&self, _ctx: &GainContext<f64, 2>, _k: &f64) -> f64 {
        self.rate
    }
}

#[test]
fn a_gain_growing_from_zero_is_measured_against_the_floor() {
    let boxed = LogisticBox::new(Vector2::repeat(-1.0), Vector2::repeat(1.0)).unwrap();
    let law = leakage_law(unit_model(), boxed, &LeakageLawParams::paper())
        .unwrap()
        .with_gain(RampGain { rate: 3.0 });
    let x0 = Vector2::new(0.1, 0.1);
    // K_0 = 0, K_1 = 3 dt = 0.1 at 30 Hz.
    let cfg = PreflightConfig::new(30.0, 0.1, 1.0)
        .unwrap()
        .with_steps(1)
        .unwrap();
    let report = law.preflight(0.0, &x0, &cfg).unwrap();
    match report.warning {
        Some(PreflightWarning::GainJump {
            step: 1, from, to, ..
        }) => assert_eq!((from, to), (0.0, 3.0 / 30.0)),
        other => panic!("expected a jump from zero, got {other:?}"),
    }
    assert_eq!(report.worst_gain_ratio, f64::INFINITY);
    // With a floor of 0.1, K_1 = 0.1 is a ratio of 1: no warning.
    let floored = cfg.with_gain_floor(0.1).unwrap();
    let report = law.preflight(0.0, &x0, &floored).unwrap();
    assert_eq!(report.warning, None, "{report:?}");
    assert!((report.worst_gain_ratio - 1.0).abs() < 1e-12, "{report:?}");
    assert_eq!(cfg.with_gain_floor(-1.0).unwrap_err().name(), "gain_floor");
    assert_eq!(
        cfg.with_gain_floor(f64::NAN).unwrap_err().name(),
        "gain_floor"
    );
}
