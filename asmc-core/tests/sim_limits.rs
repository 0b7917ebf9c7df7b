//! Work budgets: every run ends, in bounded time. Settings that cannot end (non-finite spans and
//! rates, steps that cannot advance time, tolerances that cannot be met in f64) and work that
//! can be predicted beyond the budget are refused before a run, with the parameter, its value
//! printed short and the rule; what cannot be predicted is a typed stop.

use asmc_constraints::IdentityMap;
use asmc_core::sim::{
    integrate, run_continuous, run_sampled, ContinuousConfig, IntegrateError, IntegrationLimit,
    Integrator, SampledConfig, StepStats, Stop, WorkBudget, DEFAULT_MAX_SAMPLES, DEFAULT_MAX_STEPS,
};
use asmc_core::{leakage_law, FnModel, LeakageLawParams, OutputLost, PerfectSensor, Plant};
use nalgebra::{Matrix1, Vector1};
use std::time::{Duration, Instant};

/// `xdot = amp sin(freq t)` whatever the command: with a large `freq`, no step of Dopri5 meets
/// a tight tolerance.
#[derive(Debug, Clone, Copy)]
struct Wild {
    amp: f64,
    freq: f64,
}

type State = (Vector1<f64>, Vector1<f64>);

impl Plant<f64, 1> for Wild {
    type State = State;
    fn derivative(&self, t: f64, _s: &State) -> State {
        (
            Vector1::new(self.amp * (self.freq * t).sin()),
            Vector1::zeros(),
        )
    }
    fn apply_command(&self, _t: f64, s: &State, u: &Vector1<f64>) -> State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &State) -> Result<Vector1<f64>, OutputLost> {
        Ok(s.0)
    }
}

const CALM: Wild = Wild {
    amp: 0.0,
    freq: 0.0,
};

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

fn x0() -> State {
    (Vector1::new(0.0), Vector1::zeros())
}

/// Runs `f` and checks that it took well under a second.
fn quick<R>(what: &str, f: impl FnOnce() -> R) -> R {
    let start = Instant::now();
    let r = f();
    let took = start.elapsed();
    assert!(took < Duration::from_millis(500), "{what} took {took:?}");
    r
}

#[test]
fn non_finite_and_non_positive_spans_and_rates_are_refused() {
    for (t_end, fs, name) in [
        (f64::INFINITY, 30.0, "t_end"),
        (f64::NAN, 30.0, "t_end"),
        (-1.0, 30.0, "t_end"),
        (0.0, 30.0, "t_end"),
        (60.0, f64::INFINITY, "fs"),
        (60.0, f64::NAN, "fs"),
        (60.0, 0.0, "fs"),
        (60.0, -30.0, "fs"),
    ] {
        let e = SampledConfig::<f64, 1>::new(t_end, fs).unwrap_err();
        assert_eq!(e.name, name, "{t_end}, {fs}: {e}");
        let e = ContinuousConfig::<f64, 1>::new(t_end, 1.0 / fs).unwrap_err();
        assert!(
            e.name == name || e.name == "record_dt",
            "{t_end}, {fs}: {e}"
        );
    }
    // The fields set after construction are checked again before the run.
    let mut cfg = SampledConfig::<f64, 1>::new(60.0, 30.0).unwrap();
    cfg.t0 = f64::NEG_INFINITY;
    let e = run_sampled(
        &CALM,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &cfg,
    )
    .unwrap_err();
    assert_eq!(e.name, "t0");
    let mut cfg = ContinuousConfig::<f64, 1>::new(60.0, 0.1).unwrap();
    cfg.t_end = f64::INFINITY;
    let e = run_continuous(&CALM, &controller(), &mut (), x0(), &cfg).unwrap_err();
    assert_eq!(e.name, "t_end");
}

