//! Event location: a stop inside an integrator step is reported at the located crossing, not at
//! the step's end, for both simulators and both integrators, against closed-form crossing
//! times (`xdot = c`, and an exponential approach through a wall), for a box exit and for a
//! lost output.

mod common;
use asmc_constraints::IdentityMap;
use asmc_core::sim::{
    run_continuous, run_sampled, BoxMonitor, ContinuousConfig, ContinuousSimulator, Integrator,
    SampledConfig, SampledSimulator, Stop,
};
use asmc_core::{leakage_law, FnModel, LeakageLawParams, OutputLost, PerfectSensor, Plant};
use nalgebra::{Matrix1, Vector1};
use proptest::prelude::*;

/// `xdot = rate + decay * (x_inf - x)`, whatever the command (latched in the state but not
/// used): `decay = 0` is the constant drift `xdot = rate`. The output is lost beyond `lost_at`
/// (`x >= lost_at`), when set.
#[derive(Debug, Clone, Copy)]
struct Drift {
    rate: f64,
    decay: f64,
    x_inf: f64,
    lost_at: Option<f64>,
}

type State = (Vector1<f64>, Vector1<f64>);

impl Plant<f64, 1> for Drift {
    type State = State;
    fn derivative(&self, _t: f64, s: &State) -> State {
        let x = s.0[0];
        (
            Vector1::new(self.rate + self.decay * (self.x_inf - x)),
            Vector1::zeros(),
        )
    }
    fn apply_command(&self, _t: f64, s: &State, u: &Vector1<f64>) -> State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &State) -> Result<Vector1<f64>, OutputLost> {
        match self.lost_at {
            Some(w) if s.0[0] >= w => Err(OutputLost {
                reason: "past the field of view",
            }),
            _ => Ok(s.0),
        }
    }
}

fn controller() -> impl asmc_core::FeedbackController<f64, 1> {
    let model = FnModel::new(
        |_x: &Vector1<f64>| Matrix1::identity(),
        |_x: &Vector1<f64>| 0.0,
        1.0,
    )
    .unwrap();
    let mut p = LeakageLawParams::paper();
    p.gamma = Matrix1::new(1.0);
    leakage_law(model, IdentityMap, &p).unwrap()
}

const X0: f64 = 0.0;
const TOL: f64 = 1e-9;

fn x0() -> State {
    (Vector1::new(X0), Vector1::zeros())
}

fn monitor(lower: f64, upper: f64) -> Option<BoxMonitor<f64, 1>> {
    Some(BoxMonitor::new(Vector1::new(lower), Vector1::new(upper)).unwrap())
}

/// The four loops: sampled (30 Hz, 4 RK4 steps per hold, or Dopri5) and continuous (records
/// at 0.1 s, RK4 at 0.01 s or Dopri5), each with the box `(lower, upper)`; the located stop and
/// the final plant state.
fn all_loops(
    plant: &Drift,
    lower: f64,
    upper: f64,
    t_end: f64,
) -> Vec<(&'static str, Stop, f64, f64)> {
    let ctrl = controller();
    let dopri = Integrator::Dopri5 {
        rtol: 1e-10,
        atol: 1e-12,
        max_step: 0.05,
    };
    let mut out = Vec::new();
    for (name, method) in [("sampled rk4", None), ("sampled dopri5", Some(dopri))] {
        let mut cfg = SampledConfig::new(t_end, 30.0).unwrap();
        if let Some(m) = method {
            cfg.integrator = m;
        }
        cfg.monitor = monitor(lower, upper);
        let mut sim = SampledSimulator::new(plant, &ctrl, PerfectSensor, (), x0(), &cfg).unwrap();
        let o = sim.finish();
        assert_eq!(o.t_end, sim.time(), "{name}");
        out.push((name, o.stop, sim.time(), sim.plant_state().0[0]));
    }
    for (name, method) in [
        ("continuous rk4", Integrator::Rk4 { max_step: 0.01 }),
        ("continuous dopri5", dopri),
    ] {
        let mut cfg = ContinuousConfig::new(t_end, 0.1).unwrap();
        cfg.integrator = method;
        cfg.monitor = monitor(lower, upper);
        let mut sim = ContinuousSimulator::new(plant, &ctrl, (), x0(), &cfg).unwrap();
        let o = sim.finish();
        // Here the exit is seen at a stage (the stage function checks the box): the stop has
        // the stage's time, the simulator the last good point, at most TOL before it.
        assert!(
            o.t_end >= sim.time() && o.t_end - sim.time() <= TOL,
            "{name}"
        );
        out.push((name, o.stop, sim.time(), sim.plant_state().0[0]));
    }
    out
}

