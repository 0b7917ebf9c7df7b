//! The constraint maps deserialise through their constructors' checks: a JSON value that
//! breaks a rule is refused with the constructor's message, derived state is recomputed, and a
//! valid map round-trips equal.
use asmc_constraints::{FunnelMap, LogisticBox};
use nalgebra::Vector2;
use serde_json::json;

#[test]
fn logistic_box_is_validated_and_its_derived_state_recomputed() {
    let (d1, d2) = (Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11));
    let b = LogisticBox::new(d1, d2).unwrap();
    let text = serde_json::to_string(&b).unwrap();
    assert_eq!(
        serde_json::from_str::<LogisticBox<f64, 2>>(&text).unwrap(),
        b
    );
    // Only the corners are stored: Lambda and zeta0 cannot be made inconsistent.
    let v = serde_json::to_value(b).unwrap();
    assert_eq!(
        v,
        json!({ "delta1": [-0.38, -0.47], "delta2": [0.40, 0.11] })
    );
    let injected = json!({
        "delta1": [-0.38, -0.47], "delta2": [0.40, 0.11],
        "lambda": [1.0, 1.0], "zeta0": [0.0, 0.0]
    });
    let back: LogisticBox<f64, 2> = serde_json::from_value(injected).unwrap();
    assert_eq!(back.lambda(), b.lambda());
    // A box that does not contain the origin is refused with the constructor's message.
    let expected = LogisticBox::new(Vector2::new(0.1, -0.47), d2).unwrap_err();
    let err = serde_json::from_value::<LogisticBox<f64, 2>>(
        json!({ "delta1": [0.1, -0.47], "delta2": [0.40, 0.11] }),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains(&expected.to_string()), "{err}");
    assert!(err.contains("delta1[0]"), "{err}");
}

#[test]
fn funnel_map_is_validated() {
    let f = FunnelMap::from_box(
        Vector2::new(-0.38, -0.47),
        Vector2::new(0.40, 0.11),
        1.0,
        0.1,
        0.2,
    )
    .unwrap();
    let text = serde_json::to_string(&f).unwrap();
    assert_eq!(serde_json::from_str::<FunnelMap<f64, 2>>(&text).unwrap(), f);
    let mut v = serde_json::to_value(f).unwrap();
    v["rho_inf"] = json!(2.0);
    let expected = FunnelMap::new(f.lower_scale(), f.upper_scale(), 1.0, 2.0, 0.2).unwrap_err();
    let err = serde_json::from_value::<FunnelMap<f64, 2>>(v)
        .unwrap_err()
        .to_string();
    assert!(err.contains(&expected.to_string()), "{err}");
}

#[test]
fn channel_funnel_deserialises_through_its_constructor() {
    use asmc_constraints::{BarrierForm, ChannelFunnel};
    let f = ChannelFunnel::new(
        nalgebra::Vector2::new(1.0, 0.5),
        nalgebra::Vector2::new(0.1, 0.05),
        nalgebra::Vector2::new(1.0, 2.0),
        BarrierForm::Half,
    )
    .unwrap();
    let text = serde_json::to_string(&f).unwrap();
    assert_eq!(
        serde_json::from_str::<ChannelFunnel<f64, 2>>(&text).unwrap(),
        f,
        "{text}"
    );
    // The form defaults to PLASMC's full barrier.
    let full: ChannelFunnel<f64, 2> =
        serde_json::from_str(r#"{"p0": [1.0, 0.5], "p_inf": [0.1, 0.05], "gamma": [1.0, 2.0]}"#)
            .unwrap();
    assert_eq!(full.form(), BarrierForm::Full);
    let err = serde_json::from_str::<ChannelFunnel<f64, 2>>(
        r#"{"p0": [1.0, 0.5], "p_inf": [0.1, 0.0], "gamma": [1.0, 2.0]}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("p_inf[1]"), "{err}");
}