#[test]
fn predictable_work_beyond_the_budget_is_refused_before_the_run() {
    // t_end = 1e300: 3e301 samples; the value is printed short.
    let e = quick("t_end = 1e300", || {
        SampledConfig::<f64, 1>::new(1e300, 30.0)
    })
    .unwrap_err();
    assert_eq!((e.name.as_str(), e.value()), ("t_end", "1e300"));
    assert!(e.allowed().contains("max_samples = 1e8"), "{e}");
    let e = ContinuousConfig::<f64, 1>::new(1e300, 0.1).unwrap_err();
    assert_eq!((e.name.as_str(), e.value()), ("t_end", "1e300"));
    // fs = 1e9 for a minute: 6e10 samples.
    let e = quick("fs = 1e9", || SampledConfig::<f64, 1>::new(60.0, 1e9)).unwrap_err();
    assert_eq!(e.name, "t_end");
    assert!(e.allowed().contains("6e10"), "{e}");
    // A smaller budget of the caller's.
    let mut cfg = SampledConfig::<f64, 1>::new(60.0, 30.0).unwrap();
    cfg.budget.max_samples = 100;
    let e = run_sampled(
        &CALM,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &cfg,
    )
    .unwrap_err();
    assert_eq!(e.name, "t_end");
    // RK4's fixed steps: 60 s in steps of 1e-7 s is 6e8 > 1e8 steps.
    let mut cfg = SampledConfig::<f64, 1>::new(60.0, 30.0).unwrap();
    cfg.integrator = Integrator::Rk4 { max_step: 1e-7 };
    let e = run_sampled(
        &CALM,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &cfg,
    )
    .unwrap_err();
    assert_eq!((e.name.as_str(), e.value()), ("max_step", "1e-7"));
    assert!(e.allowed().contains("max_steps = 1e8"), "{e}");
    // Dopri5 takes at least span / max_step steps.
    let mut ccfg = ContinuousConfig::<f64, 1>::new(60.0, 0.1).unwrap();
    ccfg.integrator = Integrator::Dopri5 {
        rtol: 1e-8,
        atol: 1e-10,
        max_step: 1e-7,
    };
    let e = run_continuous(&CALM, &controller(), &mut (), x0(), &ccfg).unwrap_err();
    assert_eq!(e.name, "max_step");
    // A zero budget is not a budget.
    let mut ccfg = ContinuousConfig::<f64, 1>::new(1.0, 0.1).unwrap();
    ccfg.budget = WorkBudget {
        max_steps: 0,
        max_samples: DEFAULT_MAX_SAMPLES,
    };
    let e = run_continuous(&CALM, &controller(), &mut (), x0(), &ccfg).unwrap_err();
    assert_eq!(e.name, "budget.max_steps");
    assert_eq!(WorkBudget::default().max_steps, DEFAULT_MAX_STEPS);
}

#[test]
fn steps_that_cannot_advance_time_and_tolerances_that_cannot_be_met_are_refused() {
    // max_step = 5e-324: 1 + 5e-324 == 1.
    let mut cfg = SampledConfig::<f64, 1>::new(1.0, 30.0).unwrap();
    cfg.integrator = Integrator::Rk4 { max_step: 5e-324 };
    let e = quick("max_step = 5e-324", || {
        run_sampled(
            &CALM,
            &controller(),
            &mut PerfectSensor,
            &mut (),
            x0(),
            &cfg,
        )
    })
    .unwrap_err();
    assert_eq!((e.name.as_str(), e.value()), ("max_step", "5e-324"));
    // A sampling period that does not advance time at t_end.
    let mut cfg = SampledConfig::<f64, 1>::new(1.0, 30.0).unwrap();
    cfg.t0 = 1e17;
    cfg.t_end = 1e17 + 32.0;
    let e = run_sampled(
        &CALM,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &cfg,
    )
    .unwrap_err();
    assert_eq!(e.name, "fs");
    // Tolerances of 1e-300: rtol below 100 machine epsilons cannot be met in f64.
    let mut ccfg = ContinuousConfig::<f64, 1>::new(1.0, 0.1).unwrap();
    ccfg.integrator = Integrator::Dopri5 {
        rtol: 1e-300,
        atol: 1e-300,
        max_step: 0.1,
    };
    let e = quick("tolerances 1e-300", || {
        run_continuous(&CALM, &controller(), &mut (), x0(), &ccfg)
    })
    .unwrap_err();
    assert_eq!((e.name.as_str(), e.value()), ("rtol", "1e-300"));
    for (rtol, atol, max_step, name) in [
        (f64::NAN, 1e-10, 0.1, "rtol"),
        (1e-8, 0.0, 0.1, "atol"),
        (1e-8, f64::INFINITY, 0.1, "atol"),
        (1e-8, 1e-10, f64::INFINITY, "max_step"),
        (1e-8, 1e-10, -0.1, "max_step"),
    ] {
        ccfg.integrator = Integrator::Dopri5 {
            rtol,
            atol,
            max_step,
        };
        let e = run_continuous(&CALM, &controller(), &mut (), x0(), &ccfg).unwrap_err();
        assert_eq!(e.name, name);
    }
    let mut ccfg = ContinuousConfig::<f64, 1>::new(1.0, 0.1).unwrap();
    ccfg.integrator = Integrator::Rk4 { max_step: f64::NAN };
    let e = run_continuous(&CALM, &controller(), &mut (), x0(), &ccfg).unwrap_err();
    assert_eq!(e.name, "max_step");
}

