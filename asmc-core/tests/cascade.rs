//! The cascade (issue 15, item 5): the reference-rate methods (the filtered difference's
//! stated lag, exact on quadratics) and the composition (the wiring, and a double integrator
//! driven to rest by a position loop commanding a funnel-constrained velocity loop).

mod common;
use asmc_constraints::{ChannelFunnel, IdentityMap, LogisticBox};
use asmc_core::{
    leakage_law, AnalyticRate, Cascade, DifferenceFilter, ExternalDrift, FeedbackController,
    FnModel, LeakageLawParams, Model, ReferenceRate,
};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(common::case_count(256)))]

    /// On a quadratic reference the filtered difference is the true rate `lag` earlier, once
    /// its window is full: `rate(t_k) = r_dot(t_k - lag)`.
    #[test]
    fn the_filtered_difference_lags_by_its_stated_lag(
        a in -2.0f64..2.0, b in -2.0f64..2.0, c in -2.0f64..2.0,
        w in (0.01f64..1.0, 0.01f64..1.0, 0.01f64..1.0), dt in 1e-3f64..0.1,
    ) {
        let sum = w.0 + w.1 + w.2;
        let f = DifferenceFilter::new([w.0 / sum, w.1 / sum, w.2 / sum]).unwrap();
        let r = |t: f64| Vector2::new(a + b * t + c * t * t, -a + c * t - b * t * t);
        let r_dot = |t: f64| Vector2::new(b + 2.0 * c * t, c - 2.0 * b * t);
        let mut st = ReferenceRate::<f64, 2>::initial_state(&f, 0.0, &r(0.0));
        let lag = f.lag(dt);
        for k in 1..10 {
            let t = k as f64 * dt;
            let (rate, next) = f.rate(t, &r(t), &st, dt);
            st = next;
            if k >= 3 {
                let expect = r_dot(t - lag);
                prop_assert!((rate - expect).amax() <= 1e-9 * expect.amax().max(1.0),
                    "k {k}: {rate} vs {expect}");
            }
        }
    }
}

#[test]
fn smooth4_is_plasmcs_filter() {
    let f = DifferenceFilter::<f64, 4>::smooth4();
    assert_eq!(f.weights(), [0.4, 0.3, 0.2, 0.1]);
    assert!((f.lag(0.02) - 0.03).abs() < 1e-15);
    // The first sample's difference is zero, as the lab's code starts its buffer.
    let s = ReferenceRate::<f64, 1>::initial_state(&f, 0.0, &nalgebra::Vector1::new(3.0));
    let (rate, s) = f.rate(0.0, &nalgebra::Vector1::new(3.0), &s, 0.02);
    assert_eq!(rate[0], 0.0);
    // One step of 0.02 in r: a raw difference of 1, weighted 0.4.
    let (rate, _) = f.rate(0.02, &nalgebra::Vector1::new(3.02), &s, 0.02);
    assert!((rate[0] - 0.4).abs() < 1e-12);
    assert_eq!(
        DifferenceFilter::<f64, 0>::new([]).unwrap_err().name(),
        "weights"
    );
}

fn identity2() -> impl Model<f64, 2> + Copy {
    FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |_x: &Vector2<f64>| 0.0,
        1.0,
    )
    .unwrap()
}

fn identity3() -> impl Model<f64, 3> + Copy {
    FnModel::new(
        |_x: &Vector3<f64>| Matrix3::identity(),
        |_x: &Vector3<f64>| 0.0,
        1.0,
    )
    .unwrap()
}

fn strong(gamma: f64) -> LeakageLawParams<f64, 2> {
    let mut p = LeakageLawParams::paper();
    p.gamma = Matrix2::identity() * gamma;
    p
}

/// A cascade step is the outer step, the link, the rate and the inner step at `y_i - r` with
/// the external drift `d - r_dot`, for an outer loop of another dimension than the inner.
#[test]
fn a_step_is_the_outer_step_the_link_the_rate_and_the_inner_step() {
    let outer = leakage_law(
        identity2(),
        LogisticBox::new(Vector2::repeat(-1.0), Vector2::repeat(1.0)).unwrap(),
        &strong(1.0),
    )
    .unwrap();
    let mut p3 = LeakageLawParams::<f64, 3>::paper();
    p3.gamma = Matrix3::identity() * 5.0;
    p3.omega = Vector3::repeat(0.2);
    let funnel = ChannelFunnel::log_barrier(
        Vector3::repeat(2.0),
        Vector3::repeat(0.5),
        Vector3::repeat(0.5),
    )
    .unwrap();
    let inner = leakage_law(identity3(), funnel, &p3).unwrap();
    let link = |_t: f64, u: &Vector2<f64>, y: &Vector3<f64>| Vector3::new(u[0], u[1], 0.1 * y[2]);
    let filter = DifferenceFilter::<f64, 4>::smooth4();
    let cascade = Cascade::new(outer, inner, link, filter);
    let (yo, yi, d, dt) = (
        Vector2::new(0.3, -0.2),
        Vector3::new(0.1, 0.0, -0.2),
        Vector3::new(0.05, 0.0, -0.1),
        0.01,
    );
    let mut s = cascade.initial_state(0.0, &yo, &yi).unwrap();
    for k in 0..20 {
        let t = k as f64 * dt;
        let yo = yo * (1.0 - 0.01 * k as f64);
        let step = cascade.step(t, &yo, &yi, &d, &s, dt).unwrap();
        // By hand.
        let (eo, no) = outer.step(t, &yo, &s.outer, dt).unwrap();
        let r = link(t, &eo.u, &yi);
        let (r_dot, nr) = filter.rate(t, &r, &s.rate, dt);
        let (ei, ni) = inner
            .step_with_drift(t, &(yi - r), &s.inner, &(d - r_dot), dt)
            .unwrap();
        assert_eq!(step.outer, eo);
        assert_eq!((step.reference, step.reference_rate), (r, r_dot));
        assert_eq!(step.inner, ei);
        assert_eq!(
            (step.next.outer, step.next.inner, step.next.rate),
            (no, ni, nr)
        );
        s = step.next;
    }
}

