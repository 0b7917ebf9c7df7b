//! `Integrator::ExactFlow` in the sampled loop: one flow per segment between plant events, the
//! exact solution at every sample, a box exit inside a hold located on the flow itself to the
//! event tolerance, and typed refusals (a plant without a closed form, a continuous run, the
//! integrated controller update, `integrate` without a plant).

use asmc_constraints::IdentityMap;
use asmc_core::plant::NoExactFlow;
use asmc_core::sim::{
    integrate, BoxMonitor, ContinuousConfig, ContinuousSimulator, ControllerUpdate, IntegrateError,
    IntegrationLimit, Integrator, Recorder, SampledConfig, SampledSimulator, StepStats, Stop,
};
use asmc_core::{leakage_law, FnModel, LeakageLawParams, OutputLost, PerfectSensor, Plant};
use nalgebra::{Matrix1, Vector1};
use proptest::prelude::*;

/// `xdot = rate` before `t_switch` and `-rate` after it (a plant event), whatever the command
/// (latched but not used); `closed_form` says whether it offers its exact flow.
#[derive(Debug, Clone, Copy)]
struct Switching {
    rate: f64,
    t_switch: f64,
    closed_form: bool,
}

/// `(x, latched command, switched)`, the flag as 0 or 1.
type State = (Vector1<f64>, Vector1<f64>, Vector1<f64>);

impl Switching {
    fn rate_of(&self, s: &State) -> f64 {
        if s.2[0] > 0.5 {
            -self.rate
        } else {
            self.rate
        }
    }
    /// The exact `x(t)` from `x = 0` at `t = 0`.
    fn x_at(&self, t: f64) -> f64 {
        if t <= self.t_switch {
            self.rate * t
        } else {
            self.rate * self.t_switch - self.rate * (t - self.t_switch)
        }
    }
}