#[test]
fn a_step_that_cannot_advance_time_is_a_typed_stop() {
    // Accepted (every setting advances time), but Dopri5's first step, a tenth of 5e-324,
    // underflows to zero: a stop, not a livelock.
    let cfg = ContinuousConfig::<f64, 1>::new(5e-324, 5e-324).unwrap();
    let out = quick("ContinuousConfig::new(5e-324, 5e-324)", || {
        run_continuous(&CALM, &controller(), &mut (), x0(), &cfg)
    })
    .unwrap();
    assert!(
        matches!(out.stop, Stop::StepSizeTooSmall { t: 0.0, h: 0.0 }),
        "{:?}",
        out.stop
    );
    assert_eq!(out.stop.name(), "step_size_too_small");
    // The same through the public integrator.
    let m = Integrator::Dopri5 {
        rtol: 1e-8,
        atol: 1e-10,
        max_step: 5e-324,
    };
    let (mut h, mut stats) = (0.0, StepStats::default());
    let r = integrate::<f64, f64, (), _, _>(
        &m,
        0.0,
        1e-323,
        1.0,
        &mut h,
        &mut stats,
        |_, _| Ok(0.0),
        |_, _| Ok(false),
    );
    assert!(
        matches!(
            r,
            Err(IntegrateError::Limit(
                IntegrationLimit::StepSizeTooSmall { .. }
            ))
        ),
        "{r:?}"
    );
}

