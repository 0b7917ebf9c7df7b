//! The logistic box's `to_unconstrained_with_jacobian_and_gain`, which forms the Jacobian and
//! `g` of (6) from the distances to the walls (`J = lo hi / Lambda`, `g = Lambda / J`, no
//! `exp`): the same `zeta` and the same refusals as `to_unconstrained`, and the same diagonals
//! as the exp form `jacobian_and_gain(zeta)`, in f64 and f32, over random boxes and states
//! including states within 1e-300 of a wall (f64; `|zeta|` up to ~700) and inside, and against
//! an f64 evaluation of `lo hi / Lambda` for f32.

use asmc_constraints::LogisticBox;
use asmc_core::real::{c, to_f64};
use asmc_core::{ConstraintMap, Real};
use nalgebra::Vector3;
use proptest::prelude::*;

/// A box and a state in it: channel 0 a relative `u` from its lower wall, channel 1 from its
/// upper wall, channel 2 a fraction `s` of the way across. `near_exp` is the decimal exponent
/// of the near walls' magnitude (down to 1e-290 in f64, so `x` is within 1e-300 of a wall).
#[derive(Debug, Clone, Copy)]
struct Case {
    near_exp: [f64; 2],
    far: [f64; 2],
    u_exp: [f64; 2],
    walls2: [f64; 2],
    s: f64,
}

fn cases(min_exp: f64, max_u_exp: f64) -> impl Strategy<Value = Case> {
    (
        prop::array::uniform2(min_exp..1.0),
        prop::array::uniform2(0.01f64..10.0),
        prop::array::uniform2(0.0..max_u_exp),
        prop::array::uniform2(0.01f64..10.0),
        0.001f64..0.999,
    )
        .prop_map(|(near_exp, far, u_exp, walls2, s)| Case {
            near_exp,
            far,
            u_exp,
            walls2,
            s,
        })
}

/// The box and the state of a case in `T`, or `None` when rounding put the state on a wall.
#[allow(clippy::type_complexity)]
fn build<T: Real>(k: &Case) -> Option<(LogisticBox<T, 3>, Vector3<T>)> {
    let near = |i: usize| c::<T>(10f64.powf(k.near_exp[i]));
    let u = |i: usize| c::<T>(10f64.powf(-k.u_exp[i]));
    let d1 = Vector3::new(-near(0), -c::<T>(k.far[1]), -c::<T>(k.walls2[0]));
    let d2 = Vector3::new(c::<T>(k.far[0]), near(1), c::<T>(k.walls2[1]));
    let one = T::one();
    let x = Vector3::new(
        d1[0] * (one - u(0)),
        d2[1] * (one - u(1)),
        d1[2] + (d2[2] - d1[2]) * c::<T>(k.s),
    );
    let m = LogisticBox::new(d1, d2).ok()?;
    m.contains(&x, T::zero()).then_some((m, x))
}

