//! The logistic box (4)-(6): round trip, Jacobian against finite differences (also near the
//! walls), the image of the origin, rejection of bad boxes and of states on or outside.

use asmc_constraints::{ConstraintMap, IdentityMap, LogisticBox};
use asmc_core::ControlError;
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

fn paper_box() -> LogisticBox<f64, 2> {
    LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap()
}

fn boxes() -> impl Strategy<Value = (Vector3<f64>, Vector3<f64>)> {
    (
        prop::array::uniform3(0.01f64..10.0),
        prop::array::uniform3(0.01f64..10.0),
    )
        .prop_map(|(a, b)| (-Vector3::from(a), Vector3::from(b)))
}

proptest! {
    #[test]
    fn round_trip_x_zeta_x((d1, d2) in boxes(), s in prop::array::uniform3(1e-6f64..1.0 - 1e-6)) {
        let m = LogisticBox::new(d1, d2).unwrap();
        let x = d1 + (d2 - d1).component_mul(&Vector3::from(s));
        let z = m.to_unconstrained(&x, 0.0).unwrap();
        let back = m.to_constrained(&z, 0.0);
        for k in 0..3 {
            prop_assert!((back[k] - x[k]).abs() <= 1e-12 * (d2[k] - d1[k]), "k={} x={} back={}", k, x[k], back[k]);
        }
    }

    #[test]
    fn round_trip_zeta_x_zeta((d1, d2) in boxes(), z in prop::array::uniform3(-30f64..30.0)) {
        let m = LogisticBox::new(d1, d2).unwrap();
        let z = Vector3::from(z);
        let x = m.to_constrained(&z, 0.0);
        let back = m.to_unconstrained(&x, 0.0).unwrap();
        // Accuracy of zeta degrades like e^{|z|} ulp(x)/Lambda; |z| <= 30 is well inside f64.
        for k in 0..3 {
            let tol = 1e-14 * z[k].abs().exp() * 4.0 + 1e-9;
            prop_assert!((back[k] - z[k]).abs() <= tol, "k={} z={} back={}", k, z[k], back[k]);
        }
    }

    #[test]
    fn jacobian_matches_central_differences((d1, d2) in boxes(), z in prop::array::uniform3(-25f64..25.0)) {
        let m = LogisticBox::new(d1, d2).unwrap();
        let z = Vector3::from(z);
        let j = m.jacobian(&z, 0.0);
        for k in 0..3 {
            let h = 1e-5;
            let mut zp = z;
            zp[k] += h;
            let mut zm = z;
            zm[k] -= h;
            let fd = (m.to_constrained(&zp, 0.0)[k] - m.to_constrained(&zm, 0.0)[k]) / (2.0 * h);
            // Near the walls the derivative is tiny and x is close to a wall: compare with an
            // absolute floor set by the rounding of x (ulp(|delta|) / h).
            let floor = 4.0 * f64::EPSILON * (d1[k].abs() + d2[k].abs()) / h;
            prop_assert!((fd - j[k]).abs() <= 1e-6 * j[k].abs() + floor, "k={} fd={} j={}", k, fd, j[k]);
        }
    }

    #[test]
    fn uncertainty_gain_times_jacobian_is_lambda((d1, d2) in boxes(), z in prop::array::uniform3(-40f64..40.0)) {
        // g = Psi_zeta^{-1} and J = Lambda Psi_zeta, so g .* J = Lambda (6).
        let m = LogisticBox::new(d1, d2).unwrap();
        let z = Vector3::from(z);
        let gj = m.uncertainty_gain(&z, 0.0).component_mul(&m.jacobian(&z, 0.0));
        for k in 0..3 {
            prop_assert!((gj[k] - (d2[k] - d1[k])).abs() <= 1e-12 * (d2[k] - d1[k]));
        }
    }

    #[test]
    fn jacobian_and_gain_together_equal_each_alone((d1, d2) in boxes(), z in prop::array::uniform3(-40f64..40.0)) {
        let m = LogisticBox::new(d1, d2).unwrap();
        let z = Vector3::from(z);
        let (j, g) = m.jacobian_and_gain(&z, 0.0);
        prop_assert_eq!(j, m.jacobian(&z, 0.0));
        prop_assert_eq!(g, m.uncertainty_gain(&z, 0.0));
    }

    #[test]
    fn one_logarithm_equals_the_difference_of_two((d1, d2) in boxes(), s in prop::array::uniform3(0.0f64..1.0), ulps in 1u32..8) {
        // (5) as ln(lo / hi) against ln(lo) - ln(hi), inside and a few ulps from a wall, where
        // the difference of two logarithms is kept.
        let m = LogisticBox::new(d1, d2).unwrap();
        let mut x = d1 + (d2 - d1).component_mul(&Vector3::from(s));
        let near = f64::EPSILON * f64::from(ulps);
        x[0] = d1[0] + near * d1[0].abs();
        x[1] = d2[1] - near * d2[1].abs();
        let Ok(z) = m.to_unconstrained(&x, 0.0) else { return Ok(()); };
        for k in 0..3 {
            let two = (x[k] - d1[k]).ln() - (d2[k] - x[k]).ln();
            prop_assert!((z[k] - two).abs() <= 4.0 * f64::EPSILON * (1.0 + two.abs()), "k={} {} vs {}", k, z[k], two);
        }
    }

    #[test]
    fn states_on_or_outside_are_errors((d1, d2) in boxes(), k in 0usize..3, beyond in 0f64..5.0, upper in any::<bool>()) {
        let m = LogisticBox::new(d1, d2).unwrap();
        let mut x = (d1 + d2) * 0.5;
        x[k] = if upper { d2[k] + beyond } else { d1[k] - beyond };
        match m.to_unconstrained(&x, 1.5) {
            Err(ControlError::OutsideConstraint { t, component, .. }) => {
                prop_assert_eq!(component, k);
                prop_assert_eq!(t, 1.5);
            }
            other => prop_assert!(false, "expected OutsideConstraint, got {:?}", other),
        }
    }
}

