//! The hostile-input suite of the core (issue 9, item 6): every public constructor, every
//! law's `initial_state`, `evaluate` and `step`, the validators and the sampled simulator,
//! called with NaN, infinities, subnormals, the largest finite values, states on and beyond
//! the walls, `dt <= 0` and singular or ill-conditioned `Phi`, each call under
//! `catch_unwind`. Asserted: no panic, no `Ok` with a non-finite output, no invalid value
//! accepted (through `Deserialize` too). `ASMC_HOSTILE_CASES=N` scales the cases.

#[path = "hostile_common/mod.rs"]
mod hostile_common;

use asmc_constraints::{FunnelMap, IdentityMap, LogisticBox, PerformanceFunction};
use asmc_core::sim::{run_sampled, SampledConfig};
use asmc_core::{
    adaptive_pi_law, barrier_law, leakage_law, obeid_law, ppc_law, ptpb_law, validate,
    AdaptivePiGain, AdaptivePiParams, BarrierGain, BarrierLawParams, ConstantGain,
    DifferenceFilter, FeedbackController, FnModel, Gain, LeakageGain, LeakageLawParams, ObeidGain,
    ObeidParams, OutputLost, PForm, PerChannelLeakageGain, PerChannelSaturation, PerfectSensor,
    PiSurface, Plant, PpcParams, PtpbParams, Saturation, StateSpace, TimeBaseGenerator,
};
use hostile_common::{all_finite, hostile, near_box, property, Tally, Verdict};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

fn v2(a: f64, b: f64) -> Vector2<f64> {
    Vector2::new(a, b)
}

fn bad(cond: bool, why: impl FnOnce() -> String) -> Option<String> {
    (!cond).then(why)
}

/// `Ok` only if every input is finite: a constructor that accepts a NaN or an infinity
/// accepted an invalid value.
fn finite_inputs_only<T>(r: &Result<T, asmc_core::ParamError>, inputs: &[f64]) -> Verdict {
    match r {
        Err(_) => Verdict::Error,
        Ok(_) if all_finite(inputs) => Verdict::Ok,
        Ok(_) => Verdict::Bad(format!("accepted non-finite input {inputs:?}")),
    }
}

