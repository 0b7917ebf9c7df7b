//! The generic perturbed plant (1).

use asmc_core::sim::{integrate, Integrator, StepStats};
use asmc_core::{Plant, StateSpace};
use asmc_plants::{OpenBox, PerturbedPlant, PerturbedState};
use nalgebra::{Matrix2, Vector2};

#[test]
fn closed_form_scalar_like_response() {
    // x' = -x + beta Phi u with beta = 0.5, Phi = 2 I, u constant: x -> u exponentially.
    let plant = PerturbedPlant::new(
        |x: &Vector2<f64>, _t: f64| -x,
        |_x: &Vector2<f64>, _t: f64| 0.5,
        |_x: &Vector2<f64>| Matrix2::identity() * 2.0,
    );
    assert!(plant.memoryless_input());
    let u = Vector2::new(1.0, -2.0);
    let s = plant.apply_command(0.0, &PerturbedState::new(Vector2::zeros()), &u);
    let m = Integrator::Dopri5 {
        rtol: 1e-11,
        atol: 1e-13,
        max_step: 0.1,
    };
    let (mut h, mut st) = (0.0, StepStats::default());
    let end = integrate(
        &m,
        0.0,
        2.0,
        s,
        &mut h,
        &mut st,
        |t, s| Ok::<_, ()>(plant.derivative(t, s)),
        |_, _| Ok(false),
    )
    .unwrap();
    let want = u * (1.0 - (-2.0f64).exp());
    assert!((end.x - want).amax() < 1e-9);
    assert_eq!(end.u, u);
    assert_eq!(plant.output(2.0, &end).unwrap(), end.x);
}

#[test]
fn state_dependent_gain_and_time_varying_drift() {
    let plant = PerturbedPlant::new(
        |x: &Vector2<f64>, t: f64| Vector2::new(t.cos(), x[0]),
        |x: &Vector2<f64>, t: f64| 1.0 + 0.5 * (x[1] * t).sin(),
        |x: &Vector2<f64>| Matrix2::new(1.0, x[0], 0.0, 1.0),
    );
    let s = plant.apply_command(
        0.0,
        &PerturbedState::new(Vector2::new(0.3, 0.7)),
        &Vector2::new(1.0, 2.0),
    );
    let t = 1.3;
    let d = plant.derivative(t, &s);
    let beta = 1.0 + 0.5 * (0.7f64 * t).sin();
    let want = Vector2::new(t.cos(), 0.3) + beta * Vector2::new(1.0 + 0.3 * 2.0, 2.0);
    assert!((d.x - want).amax() < 1e-15);
    assert_eq!(plant.alpha(&s.x, t), Vector2::new(t.cos(), 0.3));
    assert_eq!(plant.beta(&s.x, t), beta);
    assert_eq!(plant.phi(&s.x), Matrix2::new(1.0, 0.3, 0.0, 1.0));
    // The latched command is discrete: integrators carry it, error norms ignore it.
    let n = s.axpy(
        0.1,
        &PerturbedState {
            x: d.x,
            u: Vector2::new(5.0, 5.0),
        },
    );
    assert_eq!(n.u, s.u);
    let mut acc = (0.0, 0);
    s.accumulate_error(&n, &s, 1.0, 0.0, &mut acc);
    assert_eq!(acc.1, 2);
}

#[test]
fn output_box_loses_the_output_outside() {
    let b = OpenBox::new(Vector2::new(-1.0, -1.0), Vector2::new(1.0, 0.5)).unwrap();
    let plant = PerturbedPlant::new(
        |_x: &Vector2<f64>, _t: f64| Vector2::new(1.0, 0.0),
        |_x: &Vector2<f64>, _t: f64| 1.0,
        |_x: &Vector2<f64>| Matrix2::identity(),
    )
    .with_output_box(b);
    assert_eq!(plant.output_box(), Some(&b));
    assert!(plant
        .output(0.0, &PerturbedState::new(Vector2::new(0.99, 0.0)))
        .is_ok());
    for x in [
        Vector2::new(1.0, 0.0),
        Vector2::new(0.0, 0.5),
        Vector2::new(-1.5, 0.0),
        Vector2::new(f64::NAN, 0.0),
    ] {
        assert!(plant.output(0.0, &PerturbedState::new(x)).is_err(), "{x:?}");
    }
    assert_eq!(
        OpenBox::new(Vector2::new(f64::NAN, 0.0), Vector2::new(1.0, 1.0))
            .unwrap_err()
            .name,
        "lower[0]"
    );
    assert_eq!(
        OpenBox::new(Vector2::new(0.0, 0.0), Vector2::new(1.0, -1.0))
            .unwrap_err()
            .name,
        "upper[1]"
    );
}

#[test]
fn works_in_f32_and_other_dimensions() {
    let plant = PerturbedPlant::new(
        |x: &nalgebra::Vector3<f32>, _t: f32| x * -1.0,
        |_x: &nalgebra::Vector3<f32>, _t: f32| 1.0f32,
        |_x: &nalgebra::Vector3<f32>| nalgebra::Matrix3::identity(),
    );
    let s = plant.apply_command(
        0.0,
        &PerturbedState::new(nalgebra::Vector3::new(1.0, 2.0, 3.0)),
        &nalgebra::Vector3::zeros(),
    );
    let d = plant.derivative(0.0, &s);
    assert_eq!(d.x, nalgebra::Vector3::new(-1.0, -2.0, -3.0));
}