/// The stop's time is within `[t_exact - slack, t_exact + TOL + slack]`, and the final state
/// is on the wall to `|xdot| (TOL + slack)`.
fn assert_located(
    runs: &[(&str, Stop, f64, f64)],
    t_exact: f64,
    wall: f64,
    speed: f64,
    slack: f64,
) {
    for (name, stop, t_sim, x_end) in runs {
        let t = stop.time().unwrap_or_else(|| panic!("{name}: {stop:?}"));
        assert!(
            t >= t_exact - slack && t <= t_exact + TOL + slack,
            "{name}: located at {t}, exact {t_exact} ({stop})"
        );
        assert!(
            (t_sim - t).abs() <= TOL + slack,
            "{name}: simulator at {t_sim}, stop at {t}"
        );
        assert!(
            (x_end - wall).abs() <= speed * (TOL + slack) + 1e-12,
            "{name}: final x = {x_end}, wall {wall}"
        );
    }
}

#[test]
fn a_constant_drift_leaves_the_box_at_the_closed_form_time() {
    // xdot = 0.37, wall at 0.3: t* = 0.3 / 0.37 = 0.8108... s, inside a hold and a step.
    let plant = Drift {
        rate: 0.37,
        decay: 0.0,
        x_inf: 0.0,
        lost_at: None,
    };
    let runs = all_loops(&plant, -1.0, 0.3, 5.0);
    for (name, stop, ..) in &runs {
        assert!(
            matches!(stop, Stop::ConstraintViolated { component: 0, .. }),
            "{name}: {stop:?}"
        );
    }
    assert_located(&runs, 0.3 / 0.37, 0.3, 0.37, 1e-12);
}

#[test]
fn an_exponential_approach_through_a_wall_is_located() {
    // xdot = 2 (0.5 - x) from 0, wall at 0.4: x(t) = 0.5 (1 - e^{-2t}), t* = ln(5) / 2.
    let plant = Drift {
        rate: 0.0,
        decay: 2.0,
        x_inf: 0.5,
        lost_at: None,
    };
    let runs = all_loops(&plant, -1.0, 0.4, 5.0);
    let t_exact = 5f64.ln() / 2.0;
    let x_exact = |t: f64| 0.5 * (1.0 - (-2.0 * t).exp());
    for (name, stop, t_sim, x_end) in &runs {
        let t = stop.time().unwrap();
        assert!(
            matches!(stop, Stop::ConstraintViolated { .. }),
            "{name}: {stop:?}"
        );
        // The integrator's own error at the stop, in x and, over |xdot| = 0.2 at the wall, in
        // time: RK4 at 1/120 s accumulates ~1e-10 in x by then (5e-10 s), the others less.
        let err_x = (x_end - x_exact(*t_sim)).abs();
        assert!(err_x < 1e-9, "{name}: integrator error {err_x}");
        let slack = err_x / 0.2 + 1e-12;
        println!(
            "{name}: t - t_exact = {:e}, integrator error {err_x:e}",
            t - t_exact
        );
        assert!(
            t >= t_exact - slack && t <= t_exact + TOL + slack,
            "{name}: located at {t}, exact {t_exact}"
        );
        assert!((t_sim - t).abs() <= TOL + 1e-12);
    }
}

#[test]
fn a_lost_output_is_located() {
    // The output is lost at x >= 0.25 under xdot = 0.5: t* = 0.5 s, between samples 15 and 16.
    let plant = Drift {
        rate: 0.5,
        decay: 0.0,
        x_inf: 0.0,
        lost_at: Some(0.25),
    };
    let runs = all_loops(&plant, -1.0, 1.0, 5.0);
    for (name, stop, ..) in &runs {
        assert!(matches!(stop, Stop::OutputLost { .. }), "{name}: {stop:?}");
    }
    assert_located(&runs, 0.5, 0.25, 0.5, 1e-12);
}

#[test]
fn the_event_tolerance_is_configurable() {
    let plant = Drift {
        rate: 0.37,
        decay: 0.0,
        x_inf: 0.0,
        lost_at: None,
    };
    let mut cfg = SampledConfig::new(5.0, 30.0).unwrap();
    cfg.monitor = monitor(-1.0, 0.3);
    cfg.event_tolerance = 1e-3;
    let out = run_sampled(
        &plant,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &cfg,
    )
    .unwrap();
    let t = out.stop.time().unwrap();
    let t_exact = 0.3 / 0.37;
    assert!(t >= t_exact && t <= t_exact + 1e-3, "{t}");
    // A coarse tolerance stops earlier in the bisection: not at the 1e-9 answer.
    cfg.event_tolerance = 1e-9;
    let fine = run_sampled(
        &plant,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &cfg,
    )
    .unwrap();
    assert!((fine.stop.time().unwrap() - t_exact).abs() <= 1e-9 + 1e-12);
    let mut bad = cfg;
    bad.event_tolerance = 0.0;
    let e = run_sampled(
        &plant,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &bad,
    )
    .unwrap_err();
    assert_eq!(e.name, "event_tolerance");
    let mut ccfg = ContinuousConfig::new(5.0, 0.1).unwrap();
    ccfg.event_tolerance = f64::NAN;
    let e = run_continuous(&plant, &controller(), &mut (), x0(), &ccfg).unwrap_err();
    assert_eq!(e.name, "event_tolerance");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(common::case_count(48)))]
    /// Random drift speeds and directions and wall positions: every loop locates the exit to
    /// the tolerance.
    #[test]
    fn located_time_matches_the_closed_form(speed in 0.05f64..5.0, up in any::<bool>(), wall in 0.01f64..2.0) {
        let rate = if up { speed } else { -speed };
        let plant = Drift { rate, decay: 0.0, x_inf: 0.0, lost_at: None };
        let (lower, upper, hit) = if up { (-10.0, wall, wall) } else { (-wall, 10.0, -wall) };
        let t_exact = wall / speed;
        let runs = all_loops(&plant, lower, upper, t_exact + 1.0);
        for (name, stop, t_sim, x_end) in &runs {
            let t = stop.time().unwrap();
            prop_assert!(matches!(stop, Stop::ConstraintViolated { .. }), "{}: {:?}", name, stop);
            // Round-off of t and x near 1e-16 relative; the drift is exact for both methods.
            let slack = 1e-12 * (1.0 + t_exact);
            prop_assert!(t >= t_exact - slack && t <= t_exact + TOL + slack,
                "{}: located at {}, exact {}", name, t, t_exact);
            prop_assert!((t_sim - t).abs() <= TOL + slack);
            prop_assert!((x_end - hit).abs() <= speed * (TOL + slack) + 1e-12, "{}: {} vs {}", name, x_end, hit);
        }
    }
}

