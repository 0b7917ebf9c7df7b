//! The frame codec: round trips, every single-bit flip detected, typed errors, the CRC vector.

use asmc_link::frame::encode_unchecked;
use asmc_link::{crc32, DecodeError, EncodeError, Frame, Kind, MAX_FRAME_LEN, MAX_VALUES};
use proptest::prelude::*;

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![
        Just(Kind::Measurement),
        Just(Kind::Command),
        Just(Kind::ControllerError),
        Just(Kind::Stop),
    ]
}

fn frame() -> impl Strategy<Value = Frame> {
    (
        kind(),
        any::<u32>(),
        any::<u64>(),
        -1e9..1e9f64,
        prop::collection::vec(
            prop::num::f64::NORMAL | prop::num::f64::ZERO,
            0..=MAX_VALUES,
        ),
    )
        .prop_map(|(k, s, q, t, v)| Frame::new(k, s, q, t, &v).expect("finite values"))
}

proptest! {
    #[test]
    fn round_trip(f in frame()) {
        let mut buf = [0u8; MAX_FRAME_LEN];
        let n = f.encode(&mut buf);
        prop_assert_eq!(n, f.len());
        let g = Frame::decode(&buf[..n]).unwrap();
        prop_assert_eq!(g, f);
        // Bit for bit, signed zeros included.
        for (a, b) in g.values().iter().zip(f.values()) {
            prop_assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn every_single_bit_flip_is_detected(f in frame(), bit in any::<prop::sample::Index>()) {
        let mut buf = [0u8; MAX_FRAME_LEN];
        let n = f.encode(&mut buf);
        let b = bit.index(8 * n);
        buf[b / 8] ^= 1 << (b % 8);
        prop_assert!(Frame::decode(&buf[..n]).is_err(), "bit {} not detected", b);
    }

    #[test]
    fn truncated_or_extended_frames_are_refused(f in frame(), cut in 1usize..8) {
        let mut buf = [0u8; MAX_FRAME_LEN + 8];
        let mut exact = [0u8; MAX_FRAME_LEN];
        let n = f.encode(&mut exact);
        buf[..n].copy_from_slice(&exact[..n]);
        prop_assert!(Frame::decode(&buf[..n - cut.min(n)]).is_err());
        prop_assert!(Frame::decode(&buf[..n + cut]).is_err());
    }
}

#[test]
fn every_bit_of_sample_frames_is_covered() {
    for f in [
        Frame::new(Kind::Measurement, 1, 0, 0.0, &[0.1, -0.2]).unwrap(),
        Frame::new(Kind::Command, u32::MAX, u64::MAX, 119.9, &[1.0; MAX_VALUES]).unwrap(),
        Frame::new(Kind::Stop, 7, 3, 0.0, &[]).unwrap(),
    ] {
        let mut buf = [0u8; MAX_FRAME_LEN];
        let n = f.encode(&mut buf);
        for b in 0..8 * n {
            let mut c = buf;
            c[b / 8] ^= 1 << (b % 8);
            assert!(Frame::decode(&c[..n]).is_err(), "{f:?}: bit {b}");
        }
    }
}

#[test]
fn crc32_matches_the_standard_vector() {
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    assert_eq!(
        crc32(b"The quick brown fox jumps over the lazy dog"),
        0x414F_A339
    );
}

#[test]
fn decode_errors_name_what_is_wrong() {
    let f = Frame::new(Kind::Measurement, 1, 2, 0.5, &[0.1, 0.2]).unwrap();
    let mut buf = [0u8; MAX_FRAME_LEN];
    let n = f.encode(&mut buf);
    assert_eq!(
        Frame::decode(&buf[..10]),
        Err(DecodeError::TooShort { len: 10 })
    );
    let mut c = buf;
    c[0] = b'X';
    assert!(matches!(
        Frame::decode(&c[..n]),
        Err(DecodeError::BadMagic { .. })
    ));
    let mut c = buf;
    c[4] = 2;
    assert_eq!(
        Frame::decode(&c[..n]),
        Err(DecodeError::BadVersion { found: 2 })
    );
    let mut c = buf;
    c[6] = 3;
    assert!(matches!(
        Frame::decode(&c[..n]),
        Err(DecodeError::BadLength { count: 3, .. })
    ));
    let mut c = buf;
    c[30] ^= 0x10;
    let e = Frame::decode(&c[..n]).unwrap_err();
    assert!(matches!(e, DecodeError::Checksum { .. }), "{e}");
    assert!(e.to_string().contains("checksum"), "{e}");
    // NaN with a valid checksum: refused as non-finite, naming the value.
    let n = encode_unchecked(Kind::Measurement, 1, 2, 0.5, &[0.1, f64::NAN], &mut buf);
    assert!(matches!(
        Frame::decode(&buf[..n]),
        Err(DecodeError::NonFinite { index: Some(1), .. })
    ));
    let n = encode_unchecked(Kind::Measurement, 1, 2, f64::INFINITY, &[0.1], &mut buf);
    assert!(matches!(
        Frame::decode(&buf[..n]),
        Err(DecodeError::NonFinite { index: None, .. })
    ));
}

#[test]
fn encode_refuses_what_a_frame_cannot_carry() {
    assert_eq!(
        Frame::new(Kind::Command, 0, 0, 0.0, &[0.0; MAX_VALUES + 1]),
        Err(EncodeError::TooManyValues {
            count: MAX_VALUES + 1
        })
    );
    assert!(matches!(
        Frame::new(Kind::Command, 0, 0, 0.0, &[1.0, f64::NEG_INFINITY]),
        Err(EncodeError::NonFinite { index: Some(1), .. })
    ));
    assert!(matches!(
        Frame::new(Kind::Command, 0, 0, f64::NAN, &[]),
        Err(EncodeError::NonFinite { index: None, .. })
    ));
}

#[test]
fn controller_errors_survive_the_wire() {
    use asmc_core::ControlError;
    use asmc_link::{decode_control_error, encode_control_error};
    for e in [
        ControlError::OutsideConstraint {
            t: 1.5,
            component: 1,
            value: 0.2,
            lower: -0.1,
            upper: 0.11,
        },
        ControlError::SingularRegressor {
            t: 2.0,
            det: 0.0,
            rcond: 0.0,
            rcond_min: 1e-12,
        },
        ControlError::NonFinite {
            t: 3.0,
            what: "controller state",
        },
        ControlError::BarrierExceeded {
            t: 24.0,
            channel: 0,
            norm_e: 0.5,
            limit: 0.4,
        },
    ] {
        assert_eq!(decode_control_error(&encode_control_error(&e)), Some(e));
    }
    assert_eq!(decode_control_error(&[9.0, 0.0, 0.0, 0.0, 0.0, 0.0]), None);
}

/// The errors asmc-core's controllers actually return (not hand-made values: if a text in
/// asmc-core changes, the link's tables must follow, or this test fails) survive the wire.
#[test]
fn core_refusals_survive_the_wire_as_they_are() {
    use asmc_constraints::IdentityMap;
    use asmc_core::{leakage_law, ControlError, FeedbackController, FnModel, LeakageLawParams};
    use asmc_link::{decode_control_error, encode_control_error, GAIN_LAW_UNNAMED};
    use nalgebra::{Matrix2, Vector2};
    let model = FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |x: &Vector2<f64>| x.norm(),
        0.5,
    )
    .unwrap();
    let law = leakage_law(model, IdentityMap, &LeakageLawParams::paper()).unwrap();
    let x = Vector2::new(0.1, -0.2);
    let s0 = law.initial_state(0.0, &x).unwrap();
    let mut seen = Vec::new();
    // dt = 0: refused by the first rule.
    seen.push(law.step(0.0, &x, &s0, 0.0).unwrap_err());
    // A step far longer than check_step allows.
    seen.push(law.step(0.0, &x, &s0, 1e6).unwrap_err());
    // A negative adaptive gain.
    let mut bad = s0;
    bad.gain = -1.0;
    seen.push(law.step(0.0, &x, &bad, 1e-3).unwrap_err());
    assert!(matches!(seen[0], ControlError::StepRefused { rule, .. } if rule == "finite and > 0"));
    assert!(
        matches!(seen[1], ControlError::StepRefused { rule, .. } if rule.contains("check_step"))
    );
    assert!(matches!(seen[2], ControlError::InadmissibleState { .. }));
    for e in seen {
        assert_eq!(
            decode_control_error(&encode_control_error(&e)),
            Some(e),
            "{e}"
        );
    }
    // A user's gain-law error: its numbers travel, its texts cannot.
    let user = ControlError::GainLaw {
        t: 4.0,
        law: "my law",
        condition: "rate too high",
        value: 3.0,
        limit: 2.0,
    };
    assert_eq!(
        decode_control_error(&encode_control_error(&user)),
        Some(ControlError::GainLaw {
            t: 4.0,
            law: GAIN_LAW_UNNAMED.0,
            condition: GAIN_LAW_UNNAMED.1,
            value: 3.0,
            limit: 2.0,
        })
    );
}

/// The errors of the parts added for the lab's PLASMC (per-channel gain, external known drift,
/// a model's known drift) and the controller's own finite checks survive the wire as they are.
#[test]
fn new_parts_refusals_survive_the_wire_as_they_are() {
    use asmc_constraints::ChannelFunnel;
    use asmc_core::{
        ControlError, Controller, ControllerParams, ExternalDrift, FeedbackController, FnModel,
        InputScaling, PerChannelLeakageGain, PerChannelSaturation, PiSurface, WithKnownDrift,
    };
    use asmc_link::{decode_control_error, encode_control_error};
    use nalgebra::{Matrix3, Vector3};
    let funnel = ChannelFunnel::log_barrier(
        Vector3::new(1.0, 0.8, 0.6),
        Vector3::new(0.1, 0.2, 0.05),
        Vector3::new(0.5, 1.0, 2.0),
    )
    .unwrap();
    let build = |drift_scale: f64| {
        let model = WithKnownDrift::new(
            FnModel::new(
                |_x: &Vector3<f64>| -Matrix3::identity(),
                |_x: &Vector3<f64>| 0.0,
                1.0,
            )
            .unwrap(),
            move |x: &Vector3<f64>, _t: f64| x * drift_scale,
        );
        Controller::builder(model, funnel)
            .surface(PiSurface::new(Vector3::new(0.5, 0.7, 0.9), 1.0).unwrap())
            .gain(
                PerChannelLeakageGain::new(
                    Vector3::new(1.0, 2.0, 0.5),
                    Vector3::new(0.1, 0.05, 0.2),
                    Vector3::repeat(0.5),
                )
                .unwrap(),
            )
            .switching(PerChannelSaturation::new(Vector3::new(0.1, 0.2, 0.3)).unwrap())
            .params(ControllerParams::new().with_scaling(InputScaling::Unit))
            .build()
            .unwrap()
    };
    let law = build(0.3);
    let x = Vector3::new(0.1, -0.1, 0.05);
    let s0 = law.initial_state(0.0, &x).unwrap();
    let mut seen = Vec::new();
    let mut negative = s0;
    negative.gain[1] = -0.5;
    seen.push(law.evaluate(0.0, &x, &negative).unwrap_err());
    seen.push(
        law.step_with_drift(0.0, &x, &s0, &Vector3::zeros(), 0.0)
            .unwrap_err(),
    );
    seen.push(
        law.evaluate_with_drift(0.0, &x, &s0, &Vector3::new(0.0, f64::NAN, 0.0), 0.01)
            .unwrap_err(),
    );
    seen.push(build(f64::INFINITY).evaluate(0.0, &x, &s0).unwrap_err());
    seen.push(
        law.evaluate(0.0, &Vector3::new(f64::NAN, 0.0, 0.0), &s0)
            .unwrap_err(),
    );
    assert!(
        matches!(seen[0], ControlError::InadmissibleState { what, .. } if what == "adaptive gain Kbar_k"),
        "{}",
        seen[0]
    );
    assert!(
        matches!(seen[1], ControlError::StepRefused { .. }),
        "{}",
        seen[1]
    );
    for (e, what) in seen[2..].iter().zip([
        "external known drift",
        "model known drift a_k(x,t)",
        "measurement x",
    ]) {
        assert!(
            matches!(e, ControlError::NonFinite { what: w, .. } if *w == what),
            "{e}"
        );
    }
    for e in seen {
        assert_eq!(
            decode_control_error(&encode_control_error(&e)),
            Some(e),
            "{e}"
        );
    }
}
