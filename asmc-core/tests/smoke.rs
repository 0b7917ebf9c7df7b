mod common;
use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::sim::{run_continuous, run_sampled, ContinuousConfig, Recorder, SampledConfig};
use asmc_core::{leakage_law, FnModel, LeakageLawParams, PerfectSensor};
use nalgebra::{Matrix2, Vector2};

#[test]
fn law9_sampled_and_continuous_run() {
    let model = FnModel::new(
        |_x: &Vector2<f64>| Matrix2::identity(),
        |_x: &Vector2<f64>| 0.0,
        0.5,
    )
    .unwrap();
    let bx = LogisticBox::new(Vector2::new(-1.0, -1.0), Vector2::new(1.0, 1.0)).unwrap();
    let mut p = LeakageLawParams::<f64, 2>::paper();
    p.gamma = Matrix2::identity() * 1.0;
    p.rho = 1.0;
    p.eta = 1.0;
    let law = leakage_law(&model, bx, &p).unwrap();
    let plant = common::TestPlant {
        amp: 0.2,
        beta_min: 0.5,
    };
    let x0 = (Vector2::new(0.5, -0.6), Vector2::zeros());
    let mut rec = Recorder::default();
    let out = run_sampled(
        &plant,
        &law,
        &mut PerfectSensor,
        &mut rec,
        x0,
        &SampledConfig::new(20.0, 100.0),
    )
    .unwrap();
    println!("{out:?} last {:?}", rec.rows.last().unwrap().x);
    let mut rec2 = Recorder::default();
    let out2 = run_continuous(
        &plant,
        &law,
        &mut rec2,
        x0,
        &ContinuousConfig::new(20.0, 0.01),
    )
    .unwrap();
    println!("{out2:?} last {:?}", rec2.rows.last().unwrap().x);
    let l19 = leakage_law(&model, IdentityMap, &p).unwrap();
    let out3 = run_sampled(
        &plant,
        &l19,
        &mut PerfectSensor,
        &mut (),
        x0,
        &SampledConfig::new(20.0, 100.0),
    )
    .unwrap();
    println!("{out3:?}");
}