#[test]
fn constructors_refuse_what_they_must_and_deserialize_agrees() {
    property(
        "constructors",
        2000,
        prop::collection::vec(hostile(), 8),
        |t, v| {
            let what = || format!("{v:?}");
            t.call(what, || {
                finite_inputs_only(&LeakageGain::new(v[0], v[1], v[2]), &v[..3])
            });
            // Deserialising goes through the constructor: the same verdict (serde_json writes
            // a non-finite number as null, which must be refused too).
            t.call(what, || {
                let json = serde_json::json!({"eta": v[0], "rho": v[1], "kbar0": v[2]});
                let by_serde = serde_json::from_value::<LeakageGain<f64>>(json);
                let by_new = LeakageGain::new(v[0], v[1], v[2]);
                match (by_serde, by_new) {
                    (Ok(a), Ok(b)) if a == b => Verdict::Ok,
                    (Err(_), Err(_)) => Verdict::Error,
                    (Err(_), Ok(_)) if !all_finite(&v[..3]) => Verdict::Error,
                    (a, b) => Verdict::Bad(format!("serde {a:?} vs new {b:?}")),
                }
            });
            t.call(what, || {
                finite_inputs_only(&BarrierGain::new(v[3], v[4]), &v[3..5])
            });
            t.call(what, || {
                finite_inputs_only(
                    &ObeidGain::new(v[0], v2(v[1], v[2]), v2(v[3], v[4]), v2(v[5], v[6])),
                    &v[..7],
                )
            });
            t.call(what, || {
                finite_inputs_only(&ConstantGain::new(v2(v[5], v[6])), &v[5..7])
            });
            t.call(what, || {
                finite_inputs_only(&AdaptivePiGain::new(v[0], v[1], v[2], v[3]), &v[..4])
            });
            t.call(what, || {
                finite_inputs_only(&Saturation::new(v[7]), &v[7..8])
            });
            // The per-channel parts of issue 15.
            t.call(what, || {
                let r = PerChannelLeakageGain::new(v2(v[0], v[1]), v2(v[2], v[3]), v2(v[4], v[5]));
                finite_inputs_only(&r, &v[..6])
            });
            t.call(what, || {
                finite_inputs_only(&PerChannelSaturation::new(v2(v[6], v[7])), &v[6..8])
            });
            t.call(what, || {
                Tally::judge(DifferenceFilter::new([v[0], v[1], v[2]]), |f| {
                    let w = f.weights();
                    bad(
                        w.iter().all(|w| w.is_finite() && *w >= 0.0)
                            && (w.iter().sum::<f64>() - 1.0).abs() <= 1e-9,
                        || format!("accepted weights {w:?}"),
                    )
                })
            });
            t.call(what, || {
                let r = PiSurface::new(v2(v[0], v[1]), v[2]);
                finite_inputs_only(&r, &v[..3])
            });
            t.call(what, || {
                let r = TimeBaseGenerator::<f64>::new(v[3], v[4], PForm::ThetaDot);
                finite_inputs_only(&r, &v[3..5])
            });
            t.call(what, || {
                let r = FnModel::new(
                    |_: &Vector2<f64>| Matrix2::<f64>::identity(),
                    |_: &Vector2<f64>| 0.0,
                    v[5],
                );
                finite_inputs_only(&r, &v[5..6])
            });
            t.call(what, || {
                let m = Matrix2::new(v[0], v[1], v[2], v[3]);
                Tally::judge(validate::spd("Gamma", &m), |_| {
                    // Accepted: finite, and the symmetric part has a Cholesky factorisation.
                    let s = (m + m.transpose()) * 0.5;
                    bad(all_finite(m.iter()) && s.cholesky().is_some(), || {
                        format!("spd accepted {m:?}")
                    })
                })
            });
            t.call(what, || {
                let m = Matrix2::new(v[4], v[5], v[6], v[7]);
                Tally::judge(validate::spsd("Gamma", &m), |_| {
                    bad(all_finite(m.iter()), || format!("spsd accepted {m:?}"))
                })
            });
        },
    );
}

#[test]
fn law_constructors_refuse_non_finite_gains() {
    property(
        "law constructors",
        1000,
        (prop::collection::vec(hostile(), 7), 0usize..7),
        |t, (v, field)| {
            let model = FnModel::new(
                |_: &Vector2<f64>| Matrix2::<f64>::identity(),
                |x: &Vector2<f64>| x.norm(),
                0.5,
            )
            .unwrap();
            let what = || format!("{v:?} field {field}");
            let bx = LogisticBox::new(v2(-0.38, -0.47), v2(0.40, 0.11)).unwrap();
            t.call(what, || {
                let mut p = LeakageLawParams::paper();
                let x = v[field];
                match field {
                    0 => p.omega[0] = x,
                    1 => p.mu = x,
                    2 => p.gamma[(0, 1)] = x,
                    3 => p.eta = x,
                    4 => p.rho = x,
                    5 => p.eps = x,
                    _ => p.kbar0 = x,
                }
                finite_inputs_only(&leakage_law(model, bx, &p), &[x])
            });
            t.call(what, || {
                let mut p = BarrierLawParams::paper();
                let x = v[field];
                match field {
                    0 => p.omega[1] = x,
                    1 => p.mu = x,
                    2 => p.iota = x,
                    3 => p.tc = x,
                    4 => p.eps_t = x,
                    _ => p.varrho = x,
                }
                finite_inputs_only(&barrier_law(model, bx, &p), &[x])
            });
            t.call(what, || {
                let mut p = ObeidParams::paper();
                let x = v[field];
                match field {
                    0 => p.gbar = x,
                    1 => p.gamma0[0] = x,
                    2 => p.eps[1] = x,
                    _ => p.f[0] = x,
                }
                finite_inputs_only(&obeid_law(model, bx, &p), &[x])
            });
            t.call(what, || {
                let mut p = PtpbParams::paper();
                let x = v[field];
                match field {
                    0 => p.tc = x,
                    1 => p.eps = x,
                    2 => p.alpha = x,
                    3 => p.iota = x,
                    _ => p.theta = x,
                }
                finite_inputs_only(&ptpb_law(model, bx, &p), &[x])
            });
            t.call(what, || {
                let mut p = PpcParams::paper();
                let x = v[field];
                match field {
                    0..=2 => p.k1[field % 2] = x,
                    _ => p.k2[field % 2] = x,
                }
                finite_inputs_only(&ppc_law(model, IdentityMap, &p), &[x])
            });
            t.call(what, || {
                let mut p = AdaptivePiParams::paper();
                let x = v[field];
                match field {
                    0 => p.kp_bar = x,
                    1 => p.beta = x,
                    2 => p.iota = x,
                    3 => p.sigma = x,
                    4 => p.gamma = x,
                    _ => p.khat0 = x,
                }
                finite_inputs_only(&adaptive_pi_law(model, IdentityMap, &p), &[x])
            });
        },
    );
}