#[test]
fn dopri5_at_its_minimum_step_ends_at_a_typed_stop() {
    // No step meets the tolerance on this derivative; at its smallest step Dopri5 takes the
    // steps anyway (counted as forced). Far from t = 0 the smallest step (1e-12 of the 0.1 s
    // segment) cannot advance time (the spacing of f64 at 1e6 is 1.2e-10): a typed stop.
    let wild = Wild {
        amp: 1e3,
        freq: 1e9,
    };
    let mut ccfg = ContinuousConfig::<f64, 1>::new(1e6 + 1.0, 0.1).unwrap();
    ccfg.t0 = 1e6;
    ccfg.integrator = Integrator::Dopri5 {
        rtol: 1e-12,
        atol: 1e-300,
        max_step: 0.1,
    };
    let out = quick("Dopri5 at its minimum step near t = 1e6", || {
        run_continuous(&wild, &controller(), &mut (), x0(), &ccfg)
    })
    .unwrap();
    assert!(
        matches!(out.stop, Stop::StepSizeTooSmall { .. }),
        "{:?}",
        out.stop
    );
    // Near t = 0 the smallest steps do advance time, 1e-12 s at a time, forced: the adaptive
    // method's work cannot be predicted, so the budget stops it.
    let mut ccfg = ContinuousConfig::<f64, 1>::new(1.0, 0.1).unwrap();
    ccfg.integrator = Integrator::Dopri5 {
        rtol: 1e-12,
        atol: 1e-300,
        max_step: 0.1,
    };
    ccfg.budget.max_steps = 20_000;
    let out = quick("Dopri5 with a budget of 20000 steps", || {
        run_continuous(&wild, &controller(), &mut (), x0(), &ccfg)
    })
    .unwrap();
    match out.stop {
        Stop::WorkBudgetExhausted { t, steps } => {
            assert_eq!(steps, 20_000);
            assert!(t > 0.0 && t < 0.1, "{t}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(out.steps.attempted(), 20_000);
    // Forced steps are reported with the outcome, for a verifier to call the run inconclusive.
    assert!(out.steps.forced > 0, "{:?}", out.steps);
    // The same in the sampled loop.
    let mut cfg = SampledConfig::<f64, 1>::new(1.0, 30.0).unwrap();
    cfg.integrator = ccfg.integrator;
    cfg.budget.max_steps = 20_000;
    let out = quick("sampled Dopri5 with a budget", || {
        run_sampled(
            &wild,
            &controller(),
            &mut PerfectSensor,
            &mut (),
            x0(),
            &cfg,
        )
    })
    .unwrap();
    assert!(
        matches!(out.stop, Stop::WorkBudgetExhausted { steps: 20_000, .. }),
        "{:?}",
        out.stop
    );
}

#[test]
fn the_public_integrator_has_the_default_budget() {
    let m = Integrator::Dopri5 {
        rtol: 1e-12,
        atol: 1e-300,
        max_step: 0.1,
    };
    let (mut h, mut stats) = (0.0, StepStats::default());
    // A caller's counters already near the cap: the budget counts them.
    stats.accepted = DEFAULT_MAX_STEPS - 10;
    let r = integrate::<f64, f64, (), _, _>(
        &m,
        0.0,
        1.0,
        0.0,
        &mut h,
        &mut stats,
        |t, _| Ok(1e3 * (1e9 * t).sin()),
        |_, _| Ok(false),
    );
    assert!(
        matches!(
            r,
            Err(IntegrateError::Limit(
                IntegrationLimit::WorkBudgetExhausted { .. }
            ))
        ),
        "{r:?}"
    );
}

#[test]
fn the_default_configs_hold_in_f32() {
    // The default Dopri5 rtol is raised to the f32 floor (100 f32::EPSILON) rather than refused.
    let c = ContinuousConfig::<f32, 1>::new(20.0, 0.1).unwrap();
    match c.integrator {
        Integrator::Dopri5 { rtol, .. } => assert_eq!(rtol, 100.0 * f32::EPSILON),
        other => panic!("{other:?}"),
    }
    let f = ContinuousConfig::<f64, 1>::new(20.0, 0.1).unwrap();
    assert!(matches!(f.integrator, Integrator::Dopri5 { rtol, .. } if rtol == 1e-8));
    assert!(SampledConfig::<f32, 1>::new(60.0, 30.0).is_ok());
}

#[test]
fn deserialised_configs_get_the_defaults_and_the_same_checks() {
    // A config written before budgets and event location: the defaults fill in.
    let json = r#"{"t0":0.0,"t_end":2.0,"fs":30.0,"integrator":{"Rk4":{"max_step":0.01}},
                   "update":"ForwardEuler","monitor":null}"#;
    let cfg: SampledConfig<f64, 1> = serde_json::from_str(json).unwrap();
    assert_eq!(cfg.budget, WorkBudget::default());
    assert_eq!(cfg.event_tolerance, asmc_core::sim::DEFAULT_EVENT_TOLERANCE);
    let out = run_sampled(
        &CALM,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &cfg,
    )
    .unwrap();
    assert_eq!(out.stop, Stop::Completed);
    // Deserialising does not go through `new`, but the run checks the same rules.
    let cfg: SampledConfig<f64, 1> = serde_json::from_str(&json.replace("2.0", "1e300")).unwrap();
    let e = run_sampled(
        &CALM,
        &controller(),
        &mut PerfectSensor,
        &mut (),
        x0(),
        &cfg,
    )
    .unwrap_err();
    assert_eq!((e.name.as_str(), e.value()), ("t_end", "1e300"));
}
