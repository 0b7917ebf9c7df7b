//! The simulator: integrators against closed forms, hold intervals, plant events, stop reasons,
//! controller-update modes and determinism.

mod common;
use asmc_constraints::LogisticBox;
use asmc_core::sim::{
    integrate, run_continuous, run_sampled, BoxMonitor, ContinuousConfig, ControllerUpdate,
    Integrator, Recorder, SampledConfig, StepStats, Stop,
};
use asmc_core::{
    leakage_law, ControlError, FnModel, LeakageLawParams, OutputLost, PerfectSensor, Plant,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

fn harmonic(method: Integrator<f64>, t1: f64) -> (Vector2<f64>, StepStats) {
    let mut h = 0.0;
    let mut stats = StepStats::default();
    let y = integrate::<f64, _, (), _, _>(
        &method,
        0.0,
        t1,
        Vector2::new(1.0, 0.0),
        &mut h,
        &mut stats,
        |_t, y| Ok(Vector2::new(y[1], -y[0])),
        |_t, _y| Ok(false),
    )
    .unwrap();
    (y, stats)
}

#[test]
fn rk4_converges_at_fourth_order() {
    let exact = Vector2::new(10f64.cos(), -10f64.sin());
    let e1 = (harmonic(Integrator::Rk4 { max_step: 0.1 }, 10.0).0 - exact).norm();
    let e2 = (harmonic(Integrator::Rk4 { max_step: 0.05 }, 10.0).0 - exact).norm();
    let order = (e1 / e2).log2();
    assert!(
        (order - 4.0).abs() < 0.2,
        "observed order {order} (errors {e1:e}, {e2:e})"
    );
}

#[test]
fn dopri5_meets_its_tolerance_and_adapts() {
    let exact = Vector2::new(10f64.cos(), -10f64.sin());
    for rtol in [1e-6, 1e-9] {
        let (y, stats) = harmonic(
            Integrator::Dopri5 {
                rtol,
                atol: rtol,
                max_step: 1.0,
            },
            10.0,
        );
        let err = (y - exact).norm();
        // Global error stays within a small multiple of the local tolerance over ~1.6 periods.
        assert!(err < 50.0 * rtol, "rtol {rtol}: error {err:e}");
        assert!(stats.accepted < 2000, "{stats:?}");
    }
    let loose = harmonic(
        Integrator::Dopri5 {
            rtol: 1e-4,
            atol: 1e-4,
            max_step: 1.0,
        },
        10.0,
    )
    .1;
    let tight = harmonic(
        Integrator::Dopri5 {
            rtol: 1e-10,
            atol: 1e-10,
            max_step: 1.0,
        },
        10.0,
    )
    .1;
    assert!(
        tight.accepted > 5 * loose.accepted,
        "{loose:?} vs {tight:?}"
    );
}

proptest! {
    #[test]
    fn exponential_decay_matches_closed_form(a in 0.1f64..5.0, y0 in -10f64..10.0, t1 in 0.1f64..3.0) {
        let mut h = 0.0;
        let mut st = StepStats::default();
        let m = Integrator::Dopri5 { rtol: 1e-10, atol: 1e-12, max_step: 0.5 };
        let y = integrate::<f64, f64, (), _, _>(&m, 0.0, t1, y0, &mut h, &mut st, |_t, y| Ok(-a * y), |_t, _| Ok(false)).unwrap();
        prop_assert!((y - y0 * (-a * t1).exp()).abs() <= 1e-8 * (1.0 + y0.abs()));
    }
}

/// `xdot = u` with a latched command and a scheduled event that doubles `x` at `t_event`.
#[derive(Debug, Clone, Copy)]
struct Integrator1 {
    t_event: f64,
}

impl Plant<f64, 1> for Integrator1 {
    type State = (nalgebra::Vector1<f64>, (nalgebra::Vector1<f64>, f64));
    fn derivative(&self, _t: f64, s: &Self::State) -> Self::State {
        (s.1 .0, (nalgebra::Vector1::zeros(), 0.0))
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &nalgebra::Vector1<f64>) -> Self::State {
        (s.0, (*u, s.1 .1))
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<nalgebra::Vector1<f64>, OutputLost> {
        Ok(s.0)
    }
    fn next_event(&self, t: f64, s: &Self::State) -> Option<f64> {
        (s.1 .1 == 0.0 && self.t_event > t).then_some(self.t_event)
    }
    fn on_event(&self, _t: f64, s: &Self::State) -> Self::State {
        (s.0 * 2.0, (s.1 .0, 1.0))
    }
}

#[test]
fn hold_intervals_and_events_are_integrated_exactly() {
    // A constant controller u = 1 (identity map, plain law with tiny gains would add noise, so
    // use a hand-written FeedbackController).
    struct Constant;
    impl asmc_core::FeedbackController<f64, 1> for Constant {
        type State = ();
        fn initial_state(
            &self,
            _t0: f64,
            _x0: &nalgebra::Vector1<f64>,
        ) -> Result<(), ControlError> {
            Ok(())
        }
        fn evaluate(
            &self,
            _t: f64,
            x: &nalgebra::Vector1<f64>,
            _s: &(),
        ) -> Result<asmc_core::Evaluation<f64, 1, ()>, ControlError> {
            let z = nalgebra::Vector1::zeros();
            Ok(asmc_core::Evaluation {
                u: nalgebra::Vector1::new(1.0),
                state: (),
                derivative: (),
                signals: asmc_core::Signals {
                    zeta: *x,
                    chi: *x,
                    sigma: *x,
                    kappa: z,
                    e: *x,
                    gain: asmc_core::Gain::Scalar(0.0),
                    h: 1.0,
                    f_norm: 1.0,
                    v: z,
                    restarted: false,
                    clamped: false,
                },
            })
        }
    }
    let plant = Integrator1 { t_event: 0.55 };
    let mut rec = Recorder::default();
    let cfg = SampledConfig::new(1.0, 10.0).unwrap();
    let out = run_sampled(
        &plant,
        &Constant,
        &mut PerfectSensor,
        &mut rec,
        (
            nalgebra::Vector1::new(0.0),
            (nalgebra::Vector1::zeros(), 0.0),
        ),
        &cfg,
    )
    .unwrap();
    assert_eq!(out.stop, Stop::Completed);
    assert_eq!(rec.rows.len(), 11);
    // x(t) = t before 0.55, then 2 * 0.55 + (t - 0.55).
    let last = rec.rows.last().unwrap();
    assert!((last.t - 1.0).abs() < 1e-12);
    assert!((last.x[0] - (1.1 + 0.45)).abs() < 1e-12, "{}", last.x[0]);
    let at = |t: f64| rec.rows.iter().find(|r| (r.t - t).abs() < 1e-9).unwrap().x[0];
    assert!((at(0.5) - 0.5).abs() < 1e-12);
    assert!((at(0.6) - 1.15).abs() < 1e-12);
}

fn law() -> asmc_core::LeakageLaw<f64, 2, impl asmc_core::Model<f64, 2> + Copy, LogisticBox<f64, 2>>
{
    common::fast_law9(1.0)
}

#[test]
fn forward_euler_and_integrated_hold_agree_to_first_order_in_the_period() {
    let plant = common::TestPlant {
        amp: 0.3,
        beta_min: 0.5,
    };
    let x0 = (Vector2::new(0.6, -0.4), Vector2::zeros());
    let diff = |fs: f64| {
        let mut a = Recorder::default();
        let mut b = Recorder::default();
        let mut cfg = SampledConfig::new(5.0, fs).unwrap();
        run_sampled(&plant, &law(), &mut PerfectSensor, &mut a, x0, &cfg).unwrap();
        cfg.update = ControllerUpdate::IntegratedOverHold;
        run_sampled(&plant, &law(), &mut PerfectSensor, &mut b, x0, &cfg).unwrap();
        a.rows
            .iter()
            .zip(&b.rows)
            .map(|(p, q)| (p.sigma - q.sigma).norm())
            .fold(0.0, f64::max)
    };
    let (d1, d2) = (diff(200.0), diff(400.0));
    println!("max |sigma_euler - sigma_hold|: {d1:e} at 200 Hz, {d2:e} at 400 Hz");
    assert!(d1 > 0.0, "the two modes must differ");
    let ratio = d1 / d2;
    assert!(
        (1.6..2.5).contains(&ratio),
        "difference should halve with the period: {d1:e} -> {d2:e}"
    );
}

#[test]
fn continuous_mode_matches_fine_sampling() {
    let plant = common::TestPlant {
        amp: 0.3,
        beta_min: 0.5,
    };
    let x0 = (Vector2::new(0.6, -0.4), Vector2::zeros());
    let mut c = Recorder::default();
    run_continuous(
        &plant,
        &law(),
        &mut c,
        x0,
        &ContinuousConfig::new(5.0, 0.01).unwrap(),
    )
    .unwrap();
    let mut s = Recorder::default();
    run_sampled(
        &plant,
        &law(),
        &mut PerfectSensor,
        &mut s,
        x0,
        &SampledConfig::new(5.0, 2000.0).unwrap(),
    )
    .unwrap();
    let xc = c.rows.last().unwrap().x;
    let xs = s.rows.last().unwrap().x;
    assert!((xc - xs).norm() < 2e-3, "{xc} vs {xs}");
}

/// The end of the first RK4 step of the 2 Hz loop of
/// `monitor_and_controller_errors_stop_with_time`, where the exit was reported before event
/// location.
const FIRST_STEP_END: f64 = 0.125;

#[test]
fn monitor_and_controller_errors_stop_with_time() {
    // Law with a tiny box that the perturbation pushes x out of between samples at a low rate.
    let model = FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |_x: &Vector2<f64>| 0.0,
        0.5,
    )
    .unwrap();
    let bx = LogisticBox::new(Vector2::new(-0.05, -0.05), Vector2::new(0.05, 0.05)).unwrap();
    // A 2 Hz loop needs rho eta < 2 for forward Euler to keep Kbar > 0.
    let mut p = LeakageLawParams::paper();
    p.rho = 1.0;
    p.eta = 1.0;
    let l = leakage_law(model, bx, &p).unwrap();
    let plant = common::TestPlant {
        amp: 2.0,
        beta_min: 0.5,
    };
    let mut cfg = SampledConfig::new(10.0, 2.0).unwrap();
    cfg.monitor =
        Some(BoxMonitor::new(Vector2::new(-0.05, -0.05), Vector2::new(0.05, 0.05)).unwrap());
    let out = run_sampled(
        &plant,
        &l,
        &mut PerfectSensor,
        &mut (),
        (Vector2::new(0.0, 0.0), Vector2::zeros()),
        &cfg,
    )
    .unwrap();
    match out.stop {
        // The perturbation pushes x out between two samples of the 2 Hz loop: the monitor
        // stops the run at the exit, located inside the first RK4 step (it ends at 0.125 s), not
        // at a sample instant nor at the step's end: the component is on the wall there to
        // |xdot| * 1e-9 (|xdot| < 3 here).
        Stop::ConstraintViolated {
            t,
            component,
            value,
            lower,
            ..
        } => {
            println!("exit at t = {t}, x[{component}] = {value}");
            assert!(t > 0.0 && t < FIRST_STEP_END, "exit at t = {t}");
            assert!(
                (value - lower).abs() <= 3.0 * 1e-9 + 1e-12,
                "{value} vs {lower}"
            );
            assert_eq!(out.t_end, t);
        }
        other => panic!("{other:?}"),
    }
    cfg.monitor = None;
    let out = run_sampled(
        &plant,
        &l,
        &mut PerfectSensor,
        &mut (),
        (Vector2::new(0.0, 0.0), Vector2::zeros()),
        &cfg,
    )
    .unwrap();
    assert!(
        matches!(
            out.stop,
            Stop::Controller(ControlError::OutsideConstraint { .. })
        ),
        "{:?}",
        out.stop
    );
    assert_eq!(out.stop.name(), "outside_constraint");
}

#[test]
fn invalid_settings_are_rejected() {
    let plant = common::TestPlant {
        amp: 0.3,
        beta_min: 0.5,
    };
    let x0 = (Vector2::new(0.1, 0.1), Vector2::zeros());
    // Refused by the constructor, and again before a run when the field is set afterwards.
    assert_eq!(
        SampledConfig::<f64, 2>::new(5.0, 0.0).unwrap_err().name,
        "fs"
    );
    let mut zero_fs = SampledConfig::new(5.0, 30.0).unwrap();
    zero_fs.fs = 0.0;
    let e = run_sampled(&plant, &law(), &mut PerfectSensor, &mut (), x0, &zero_fs).unwrap_err();
    assert_eq!(e.name, "fs");
    assert_eq!(
        SampledConfig::<f64, 2>::new(-1.0, 30.0).unwrap_err().name,
        "t_end"
    );
    let mut negative_end = SampledConfig::new(5.0, 30.0).unwrap();
    negative_end.t_end = -1.0;
    let e = run_sampled(
        &plant,
        &law(),
        &mut PerfectSensor,
        &mut (),
        x0,
        &negative_end,
    )
    .unwrap_err();
    assert_eq!(e.name, "t_end");
    let mut cfg = ContinuousConfig::new(1.0, 0.1).unwrap();
    cfg.integrator = Integrator::Dopri5 {
        rtol: 0.0,
        atol: 1e-9,
        max_step: 0.1,
    };
    assert_eq!(
        run_continuous(&plant, &law(), &mut (), x0, &cfg)
            .unwrap_err()
            .name,
        "rtol"
    );
}

#[test]
fn runs_are_deterministic_bit_for_bit() {
    let plant = common::TestPlant {
        amp: 0.3,
        beta_min: 0.5,
    };
    let x0 = (Vector2::new(0.6, -0.4), Vector2::zeros());
    let run = move || {
        let mut r = Recorder::default();
        run_sampled(
            &plant,
            &law(),
            &mut PerfectSensor,
            &mut r,
            x0,
            &SampledConfig::new(5.0, 30.0).unwrap(),
        )
        .unwrap();
        r.rows
            .iter()
            .map(|r| (r.x[0].to_bits(), r.u[1].to_bits()))
            .collect::<Vec<_>>()
    };
    let a = run();
    let b = std::thread::spawn(run).join().unwrap();
    assert_eq!(a, b);
}

/// A monitor built around `BoxMonitor::new` (its fields are public) is checked again before a
/// run: an inverted box is a parameter error naming the bound, not an instant violation.
#[test]
fn an_inverted_monitor_is_refused_before_the_run() {
    let plant = common::test_plant();
    let x0 = (Vector2::new(0.1, 0.1), Vector2::zeros());
    let bad = BoxMonitor {
        lower: Vector2::new(1.0, -1.0),
        upper: Vector2::new(-1.0, 1.0),
    };
    let mut cfg = SampledConfig::new(1.0, 30.0).unwrap();
    cfg.monitor = Some(bad);
    let e = run_sampled(&plant, &law(), &mut PerfectSensor, &mut (), x0, &cfg).unwrap_err();
    assert_eq!(e.name, "upper[0]");
    let mut ccfg = ContinuousConfig::new(1.0, 0.1).unwrap();
    ccfg.monitor = Some(bad);
    let e = run_continuous(&plant, &law(), &mut (), x0, &ccfg).unwrap_err();
    assert_eq!(e.name, "upper[0]");
}
