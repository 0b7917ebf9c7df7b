//! The hostile-input suite of the constraint maps (issue 9, item 6): the constructors of
//! `LogisticBox` and `FunnelMap` (and their `Deserialize`), and both directions, the Jacobian
//! and the uncertainty gain of every map, with NaN, infinities, subnormals, the largest
//! finite values, and states on and beyond the walls, each call under `catch_unwind`.
//! Asserted: no panic; a map accepted only with finite corners and a finite width; from a
//! finite input, `to_unconstrained` is `Ok` only with a finite `zeta`, and `to_constrained`,
//! the Jacobian and `g` are never NaN, `x` stays in the closed box, the Jacobian is finite
//! and `>= 0`, `g > 0`. `ASMC_HOSTILE_CASES=N` scales the cases.

#[path = "../../asmc-core/tests/hostile_common/mod.rs"]
mod hostile_common;

use asmc_constraints::{
    BarrierForm, ChannelFunnel, ConstraintMap, FunnelMap, IdentityMap, LogisticBox,
};
use hostile_common::{all_finite, hostile, property, Tally, Verdict};
use nalgebra::Vector2;
use proptest::prelude::*;

fn v2(a: f64, b: f64) -> Vector2<f64> {
    Vector2::new(a, b)
}

/// Both directions, the Jacobian and `g` of `map` at hostile points, against the closed
/// box `[lo, hi]` the map keeps `x` in at `t` (`None`: no box).
fn exercise<M: ConstraintMap<f64, 2>>(t: &mut Tally, map: &M, v: &[f64], what: &str) {
    let time = v[4].abs();
    let x = v2(v[0], v[1]);
    let zeta = v2(v[2], v[3]);
    let desc = || format!("{what} at x = {x:?}, zeta = {zeta:?}, t = {time}");
    let bounds = map.bounds(time);
    let finite_in = all_finite(x.iter()) && time.is_finite();
    t.call(desc, || {
        Tally::judge(map.to_unconstrained(&x, time), |z| {
            if finite_in && !all_finite(z.iter()) {
                return Some(format!("zeta = {z:?}"));
            }
            // On the way back the state lands in the closed box (rounding may reach a wall).
            let back = map.to_constrained(z, time);
            match bounds {
                Some((lo, hi)) if !(0..2).all(|k| lo[k] <= back[k] && back[k] <= hi[k]) => {
                    Some(format!("round trip {back:?} outside [{lo:?}, {hi:?}]"))
                }
                _ => None,
            }
        })
    });
    if !(all_finite(zeta.iter()) && time.is_finite()) {
        return;
    }
    t.call(desc, || {
        let back = map.to_constrained(&zeta, time);
        let jac = map.jacobian(&zeta, time);
        let g = map.uncertainty_gain(&zeta, time);
        let inside = match bounds {
            Some((lo, hi)) => (0..2).all(|k| lo[k] <= back[k] && back[k] <= hi[k]),
            None => all_finite(back.iter()),
        };
        if !inside {
            Verdict::Bad(format!("x = {back:?} outside {bounds:?}"))
        } else if !jac.iter().all(|j| j.is_finite() && *j >= 0.0) {
            Verdict::Bad(format!("Jacobian {jac:?}"))
        } else if !g.iter().all(|g| *g > 0.0) {
            // `g` grows like e^|zeta| and may overflow to +inf far out; never NaN or <= 0.
            Verdict::Bad(format!("g = {g:?}"))
        } else {
            Verdict::Ok
        }
    });
}