/// A controller call's outputs checked: `u`, the state and its derivative finite, the gain
/// finite and `>= 0`.
fn check_evaluation<S: StateSpace<f64>>(ev: &asmc_core::Evaluation<f64, 2, S>) -> Option<String> {
    let gain_ok = match ev.signals.gain {
        Gain::Scalar(k) | Gain::NormProportional(k) => k.is_finite() && k >= 0.0,
        Gain::PerChannel(k) => k.iter().all(|v| v.is_finite() && *v >= 0.0),
    };
    if !all_finite(ev.u.iter()) {
        Some(format!("u = {:?}", ev.u))
    } else if !ev.derivative.is_finite() || !ev.state.is_finite() {
        Some(format!(
            "state {:?}, derivative {:?}",
            ev.state, ev.derivative
        ))
    } else if !gain_ok {
        Some(format!("gain {:?}", ev.signals.gain))
    } else {
        None
    }
}

/// `initial_state`, `evaluate` (at a hostile point, with a hostile multiple of the state)
/// and `step` (with a hostile `dt`) of one controller.
fn exercise<C: FeedbackController<f64, 2>>(t: &mut Tally, c: &C, v: &[f64]) {
    let what = || format!("{v:?}");
    let x0 = v2(v[0], v[1]);
    let mut state = None;
    t.call(what, || {
        let r = c.initial_state(v[2], &x0);
        if let Ok(s) = &r {
            state = Some(*s);
        }
        Tally::judge(r, |s| {
            bad(s.is_finite() && c.check_state(v[2], s).is_ok(), || {
                format!("initial state {s:?}")
            })
        })
    });
    let Some(s0) = state else { return };
    // A hostile state: the initial one scaled by 1 + v[5] (zero, negated, huge, NaN ...).
    let s = s0.axpy(v[5], &s0);
    let x = v2(v[3], v[4]);
    t.call(what, || {
        Tally::judge(c.evaluate(v[6], &x, &s), check_evaluation)
    });
    t.call(what, || {
        Tally::judge(c.evaluate_stage(v[6], &x, &s0), check_evaluation)
    });
    t.call(what, || {
        Tally::judge(c.step(v[6], &x, &s, v[7]), |(ev, next)| {
            check_evaluation(ev).or_else(|| {
                bad(
                    next.is_finite() && c.check_state(v[6], next).is_ok(),
                    || format!("next state {next:?}"),
                )
            })
        })
    });
    t.call(what, || {
        Tally::judge(c.step(v[6], &x0, &s0, v[7]), |(ev, _)| check_evaluation(ev))
    });
}