#[test]
fn origin_maps_to_zeta0() {
    let m = paper_box();
    let z = m.to_unconstrained(&Vector2::zeros(), 0.0).unwrap();
    assert!((z - m.origin(0.0)).norm() < 1e-15);
    assert!((m.origin(0.0)[0] - (0.38f64 / 0.40).ln()).abs() < 1e-15);
    assert!((m.origin(0.0)[1] - (0.47f64 / 0.11).ln()).abs() < 1e-15);
}

#[test]
fn near_the_walls_round_trip_and_stay_inside() {
    let m = paper_box();
    for &gap in &[1e-3, 1e-8, 1e-12, 1e-15] {
        for x in [
            Vector2::new(0.40 - gap, 0.11 - gap),
            Vector2::new(-0.38 + gap, -0.47 + gap),
        ] {
            let z = m.to_unconstrained(&x, 0.0).unwrap();
            assert!(z.iter().all(|v| v.is_finite()));
            let back = m.to_constrained(&z, 0.0);
            assert!(m.contains(&back, 0.0), "gap {gap}: {back} left the box");
            assert!(
                (back - x).amax() <= 4.0 * f64::EPSILON,
                "gap {gap}: {x} -> {back}"
            );
        }
    }
    // One ulp below the upper wall still maps to a finite, large zeta.
    let x = Vector2::new(f64::from_bits(0.40f64.to_bits() - 1), 0.0);
    let z = m.to_unconstrained(&x, 0.0).unwrap()[0];
    assert!(z.is_finite() && z > 30.0, "{z}");
}

#[test]
fn walls_and_nan_are_rejected() {
    let m = paper_box();
    assert!(m.to_unconstrained(&Vector2::new(0.40, 0.0), 0.0).is_err());
    assert!(m.to_unconstrained(&Vector2::new(-0.38, 0.0), 0.0).is_err());
    assert!(m
        .to_unconstrained(&Vector2::new(f64::NAN, 0.0), 0.0)
        .is_err());
}

#[test]
fn boxes_not_containing_the_origin_are_rejected_by_name() {
    let cases = [
        (
            Vector2::new(0.0, -0.47),
            Vector2::new(0.40, 0.11),
            "delta1[0]",
        ),
        (
            Vector2::new(-0.38, 0.2),
            Vector2::new(0.40, 0.11),
            "delta1[1]",
        ),
        (
            Vector2::new(-0.38, -0.47),
            Vector2::new(-0.1, 0.11),
            "delta2[0]",
        ),
        (
            Vector2::new(-0.38, -0.47),
            Vector2::new(0.40, 0.0),
            "delta2[1]",
        ),
        (
            Vector2::new(f64::NAN, -0.47),
            Vector2::new(0.40, 0.11),
            "delta1[0]",
        ),
    ];
    for (d1, d2, name) in cases {
        let e = LogisticBox::new(d1, d2).unwrap_err();
        assert_eq!(e.name, name);
        assert!(e.allowed.contains("origin"), "{e}");
    }
}

#[test]
fn f32_box_works() {
    let m =
        LogisticBox::<f32, 2>::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap();
    let x = Vector2::new(0.3f32, -0.2);
    let back = m.to_constrained(&m.to_unconstrained(&x, 0.0).unwrap(), 0.0);
    assert!((back - x).amax() < 1e-6);
}

#[test]
fn identity_map_is_the_identity() {
    let x = Vector2::new(3.0, -7.0);
    let m = IdentityMap;
    assert_eq!(
        ConstraintMap::<f64, 2>::to_unconstrained(&m, &x, 0.0).unwrap(),
        x
    );
    assert_eq!(
        ConstraintMap::<f64, 2>::jacobian(&m, &x, 0.0),
        Vector2::repeat(1.0)
    );
    assert_eq!(ConstraintMap::<f64, 2>::origin(&m, 0.0), Vector2::zeros());
}

#[test]
fn bounds_report_the_enforced_box() {
    let m = paper_box();
    assert_eq!(
        m.bounds(3.0),
        Some((Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)))
    );
    assert_eq!(ConstraintMap::<f64, 2>::bounds(&IdentityMap, 0.0), None);
}