/// The controller of [`controller`] over the logistic box `(-1, upper)`: its domain ends at the
/// wall, so that leaving it is a controller error.
fn boxed_controller(upper: f64) -> impl asmc_core::FeedbackController<f64, 1> {
    let model = FnModel::new(
        |_x: &Vector1<f64>| Matrix1::identity(),
        |_x: &Vector1<f64>| 0.0,
        1.0,
    )
    .unwrap();
    let mut p = LeakageLawParams::paper();
    p.gamma = Matrix1::new(1.0);
    let bx = asmc_constraints::LogisticBox::new(Vector1::new(-1.0), Vector1::new(upper)).unwrap();
    leakage_law(model, bx, &p).unwrap()
}

#[test]
fn a_controller_domain_exit_is_located_in_continuous_time() {
    // In continuous time the controller is evaluated along the step: leaving its box (here at
    // x = 0.3 under xdot = 0.37, t* = 0.3 / 0.37) is a controller error, located like a monitor's
    // exit (no monitor here).
    let plant = Drift {
        rate: 0.37,
        decay: 0.0,
        x_inf: 0.0,
        lost_at: None,
    };
    let ctrl = boxed_controller(0.3);
    let t_exact = 0.3 / 0.37;
    for method in [
        Integrator::Rk4 { max_step: 0.01 },
        Integrator::Dopri5 {
            rtol: 1e-10,
            atol: 1e-12,
            max_step: 0.05,
        },
    ] {
        let mut cfg = ContinuousConfig::new(5.0, 0.1).unwrap();
        cfg.integrator = method;
        let mut sim = ContinuousSimulator::new(&plant, &ctrl, (), x0(), &cfg).unwrap();
        let out = sim.finish();
        assert!(
            matches!(
                out.stop,
                Stop::Controller(asmc_core::ControlError::OutsideConstraint { .. })
            ),
            "{method:?}: {:?}",
            out.stop
        );
        let t = out.stop.time().unwrap();
        assert!(
            t >= t_exact - 1e-12 && t <= t_exact + TOL + 1e-12,
            "{method:?}: located at {t}, exact {t_exact}"
        );
        // The state is the last one inside the domain, at most TOL before.
        assert!(sim.time() <= t && t - sim.time() <= TOL + 1e-12);
        assert!(sim.plant_state().0[0] < 0.3 && sim.plant_state().0[0] > 0.3 - 0.37 * 2e-9);
    }
}

/// A tolerance below the floating-point spacing of the crossing time: the bisection stops when
/// the bracket cannot shrink any further (it terminates), at the crossing to a few ulps.
#[test]
fn a_tolerance_below_the_float_spacing_still_terminates_at_the_crossing() {
    let plant = Drift {
        rate: 0.37,
        decay: 0.0,
        x_inf: 0.0,
        lost_at: None,
    };
    let t_exact = 0.3 / 0.37;
    let mut cfg = SampledConfig::new(5.0, 30.0).unwrap();
    cfg.monitor = monitor(-1.0, 0.3);
    cfg.event_tolerance = 1e-300;
    let out = run_sampled(
        &plant,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &cfg,
    )
    .unwrap();
    let t = out.stop.time().unwrap();
    assert!((t - t_exact).abs() <= 1e-14, "{t} vs {t_exact}");
    let mut ccfg = ContinuousConfig::new(5.0, 0.1).unwrap();
    ccfg.monitor = monitor(-1.0, 0.3);
    ccfg.event_tolerance = 1e-300;
    let out = run_continuous(&plant, &controller(), &mut (), x0(), &ccfg).unwrap();
    let t = out.stop.time().unwrap();
    assert!((t - t_exact).abs() <= 1e-14, "{t} vs {t_exact}");
}