#[test]
fn every_law_evaluates_and_steps_safely() {
    property(
        "evaluate and step",
        3000,
        (
            prop::collection::vec(hostile(), 11),
            prop::collection::vec(near_box(), 4),
            0usize..7,
        ),
        |t, (mut v, x, law)| {
            // Measurements mostly inside the box, so that the laws' evaluations are reached.
            (v[0], v[1], v[3], v[4]) = (x[0], x[1], x[2], x[3]);
            // Phi = [[1, a], [b, c]]: singular, ill-conditioned or non-finite for hostile
            // entries; alpha0 = |x| scaled by a hostile factor (NaN included).
            let (a, b, cc, scale) = (v[8], v[9], v[10], v[5]);
            let phi = move |x: &Vector2<f64>| Matrix2::new(1.0, a, b * x[0], cc);
            let model = FnModel::new(phi, move |x: &Vector2<f64>| scale * x.norm(), 0.5).unwrap();
            let bx = LogisticBox::new(v2(-0.38, -0.47), v2(0.40, 0.11)).unwrap();
            let funnel = FunnelMap::over_box(
                v2(-0.38, -0.47),
                v2(0.40, 0.11),
                &PerformanceFunction::ppc_paper(),
            )
            .unwrap();
            match law {
                0 => exercise(
                    t,
                    &leakage_law(model, bx, &LeakageLawParams::paper()).unwrap(),
                    &v,
                ),
                1 => exercise(
                    t,
                    &leakage_law(model, IdentityMap, &LeakageLawParams::paper()).unwrap(),
                    &v,
                ),
                2 => exercise(
                    t,
                    &barrier_law(model, bx, &BarrierLawParams::paper()).unwrap(),
                    &v,
                ),
                3 => exercise(t, &obeid_law(model, bx, &ObeidParams::paper()).unwrap(), &v),
                4 => exercise(t, &ptpb_law(model, bx, &PtpbParams::paper()).unwrap(), &v),
                5 => exercise(t, &ppc_law(model, funnel, &PpcParams::paper()).unwrap(), &v),
                _ => exercise(
                    t,
                    &adaptive_pi_law(model, funnel, &AdaptivePiParams::paper()).unwrap(),
                    &v,
                ),
            }
        },
    );
}

/// The composition of issue 15's parts (a per-channel log-barrier funnel, the per-channel
/// gain and saturation, a hostile known drift, the stop or the clamp policy) evaluated and
/// stepped with hostile measurements, states and regressors: typed errors or finite outputs.
#[test]
fn the_per_channel_composition_evaluates_and_steps_safely() {
    use asmc_constraints::ChannelFunnel;
    use asmc_core::{
        ConstraintPolicy, Controller, ControllerParams, PerChannelLeakageGain,
        PerChannelSaturation, WithKnownDrift,
    };
    property(
        "per-channel composition",
        2000,
        (
            prop::collection::vec(hostile(), 11),
            prop::collection::vec(near_box(), 4),
            any::<bool>(),
        ),
        |t, (mut v, x, clamp)| {
            (v[0], v[1], v[3], v[4]) = (x[0], x[1], x[2], x[3]);
            let (a, b, cc, d) = (v[8], v[9], v[10], v[5]);
            let phi = move |x: &Vector2<f64>| Matrix2::new(1.0, a, b * x[0], cc);
            let model = WithKnownDrift::new(
                FnModel::new(phi, |x: &Vector2<f64>| x.norm(), 0.5).unwrap(),
                move |x: &Vector2<f64>, t: f64| v2(d * x[1], t.sin() * d),
            );
            let funnel =
                ChannelFunnel::log_barrier(v2(0.4, 0.3), v2(0.05, 0.02), v2(0.5, 1.0)).unwrap();
            let policy = if clamp {
                ConstraintPolicy::Clamp {
                    margin: f64::EPSILON,
                }
            } else {
                ConstraintPolicy::Stop
            };
            let law = Controller::builder(model, funnel)
                .surface(PiSurface::new(v2(0.2, 0.2), 1.0).unwrap())
                .gain(
                    PerChannelLeakageGain::new(v2(1.0, 1.0), v2(0.1, 0.1), v2(0.01, 0.01)).unwrap(),
                )
                .switching(PerChannelSaturation::new(v2(0.1, 0.2)).unwrap())
                .params(
                    ControllerParams::new()
                        .with_gamma(Matrix2::identity())
                        .with_constraint_policy(policy),
                )
                .build()
                .unwrap();
            exercise(t, &law, &v);
        },
    );
}

