mod common;
use asmc_constraints::IdentityMap;
use asmc_core::sim::{
    run_continuous, run_sampled, ContinuousConfig, Recorder, SampledConfig, Stop,
};
use asmc_core::{leakage_law, PerfectSensor};
use nalgebra::Vector2;

#[test]
fn law9_sampled_and_continuous_run() {
    let model = common::identity_model();
    let p = common::fast_params();
    let law = leakage_law(&model, common::square_box(1.0), &p).unwrap();
    let plant = common::test_plant();
    let x0 = (Vector2::new(0.5, -0.6), Vector2::zeros());
    let mut rec = Recorder::default();
    let out = run_sampled(
        &plant,
        &law,
        &mut PerfectSensor,
        &mut rec,
        x0,
        &SampledConfig::new(20.0, 100.0).unwrap(),
    )
    .unwrap();
    assert_eq!(out.stop, Stop::Completed);
    assert_eq!(rec.rows.len(), 2001);
    let last = rec.rows.last().unwrap().x;
    // From |x| = 0.78 the error settles near 0.015 under a 0.2 perturbation (measured 0.0142).
    assert!(last.norm() < 0.03, "sampled: {last}");
    let mut rec2 = Recorder::default();
    let out2 = run_continuous(
        &plant,
        &law,
        &mut rec2,
        x0,
        &ContinuousConfig::new(20.0, 0.01).unwrap(),
    )
    .unwrap();
    assert_eq!(out2.stop, Stop::Completed);
    let last2 = rec2.rows.last().unwrap().x;
    // 100 Hz forward Euler against the continuous loop: first order in 1/fs (measured 7e-5;
    // asserted within 3x of that).
    println!("sampled vs continuous: {:.3e}", (last - last2).norm());
    assert!(
        (last - last2).norm() < 2e-4,
        "sampled {last} vs continuous {last2}"
    );
    let l19 = leakage_law(&model, IdentityMap, &p).unwrap();
    let out3 = run_sampled(
        &plant,
        &l19,
        &mut PerfectSensor,
        &mut (),
        x0,
        &SampledConfig::new(20.0, 100.0).unwrap(),
    )
    .unwrap();
    // The identity map has no walls: (19) runs the whole horizon on this mild plant too.
    assert_eq!(out3.stop, Stop::Completed);
    assert_eq!(out3.samples, 2001);
}