/// A double integrator `p' = v`, `v' = u + w(t)` (an unknown bounded `w`): a position loop over
/// a box commands a velocity; the velocity loop tracks it inside a shrinking funnel on the
/// tracking error, with the reference's rate fed forward. The position comes to rest near 0
/// and the tracking error ends inside the funnel's final width, with either rate method.
#[test]
fn a_position_loop_commanding_a_velocity_loop_brings_a_double_integrator_to_rest() {
    let outer = leakage_law(
        identity2(),
        LogisticBox::new(Vector2::repeat(-2.0), Vector2::repeat(2.0)).unwrap(),
        &strong(1.0),
    )
    .unwrap();
    let funnel = ChannelFunnel::log_barrier(
        Vector2::repeat(3.0),
        Vector2::repeat(0.2),
        Vector2::repeat(1.0),
    )
    .unwrap();
    let inner = leakage_law(identity2(), funnel, &strong(10.0)).unwrap();
    let link = |_t: f64, u: &Vector2<f64>, _y: &Vector2<f64>| *u;
    let dt = 1e-3;
    let run = |rate_filtered: bool| {
        let (mut p, mut v) = (Vector2::new(1.2, -0.8), Vector2::zeros());
        let mut worst_margin = f64::INFINITY;
        let mut last_err = Vector2::zeros();
        macro_rules! go {
            ($cascade:expr) => {{
                let cascade = $cascade;
                let mut s = cascade.initial_state(0.0, &p, &v).unwrap();
                for k in 0..15_000 {
                    let t = k as f64 * dt;
                    let st = cascade.step(t, &p, &v, &Vector2::zeros(), &s, dt).unwrap();
                    let w = Vector2::new(0.3 * (2.0 * t).sin(), -0.2 * (1.3 * t).cos());
                    let e = v - st.reference;
                    worst_margin = worst_margin.min((funnel.p(t) - e.abs()).min());
                    last_err = e;
                    p += v * dt;
                    v += (st.inner.u + w) * dt;
                    s = st.next;
                }
            }};
        }
        if rate_filtered {
            go!(Cascade::new(
                outer,
                inner,
                link,
                DifferenceFilter::<f64, 4>::smooth4()
            ));
        } else {
            // The outer law's rate is not known in closed form here: AnalyticRate with zero
            // is the quasi-static choice (no feed-forward), for comparison.
            go!(Cascade::new(
                outer,
                inner,
                link,
                AnalyticRate::new(|_t: f64| Vector2::zeros())
            ));
        }
        (p, worst_margin, last_err)
    };
    for filtered in [true, false] {
        let (p, margin, err) = run(filtered);
        assert!(p.amax() < 0.05, "filtered {filtered}: p = {p}");
        assert!(
            margin > 0.0,
            "filtered {filtered}: left the funnel ({margin})"
        );
        assert!(
            err.amax() < 0.2,
            "filtered {filtered}: tracking error {err}"
        );
    }
}

/// With the reference's exact rate, the inner loop's tracking error obeys the closed loop of
/// the plain inner law at `r = 0`: for the plant `v' = u`, `e = v - r` has
/// `e' = u - r_dot`, and `u - r_dot` is the plain law's command at `e` (the cancellation of
/// `-r_dot` as an external known drift, with its sign).
#[test]
fn with_the_exact_rate_the_tracking_error_has_the_plain_closed_loop() {
    let outer = leakage_law(identity2(), IdentityMap, &strong(1.0)).unwrap();
    let inner = leakage_law(identity2(), IdentityMap, &strong(3.0)).unwrap();
    // A reference that is a known function of time (the outer command ignored).
    let r = |t: f64| Vector2::new(t.sin(), 0.5 * (2.0 * t).cos());
    let r_dot = |t: f64| Vector2::new(t.cos(), -(2.0 * t).sin());
    let cascade = Cascade::new(
        outer,
        inner,
        move |t: f64, _u: &Vector2<f64>, _y: &Vector2<f64>| r(t),
        AnalyticRate::new(r_dot),
    );
    let mut s = cascade
        .initial_state(0.0, &Vector2::zeros(), &Vector2::new(0.4, -0.3))
        .unwrap();
    for k in 0..200 {
        let t = 0.05 * k as f64;
        let v = Vector2::new(0.4 * (0.3 * t).cos(), -0.3 + 0.01 * t);
        let st = cascade
            .step(t, &Vector2::zeros(), &v, &Vector2::zeros(), &s, 0.05)
            .unwrap();
        let plain = inner
            .evaluate_sampled(t, &(v - r(t)), &s.inner, 0.05)
            .unwrap();
        let d = st.inner.u - r_dot(t) - plain.u;
        assert!(d.amax() < 1e-12, "t = {t}: {d}");
        assert_eq!(st.inner.derivative, plain.derivative);
        s = st.next;
    }
}
