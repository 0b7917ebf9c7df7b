//! The sampling pre-flight: the issue's case (a 3-state rigid-body velocity loop under law (9)
//! with eta 2, rho 1, eps 0.05 at 100 Hz, which left its box within the first samples) is
//! refused with its numbers; the paper's gains at 30 Hz pass on the formation's box; and
//! whenever the pre-flight passes, the first hold of a sampled run stays inside the box.
use asmc_constraints::LogisticBox;
use asmc_core::controller::{PreflightConfig, PreflightError, PreflightWarning};
use asmc_core::{leakage_law, FeedbackController, FnModel, LeakageLawParams};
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
    /// inside the box over the holds the pre-flight followed (3). The plant has a constant
    /// `Phi` (`alpha0 = 0`, so `h = 1`), and over each hold a constant `alpha` on the bound
    /// `||alpha|| = alpha_bar` and a constant `beta` in `[beta_lo, beta_hi]`, both drawn anew
    /// for every hold: its state moves on a straight line over each hold, so the ends of the
    /// holds are where it could leave the (convex) box.
    #[test]
    fn a_passed_preflight_keeps_the_first_holds_inside(
        fs in 10.0f64..400.0,
        eta in 0.01f64..5.0,
        rho_eta in 0.01f64..0.9,
        eps in 0.02f64..0.5,
        kbar0 in 0.001f64..2.0,
        omega in 0.05f64..2.0,
        phi in prop::array::uniform4(-1.0f64..1.0),
        alpha_dirs in prop::array::uniform3(prop::array::uniform2(-1.0f64..1.0)),
        alpha_bar in 0.0f64..2.0,
        beta_fracs in prop::array::uniform3(0.0f64..1.0),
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
        let (mut x, mut s) = (x0, law.initial_state(0.0, &x0).unwrap());
        for k in 0..cfg.steps() {
            // The adversary picks alpha (at the bound) and beta anew for every hold.
            let dir = Vector2::from(alpha_dirs[k]);
            let alpha = if dir.norm() > 0.0 { dir * (alpha_bar / dir.norm()) } else { dir };
            let beta = beta_lo + beta_fracs[k] * (beta_hi - beta_lo);
            let (ev, next) = law.step(k as f64 * dt, &x, &s, dt).unwrap();
            x += (alpha + phi * ev.u * beta) * dt;
            prop_assert!(x.iter().zip(upper.iter()).all(|(v, u)| v.abs() < *u),
                "left the box at the end of hold {k}: x = {x}, box +-{upper}");
            s = next;
        }
    }
}