/// The largest `|a - b| / (eps (1 + |zeta|) |b|)` over the channels of both diagonals, of the
/// gap form `a` against the exp form `b`; also checks `zeta` against `to_unconstrained`.
fn against_exp_form<T: Real>(m: &LogisticBox<T, 3>, x: &Vector3<T>) -> Result<f64, TestCaseError> {
    let (zeta, jac, g) = m
        .to_unconstrained_with_jacobian_and_gain(x, T::zero())
        .unwrap();
    prop_assert_eq!(zeta, m.to_unconstrained(x, T::zero()).unwrap());
    let (jac_e, g_e) = m.jacobian_and_gain(&zeta, T::zero());
    let eps = to_f64(T::default_epsilon());
    let mut worst = 0.0f64;
    for k in 0..3 {
        let scale = eps * (1.0 + to_f64(zeta[k]).abs());
        for (a, b) in [(jac[k], jac_e[k]), (g[k], g_e[k])] {
            let (a, b) = (to_f64(a), to_f64(b));
            prop_assert!(
                a > 0.0 && a.is_finite() && b > 0.0 && b.is_finite(),
                "{} {}",
                a,
                b
            );
            worst = worst.max((a - b).abs() / (scale * b));
        }
        // (6): J g = Lambda, to rounding.
        let lambda = to_f64(m.lambda()[k]);
        let jg = to_f64(jac[k]) * to_f64(g[k]);
        prop_assert!(
            (jg - lambda).abs() <= 2.0 * eps * lambda,
            "k={} J g={} Lambda={}",
            k,
            jg,
            lambda
        );
    }
    Ok(worst)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn f64_gap_form_agrees_with_the_exp_form(k in cases(-290.0, 15.0)) {
        let Some((m, x)) = build::<f64>(&k) else { return Ok(()); };
        // The exp form carries zeta's rounding, a relative |zeta| eps through e^{-|zeta|}:
        // a few ulps of (1 + |zeta|).
        let worst = against_exp_form(&m, &x)?;
        prop_assert!(worst <= 4.0, "{} ulps of (1 + |zeta|) at {:?}", worst, k);
    }

    #[test]
    fn f32_gap_form_agrees_with_the_exp_form(k in cases(-30.0, 6.0)) {
        let Some((m, x)) = build::<f32>(&k) else { return Ok(()); };
        let worst = against_exp_form(&m, &x)?;
        prop_assert!(worst <= 4.0, "{} ulps of (1 + |zeta|) at {:?}", worst, k);
    }

    #[test]
    fn f32_gap_form_is_within_a_few_ulps_of_lo_hi_over_lambda(k in cases(-30.0, 6.0)) {
        // The gap form in f32 against J = lo hi / Lambda and g = Lambda^2 / (lo hi) in f64 from
        // the same f32 distances (exact to f32 precision): a few f32 ulps, however close to a
        // wall (the exp form cannot promise that: see above).
        let Some((m, x)) = build::<f32>(&k) else { return Ok(()); };
        let (_, jac, g) = m.to_unconstrained_with_jacobian_and_gain(&x, 0.0).unwrap();
        for i in 0..3 {
            let lo = f64::from(x[i] - m.delta1()[i]);
            let hi = f64::from(m.delta2()[i] - x[i]);
            let lambda = f64::from(m.lambda()[i]);
            let (jr, gr) = (lo * hi / lambda, lambda * lambda / (lo * hi));
            let eps = f64::from(f32::EPSILON);
            prop_assert!((f64::from(jac[i]) - jr).abs() <= 2.0 * eps * jr, "J {} vs {}", jac[i], jr);
            prop_assert!((f64::from(g[i]) - gr).abs() <= 3.0 * eps * gr, "g {} vs {}", g[i], gr);
        }
    }

    #[test]
    fn refuses_what_to_unconstrained_refuses(k in cases(-290.0, 15.0), wall in 0usize..3, beyond in 0.0f64..2.0) {
        // A state on or beyond a wall: the same error from both calls.
        let Some((m, mut x)) = build::<f64>(&k) else { return Ok(()); };
        x[wall] = m.delta1()[wall] - beyond * m.lambda()[wall];
        let a = m.to_unconstrained_with_jacobian_and_gain(&x, 0.0).unwrap_err();
        prop_assert_eq!(a, m.to_unconstrained(&x, 0.0).unwrap_err());
        // NaN != NaN: compared as printed.
        x[wall] = f64::NAN;
        let b = m.to_unconstrained_with_jacobian_and_gain(&x, 0.0).unwrap_err();
        prop_assert_eq!(format!("{b:?}"), format!("{:?}", m.to_unconstrained(&x, 0.0).unwrap_err()));
    }
}

#[test]
fn the_near_walls_reach_1e_300_and_zeta_700() {
    // The f64 strategy's extreme: a wall at 1e-290 and x a relative 1e-15 from it.
    let k = Case {
        near_exp: [-290.0, -290.0],
        far: [10.0, 10.0],
        u_exp: [14.9, 14.9],
        walls2: [1.0, 1.0],
        s: 0.5,
    };
    let (m, x) = build::<f64>(&k).unwrap();
    assert!(x[0] - m.delta1()[0] < 1e-300 && m.delta2()[1] - x[1] < 1e-300);
    let (zeta, _, _) = m.to_unconstrained_with_jacobian_and_gain(&x, 0.0).unwrap();
    assert!(zeta[0] < -690.0 && zeta[1] > 690.0, "{zeta}");
    assert!(against_exp_form(&m, &x).unwrap() <= 4.0);
}