/// `xdot = a + u` with a hostile constant drift `a`; the output is the state.
#[derive(Debug, Clone, Copy)]
struct Drift(Vector2<f64>);

impl Plant<f64, 2> for Drift {
    type State = (Vector2<f64>, Vector2<f64>);
    fn derivative(&self, _t: f64, s: &Self::State) -> Self::State {
        (self.0 + s.1, Vector2::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &Vector2<f64>) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<Vector2<f64>, OutputLost> {
        Ok(s.0)
    }
}

/// The longest run the suite simulates, in samples: spans are kept short because the work
/// budgets of the simulator are another part's (a longer or infinite `t_end` is skipped).
const MAX_SAMPLES: f64 = 300.0;

#[test]
fn the_sampled_simulator_ends_with_a_typed_outcome() {
    property(
        "sampled simulator",
        500,
        (prop::collection::vec(hostile(), 6), 0usize..3),
        |t, (v, law)| {
            let (t_end, fs) = (v[0], v[1].abs() * 100.0);
            // NaN, infinite and non-positive spans must be refused (the configuration's work
            // budget refuses an infinite one); finite long ones are skipped to keep the suite
            // short.
            let samples = t_end * fs;
            if t_end.is_finite() && t_end > 0.0 && (samples.is_nan() || samples > MAX_SAMPLES) {
                t.skipped += 1;
                return;
            }
            let model = FnModel::new(
                |_: &Vector2<f64>| Matrix2::<f64>::identity(),
                |_: &Vector2<f64>| 0.0,
                0.5,
            )
            .unwrap();
            let plant = Drift(v2(v[2], v[3]));
            let x0 = (v2(v[4] * 0.1, v[5] * 0.1), Vector2::zeros());
            let cfg = SampledConfig::new(t_end, fs);
            let what = || format!("{v:?} law {law}");
            let judge = |r: Result<asmc_core::sim::Outcome, asmc_core::ParamError>| {
                Tally::judge(r, |o| {
                    bad(o.t_end.is_finite() && o.t_end <= t_end, || format!("{o:?}"))
                })
            };
            let bx = LogisticBox::new(v2(-0.38, -0.47), v2(0.40, 0.11)).unwrap();
            t.call(what, || {
                let cfg = match &cfg {
                    Ok(cfg) => cfg,
                    Err(e) => return judge(Err(e.clone())),
                };
                match law {
                    0 => judge(run_sampled(
                        &plant,
                        &leakage_law(model, bx, &LeakageLawParams::paper()).unwrap(),
                        &mut PerfectSensor,
                        &mut (),
                        x0,
                        cfg,
                    )),
                    1 => judge(run_sampled(
                        &plant,
                        &barrier_law(model, bx, &BarrierLawParams::paper()).unwrap(),
                        &mut PerfectSensor,
                        &mut (),
                        x0,
                        cfg,
                    )),
                    _ => judge(run_sampled(
                        &plant,
                        &obeid_law(model, bx, &ObeidParams::paper()).unwrap(),
                        &mut PerfectSensor,
                        &mut (),
                        x0,
                        cfg,
                    )),
                }
            });
        },
    );
}
