//! A trajectory grazing a wall: `x_0 = sin(w t)`, whose peak 1 stays `1e-9` inside a wall at
//! `1 + 1e-9`, with Dopri5 at `rtol = 1e-7` (`atol = 1e-9`, the integrator's own error is of
//! the margin's size), with and without dense output. Near some peaks the numerical solution
//! comes within an ulp of the wall, where every trial step fails a stage beyond it.

use asmc_core::sim::{run_continuous, BoxMonitor, ContinuousConfig, Integrator, Sample, Stop};
use asmc_core::{ControlError, Evaluation, FeedbackController, Gain, OutputLost, Plant, Signals};
use nalgebra::Vector2;

type V2 = Vector2<f64>;

/// `x_0' = w cos(w t)`.
struct Oscillator {
    w: f64,
}

impl Plant<f64, 2> for Oscillator {
    type State = (V2, V2);
    fn derivative(&self, t: f64, _s: &Self::State) -> Self::State {
        (V2::new(self.w * (self.w * t).cos(), 0.0), V2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &V2) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<V2, OutputLost> {
        Ok(s.0)
    }
}

/// `u = 0`, no state.
struct Idle;

impl FeedbackController<f64, 2> for Idle {
    type State = ();
    fn initial_state(&self, _t0: f64, _x0: &V2) -> Result<Self::State, ControlError> {
        Ok(())
    }
    fn evaluate(
        &self,
        _t: f64,
        x: &V2,
        _s: &Self::State,
    ) -> Result<Evaluation<f64, 2, Self::State>, ControlError> {
        Ok(Evaluation {
            u: V2::zeros(),
            state: (),
            derivative: (),
            signals: Signals {
                zeta: *x,
                chi: *x,
                sigma: *x,
                kappa: V2::zeros(),
                e: *x,
                gain: Gain::Scalar(0.0),
                h: 1.0,
                f_norm: 1.0,
                v: V2::zeros(),
                restarted: false,
                clamped: false,
            },
        })
    }
    fn has_discrete_transitions(&self) -> bool {
        false
    }
}

/// Every grazing run (`w = 0.5 + 0.002 i`, 7,500 runs per spacing and mode, 6 s, a budget of
/// 50,000 steps) completes or stops located at a wall crossing of its numerical solution: at
/// the upper wall, next to a peak of `sin(w t)` (within 1e-3 s), at the wall to within the
/// integrator's accuracy (on or at most 1e-12 past it). Before the step control located the event of a step below
/// the state's resolution, 5 and 9 of the runs exhausted the budget at 0.1 s (without and
/// with dense output) and 37 and 61 at 0.02 s, alternating ~1e-11 s accepted and rejected
/// steps at the peak; the runs that completed then complete now (6,959, 7,119, 7,414, 7,102).
#[test]
fn a_grazing_trajectory_completes_or_stops_located() {
    let margin = 1e-9;
    let upper = 1.0 + margin;
    let monitor = BoxMonitor::new(V2::new(-2.0, -1.0), V2::new(upper, 1.0)).unwrap();
    for record_dt in [0.1, 0.02] {
        for dense in [false, true] {
            let mut completed = 0;
            for i in 0..7500 {
                let w = 0.5 + f64::from(i) * 0.002;
                let mut cfg = ContinuousConfig::new(6.0, record_dt).unwrap();
                cfg.integrator = Integrator::Dopri5 {
                    rtol: 1e-7,
                    atol: 1e-9,
                    max_step: 0.1,
                };
                cfg.dense_output = dense;
                cfg.budget.max_steps = 50_000;
                cfg.monitor = Some(monitor);
                let mut obs = |_s: &Sample<'_, f64, 2, (V2, V2), ()>| {};
                let out = run_continuous(
                    &Oscillator { w },
                    &Idle,
                    &mut obs,
                    (V2::zeros(), V2::zeros()),
                    &cfg,
                )
                .unwrap();
                let at = format!("w = {w}, record_dt {record_dt}, dense {dense}");
                match out.stop {
                    Stop::Completed => completed += 1,
                    Stop::ConstraintViolated {
                        t,
                        component,
                        value,
                        ..
                    } => {
                        assert_eq!(component, 0, "{at}");
                        let peaks = (w * t - core::f64::consts::FRAC_PI_2) / core::f64::consts::TAU;
                        let from_peak = (peaks - peaks.round()) * core::f64::consts::TAU / w;
                        assert!(
                            from_peak.abs() < 1e-3,
                            "{at}: stop at {t}, {from_peak} from a peak"
                        );
                        // Located on or just past the wall (measured: 0 to 4.3e-14 past it).
                        assert!(value >= upper && value - upper < 1e-12, "{at}: {value}");
                    }
                    other => panic!("{at}: {other:?}"),
                }
            }
            // The runs whose numerical peaks stay inside complete: the same runs as before the
            // change (deterministic counts).
            let expected = match (record_dt == 0.1, dense) {
                (true, false) => 6959,
                (true, true) => 7119,
                (false, false) => 7414,
                (false, true) => 7102,
            };
            assert_eq!(completed, expected, "record_dt {record_dt}, dense {dense}");
        }
    }
}

/// `x' = w sin(w t)` from rest (`k1 = 0` at the start): the exact path `1 - cos(w t)` stays in
/// `[0, 2]`, 0.2 below a wall at 2.2, but a long first step overshoots the wall at an inner
/// stage for `w >= 24`. Such a failure is far from the step's start, so the step is shortened
/// and every run completes. (Found by review: when the resolution test measured `h k1`, which
/// is zero at rest for every step length, 714 of these 800 runs stopped on the wall at
/// t ~ 0.1 s, on a wall the path never reaches.)
#[test]
fn a_start_at_rest_with_an_overshooting_stage_completes() {
    struct FromRest {
        w: f64,
    }
    impl Plant<f64, 2> for FromRest {
        type State = (V2, V2);
        fn derivative(&self, t: f64, _s: &Self::State) -> Self::State {
            (V2::new(self.w * (self.w * t).sin(), 0.0), V2::zeros())
        }
        fn apply_command(&self, _t: f64, s: &Self::State, u: &V2) -> Self::State {
            (s.0, *u)
        }
        fn output(&self, _t: f64, s: &Self::State) -> Result<V2, OutputLost> {
            Ok(s.0)
        }
    }
    let monitor = BoxMonitor::new(V2::new(-1.0, -1.0), V2::new(2.2, 1.0)).unwrap();
    let mut incomplete = Vec::new();
    for dense in [false, true] {
        for i in 0..400 {
            let w = 5.0 + 0.5 * f64::from(i);
            let mut cfg = ContinuousConfig::new(2.0, 1.0).unwrap();
            cfg.integrator = Integrator::Dopri5 {
                rtol: 1e-7,
                atol: 1e-9,
                max_step: 1.0,
            };
            cfg.dense_output = dense;
            cfg.monitor = Some(monitor);
            let mut obs = |_s: &Sample<'_, f64, 2, (V2, V2), ()>| {};
            let out = run_continuous(
                &FromRest { w },
                &Idle,
                &mut obs,
                (V2::zeros(), V2::zeros()),
                &cfg,
            )
            .unwrap();
            if out.stop != Stop::Completed {
                incomplete.push(format!("w {w}, dense {dense}: {:?}", out.stop));
            }
        }
    }
    assert!(
        incomplete.is_empty(),
        "{} of 800: {:?}",
        incomplete.len(),
        &incomplete[..incomplete.len().min(5)]
    );
}