#[test]
fn maps_are_refused_or_safe_everywhere() {
    property(
        "maps",
        3000,
        (prop::collection::vec(hostile(), 10), 0usize..4),
        |t, (v, kind)| {
            let (d1, d2) = (v2(v[5], v[6]), v2(v[7], v[8]));
            let what = || format!("{v:?} kind {kind}");
            match kind {
                0 => {
                    let mut made = None;
                    t.call(what, || {
                        let r = LogisticBox::new(d1, d2);
                        made = r.as_ref().ok().copied();
                        Tally::judge(r, |b| {
                            let w = b.lambda();
                            (!(all_finite(w.iter())
                                && all_finite(d1.iter())
                                && all_finite(d2.iter())))
                            .then(|| format!("accepted corners {d1:?}, {d2:?}, width {w:?}"))
                        })
                    });
                    // Deserialize goes through the constructor.
                    t.call(what, || {
                        let json =
                            serde_json::json!({"delta1": [d1[0], d1[1]], "delta2": [d2[0], d2[1]]});
                        let by_serde = serde_json::from_value::<LogisticBox<f64, 2>>(json);
                        match (by_serde, made) {
                            (Ok(a), Some(b)) if a == b => Verdict::Ok,
                            (Err(_), None) => Verdict::Error,
                            (Err(_), Some(_)) if !all_finite(d1.iter().chain(d2.iter())) => {
                                Verdict::Error
                            }
                            (a, b) => Verdict::Bad(format!("serde {a:?} vs new {b:?}")),
                        }
                    });
                    if let Some(b) = made {
                        exercise(t, &b, &v, "LogisticBox");
                    }
                }
                1 => {
                    let mut made = None;
                    t.call(what, || {
                        let r = FunnelMap::from_box(-d1.abs(), d2, v[9], v[4].abs(), v[3]);
                        made = r.as_ref().ok().copied();
                        Tally::judge(r, |f| {
                            let ok =
                                all_finite(f.lower(0.0).iter()) && all_finite(f.upper(0.0).iter());
                            (!ok).then(|| format!("accepted {f:?}"))
                        })
                    });
                    if let Some(f) = made {
                        exercise(t, &f, &v, "FunnelMap::from_box");
                    }
                }
                2 => {
                    let mut made = None;
                    t.call(what, || {
                        let r = FunnelMap::new(d1, d2, v[9], v[4], v[3]);
                        made = r.as_ref().ok().copied();
                        Tally::judge(r, |f| {
                            let ok = all_finite(f.lower(0.0).iter())
                                && all_finite(f.upper(0.0).iter())
                                && f.rho0().is_finite()
                                && f.rho_inf() > 0.0
                                && f.l() >= 0.0;
                            (!ok).then(|| format!("accepted {f:?}"))
                        })
                    });
                    t.call(what, || {
                        let json = serde_json::json!({
                            "lower_scale": [d1[0], d1[1]], "upper_scale": [d2[0], d2[1]],
                            "rho0": v[9], "rho_inf": v[4], "l": v[3]});
                        let by_serde = serde_json::from_value::<FunnelMap<f64, 2>>(json);
                        match (by_serde, made) {
                            (Ok(a), Some(b)) if a == b => Verdict::Ok,
                            (Err(_), _) => Verdict::Error,
                            (a, b) => Verdict::Bad(format!("serde {a:?} vs new {b:?}")),
                        }
                    });
                    if let Some(f) = made {
                        exercise(t, &f, &v, "FunnelMap::new");
                    }
                }
                _ => exercise(t, &IdentityMap, &v, "IdentityMap"),
            }
        },
    );
}

/// The per-channel funnel (issue 15): accepted only with finite, positive, representable
/// walls and finite rates, and safe everywhere as the other maps.
#[test]
fn channel_funnels_are_refused_or_safe_everywhere() {
    property(
        "channel funnels",
        3000,
        (prop::collection::vec(hostile(), 10), any::<bool>()),
        |t, (v, full)| {
            let (p0, pinf, gamma) = (v2(v[5], v[6]), v2(v[7], v[8]), v2(v[9], v[3].abs()));
            let form = if full {
                BarrierForm::Full
            } else {
                BarrierForm::Half
            };
            let what = || format!("{v:?} {form:?}");
            let mut made = None;
            t.call(what, || {
                let r = ChannelFunnel::new(p0, pinf, gamma, form);
                made = r.as_ref().ok().copied();
                Tally::judge(r, |f| {
                    let ok = all_finite(f.p(0.0).iter())
                        && f.p(0.0).iter().all(|p| *p > 0.0)
                        && f.p_inf().iter().all(|p| *p > 0.0 && p.is_finite())
                        && f.gamma().iter().all(|g| *g >= 0.0 && g.is_finite());
                    (!ok).then(|| format!("accepted {f:?}"))
                })
            });
            if let Some(f) = made {
                exercise(t, &f, &v, "ChannelFunnel::new");
            }
        },
    );
}

#[test]
fn the_paper_box_is_safe_on_and_beyond_its_walls() {
    let b = LogisticBox::new(v2(-0.38, -0.47), v2(0.40, 0.11)).unwrap();
    property(
        "paper box",
        3000,
        prop::collection::vec(hostile(), 10),
        |t, v| exercise(t, &b, &v, "paper box"),
    );
}

#[test]
fn boxes_and_funnels_too_wide_to_represent_are_refused() {
    let e = LogisticBox::new(Vector2::repeat(-f64::MAX), Vector2::repeat(f64::MAX)).unwrap_err();
    assert_eq!(e.name, "delta2 - delta1[0]");
    assert!(e.to_string().len() < 120, "short values: {e}");
    // Half the range on each side is representable: accepted, and both directions finite.
    let half = f64::MAX / 2.0;
    let b = LogisticBox::new(Vector2::repeat(-half), Vector2::repeat(half)).unwrap();
    let z = b.to_unconstrained(&v2(1e300, -1e300), 0.0).unwrap();
    assert!(all_finite(z.iter()));
    assert!(all_finite(b.to_constrained(&z, 0.0).iter()));
    // A funnel whose Jacobian's 2 a b (a + b) overflows.
    let big = Vector2::repeat(1e103);
    assert_eq!(
        FunnelMap::new(big, big, 1.0, 0.1, 0.2).unwrap_err().name,
        "c_lo + c_up[0]"
    );
    assert!(FunnelMap::new(
        Vector2::repeat(1e100),
        Vector2::repeat(1e100),
        1.0,
        0.1,
        0.2
    )
    .is_ok());
    // The same through from_box.
    assert!(FunnelMap::from_box(
        Vector2::repeat(-1e200),
        Vector2::repeat(1e200),
        1.0,
        0.1,
        0.2
    )
    .is_err());
}