impl Plant<f64, 1> for Switching {
    type State = State;
    fn derivative(&self, _t: f64, s: &State) -> State {
        (
            Vector1::new(self.rate_of(s)),
            Vector1::zeros(),
            Vector1::zeros(),
        )
    }
    fn apply_command(&self, _t: f64, s: &State, u: &Vector1<f64>) -> State {
        (s.0, *u, s.2)
    }
    fn output(&self, _t: f64, s: &State) -> Result<Vector1<f64>, OutputLost> {
        Ok(s.0)
    }
    fn next_event(&self, t: f64, s: &State) -> Option<f64> {
        (s.2[0] < 0.5 && self.t_switch > t).then_some(self.t_switch)
    }
    fn on_event(&self, _t: f64, s: &State) -> State {
        (s.0, s.1, Vector1::new(1.0))
    }
    fn exact_flow(&self, t0: f64, t1: f64, s: &mut State) -> Result<(), NoExactFlow> {
        if !self.closed_form {
            return Err(NoExactFlow {
                reason: "closed_form is off",
            });
        }
        s.0[0] += self.rate_of(s) * (t1 - t0);
        Ok(())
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

/// The error of a run that must be refused.
fn refused<S>(r: Result<S, asmc_core::ParamError>) -> asmc_core::ParamError {
    match r {
        Ok(_) => panic!("the run was accepted"),
        Err(e) => e,
    }
}

fn x0() -> State {
    (Vector1::zeros(), Vector1::zeros(), Vector1::zeros())
}

fn exact_cfg(t_end: f64) -> SampledConfig<f64, 1> {
    let mut cfg = SampledConfig::new(t_end, 30.0).unwrap();
    cfg.integrator = Integrator::ExactFlow;
    cfg
}

proptest! {
    /// Every sample sees the closed form, the switch is taken as an event (one more flow),
    /// and each hold is one flow.
    #[test]
    fn samples_are_the_exact_solution(rate in 0.01..2.0f64, t_switch in 0.01..1.9f64) {
        let plant = Switching { rate, t_switch, closed_form: true };
        let ctrl = controller();
        let cfg = exact_cfg(2.0);
        let mut sim =
            SampledSimulator::new(&plant, &ctrl, PerfectSensor, Recorder::default(), x0(), &cfg)
                .unwrap();
        let o = sim.finish();
        prop_assert_eq!(o.stop, Stop::Completed);
        for row in &sim.observer().rows {
            let exact = plant.x_at(row.t);
            prop_assert!((row.x[0] - exact).abs() <= 1e-14, "t = {}: {} against {exact}", row.t, row.x[0]);
        }
        // 60 holds; the switch splits one of them unless it falls on a sample instant.
        let holds = 60;
        let stats = sim.step_stats();
        prop_assert!(stats.accepted == holds || stats.accepted == holds + 1, "{stats:?}");
        prop_assert_eq!(stats.rejected, 0);
    }

    /// A box exit inside a hold is located on the flow: at the exact crossing time to the event
    /// tolerance, the simulator's state on the wall.
    #[test]
    fn a_box_exit_inside_a_hold_is_located(rate in 0.05..2.0f64, wall_frac in 0.05..0.95f64) {
        // The wall is crossed at t* = wall / rate inside [0, 2), before the switch.
        let t_star = 2.0 * wall_frac;
        let plant = Switching { rate, t_switch: 10.0, closed_form: true };
        let wall = rate * t_star;
        let ctrl = controller();
        let mut cfg = exact_cfg(3.0);
        cfg.monitor = Some(BoxMonitor::new(Vector1::new(-1.0), Vector1::new(wall)).unwrap());
        let mut sim = SampledSimulator::new(&plant, &ctrl, PerfectSensor, (), x0(), &cfg).unwrap();
        let o = sim.finish();
        let Stop::ConstraintViolated { t, component, .. } = o.stop else {
            return Err(TestCaseError::fail(format!("{:?}", o.stop)));
        };
        prop_assert_eq!(component, 0);
        let tol = cfg.event_tolerance;
        prop_assert!(t >= t_star - 1e-12 && t <= t_star + tol + 1e-12, "located {t}, exact {t_star}");
        prop_assert_eq!(sim.time(), t);
        let x = sim.plant_state().0[0];
        prop_assert!(x >= wall && x - wall <= rate * (tol + 1e-12), "{x} against the wall {wall}");
    }
}

#[test]
fn a_plant_without_a_closed_form_is_refused_before_the_run() {
    let ctrl = controller();
    let cfg = exact_cfg(1.0);
    let plant = Switching {
        rate: 1.0,
        t_switch: 0.5,
        closed_form: false,
    };
    let e = refused(SampledSimulator::new(
        &plant,
        &ctrl,
        PerfectSensor,
        (),
        x0(),
        &cfg,
    ));
    assert_eq!(e.name(), "integrator");
    assert_eq!(e.value(), "ExactFlow");
    assert!(e.to_string().contains("closed_form is off"), "{e}");

    /// A plant with the default `exact_flow`.
    struct Plain;
    impl Plant<f64, 1> for Plain {
        type State = (Vector1<f64>, Vector1<f64>);
        fn derivative(&self, _t: f64, s: &Self::State) -> Self::State {
            (s.1, Vector1::zeros())
        }
        fn apply_command(&self, _t: f64, s: &Self::State, u: &Vector1<f64>) -> Self::State {
            (s.0, *u)
        }
        fn output(&self, _t: f64, s: &Self::State) -> Result<Vector1<f64>, OutputLost> {
            Ok(s.0)
        }
    }
    let x0 = (Vector1::zeros(), Vector1::zeros());
    let e = refused(SampledSimulator::new(
        &Plain,
        &ctrl,
        PerfectSensor,
        (),
        x0,
        &cfg,
    ));
    assert_eq!(e.name(), "integrator");
    assert!(
        e.to_string()
            .contains("does not implement Plant::exact_flow"),
        "{e}"
    );
}

#[test]
fn the_exact_flow_is_refused_where_the_controller_is_integrated() {
    let plant = Switching {
        rate: 1.0,
        t_switch: 0.5,
        closed_form: true,
    };
    let ctrl = controller();
    let mut cfg = exact_cfg(1.0);
    cfg.update = ControllerUpdate::IntegratedOverHold;
    let e = refused(SampledSimulator::new(
        &plant,
        &ctrl,
        PerfectSensor,
        (),
        x0(),
        &cfg,
    ));
    assert_eq!((e.name(), e.value()), ("integrator", "ExactFlow"));
    assert!(e.to_string().contains("ForwardEuler"), "{e}");

    let mut ccfg = ContinuousConfig::new(1.0, 0.1).unwrap();
    ccfg.integrator = Integrator::ExactFlow;
    let e = refused(ContinuousSimulator::new(&plant, &ctrl, (), x0(), &ccfg));
    assert_eq!((e.name(), e.value()), ("integrator", "ExactFlow"));
}

#[test]
fn integrate_has_no_plant_and_stops_with_no_exact_flow() {
    let (mut h, mut stats) = (0.0, StepStats::default());
    let r = integrate(
        &Integrator::ExactFlow,
        0.0,
        1.0,
        Vector1::new(1.0),
        &mut h,
        &mut stats,
        |_, y: &Vector1<f64>| Ok::<_, ()>(-y),
        |_, _| Ok(false),
    );
    assert!(
        matches!(
            r,
            Err(IntegrateError::Limit(IntegrationLimit::NoExactFlow { t, .. })) if t == 0.0
        ),
        "{r:?}"
    );
    assert_eq!(stats, StepStats::default());
    let stop = Stop::from(IntegrationLimit::NoExactFlow {
        t: 2.0,
        reason: "why",
    });
    assert_eq!((stop.name(), stop.time()), ("no_exact_flow", Some(2.0)));
    assert!(stop.to_string().contains("why"), "{stop}");
}

#[test]
fn the_budget_counts_one_flow_per_hold() {
    let mut cfg = exact_cfg(1.0);
    cfg.budget.max_steps = 29;
    let e = cfg;
    let plant = Switching {
        rate: 1.0,
        t_switch: 5.0,
        closed_form: true,
    };
    let ctrl = controller();
    let err = refused(SampledSimulator::new(
        &plant,
        &ctrl,
        PerfectSensor,
        (),
        x0(),
        &e,
    ));
    assert_eq!(err.name(), "integrator");
    assert!(err.to_string().contains("max_steps"), "{err}");
    cfg.budget.max_steps = 30;
    let mut sim = SampledSimulator::new(&plant, &ctrl, PerfectSensor, (), x0(), &cfg).unwrap();
    assert_eq!(sim.finish().stop, Stop::Completed);
    assert_eq!(sim.step_stats().accepted, 30);
}
