//! Every validated part deserialises through its constructor's checks: a JSON value that breaks
//! a rule is refused with the constructor's `ParamError` message, and a valid one round-trips
//! equal.
use asmc_core::{
    AdaptivePiGain, BarrierGain, ConstantGain, LeakageGain, ObeidGain, PForm, ParamError,
    PiSurface, Saturation, TimeBaseGenerator,
};
use nalgebra::Vector2;
use serde::{de::DeserializeOwned, Serialize};
use serde_json::{json, Value};

/// `valid` round-trips equal; with `field` set to `bad` it is refused with `expected`'s message.
fn check<V>(valid: V, field: &str, bad: Value, expected: ParamError)
where
    V: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug,
{
    let text = serde_json::to_string(&valid).unwrap();
    assert_eq!(serde_json::from_str::<V>(&text).unwrap(), valid, "{text}");
    let mut v = serde_json::to_value(&valid).unwrap();
    assert!(v.get(field).is_some(), "{field} in {text}");
    v[field] = bad;
    let err = serde_json::from_value::<V>(v.clone())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&expected.to_string()),
        "{v}: `{err}` does not carry `{expected}`"
    );
}

#[test]
fn leakage_gain() {
    let g = LeakageGain::new(0.025, 500.0, 0.01).unwrap();
    check(
        g,
        "kbar0",
        json!(0.0),
        LeakageGain::new(0.025, 500.0, 0.0).unwrap_err(),
    );
    check(
        g,
        "eta",
        json!(-1.0),
        LeakageGain::new(-1.0, 500.0, 0.01).unwrap_err(),
    );
}

#[test]
fn barrier_gain() {
    let g = BarrierGain::new(0.015, 1.0).unwrap();
    check(
        g,
        "eps_t",
        json!(0.0),
        BarrierGain::new(0.015, 0.0).unwrap_err(),
    );
    let h = BarrierGain::without_state_dependence(0.06, 0.18).unwrap();
    check(
        h,
        "varrho",
        json!(-0.06),
        BarrierGain::new(-0.06, 0.18).unwrap_err(),
    );
    let back: BarrierGain<f64> = serde_json::from_str(&serde_json::to_string(&h).unwrap()).unwrap();
    assert!(!back.is_state_dependent());
}

#[test]
fn obeid_gain() {
    let v = |a: f64, b: f64| Vector2::new(a, b);
    let g = ObeidGain::new(12.2, v(15.0, 10.0), v(0.08, 0.03), v(17.0, 9.0)).unwrap();
    let bad = ObeidGain::new(12.2, v(15.0, 10.0), v(0.08, -0.03), v(17.0, 9.0)).unwrap_err();
    assert_eq!(bad.name, "eps[1]");
    check(g, "eps", json!([0.08, -0.03]), bad);
    let bad = ObeidGain::new(-1.0, v(15.0, 10.0), v(0.08, 0.03), v(17.0, 9.0)).unwrap_err();
    check(g, "gbar", json!(-1.0), bad);
}

#[test]
fn constant_gain() {
    let g = ConstantGain::new(Vector2::new(0.1, 0.16)).unwrap();
    let bad = ConstantGain::new(Vector2::new(0.1, 0.0)).unwrap_err();
    check(g, "k", json!([0.1, 0.0]), bad);
}

#[test]
fn adaptive_pi_gain() {
    let g = AdaptivePiGain::new(0.05, 0.05, 0.1, 0.0).unwrap();
    check(
        g,
        "leakage",
        json!(0.0),
        AdaptivePiGain::new(0.05, 0.05, 0.0, 0.0).unwrap_err(),
    );
    check(
        g,
        "khat0",
        json!(-1.0),
        AdaptivePiGain::new(0.05, 0.05, 0.1, -1.0).unwrap_err(),
    );
}

#[test]
fn pi_surface() {
    let s = PiSurface::new(Vector2::new(0.2, 0.2), 0.75).unwrap();
    check(
        s,
        "mu",
        json!(1.5),
        PiSurface::new(Vector2::new(0.2, 0.2), 1.5).unwrap_err(),
    );
    let bad = PiSurface::new(Vector2::new(0.2, -0.2), 0.75).unwrap_err();
    check(s, "omega", json!([0.2, -0.2]), bad);
}

#[test]
fn saturation() {
    let s = Saturation::new(0.1).unwrap();
    check(
        s,
        "eps",
        json!(0.0),
        Saturation::<f64>::new(0.0).unwrap_err(),
    );
}

#[test]
fn time_base_generator() {
    let g = TimeBaseGenerator::new(10.0, 0.1, PForm::ThetaDot).unwrap();
    check(
        g,
        "iota",
        json!(0.0),
        TimeBaseGenerator::new(10.0, 0.0, PForm::ThetaDot).unwrap_err(),
    );
    check(
        g,
        "tc",
        json!(-10.0),
        TimeBaseGenerator::new(-10.0, 0.1, PForm::ThetaDot).unwrap_err(),
    );
    let p = TimeBaseGenerator::new(1.0, 0.1, PForm::Printed).unwrap();
    check(
        p,
        "tc",
        json!(0.0),
        TimeBaseGenerator::new(0.0, 0.1, PForm::Printed).unwrap_err(),
    );
}

#[test]
fn f32_parts_round_trip_too() {
    let g = LeakageGain::<f32>::new(0.025, 500.0, 0.01).unwrap();
    check(
        g,
        "rho",
        json!(0.0),
        LeakageGain::<f32>::new(0.025, 0.0, 0.01).unwrap_err(),
    );
}

#[test]
fn per_channel_leakage_gain() {
    use asmc_core::PerChannelLeakageGain;
    let g = PerChannelLeakageGain::new(
        Vector2::new(1.0, 2.0),
        Vector2::new(0.1, 0.2),
        Vector2::new(0.5, 0.5),
    )
    .unwrap();
    let bad = PerChannelLeakageGain::new(
        Vector2::new(1.0, 2.0),
        Vector2::new(0.1, -0.2),
        Vector2::new(0.5, 0.5),
    )
    .unwrap_err();
    check(g, "rho", json!([0.1, -0.2]), bad);
}

#[test]
fn per_channel_saturation() {
    use asmc_core::PerChannelSaturation;
    let s = PerChannelSaturation::new(Vector2::new(0.1, 0.3)).unwrap();
    let bad = PerChannelSaturation::new(Vector2::new(0.0, 0.3)).unwrap_err();
    check(s, "eps", json!([0.0, 0.3]), bad);
}
