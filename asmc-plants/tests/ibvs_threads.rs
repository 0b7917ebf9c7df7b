//! The visual-servoing plant and its known-depth model can run on a worker thread (a
//! campaign's), and the depth feed they share still carries the output's depths there.

use asmc_core::Plant;
use asmc_plants::ibvs::{IbvsModel, IbvsParams, IbvsPlant};
use nalgebra::Vector3;

fn assert_send<S: Send>(_: &S) {}

#[test]
fn plant_and_model_run_on_another_thread() {
    // A target moving along the optical axis, so the depths at t = 0.5 differ from the
    // feed's initial ones and the worker's write is visible.
    let params = IbvsParams::<f64>::standard().with_target_velocity(Vector3::new(0.0, 0.0, 0.2));
    let plant = IbvsPlant::new(params).unwrap();
    let model = IbvsModel::known_depth(&plant);
    assert_send(&plant);
    assert_send(&model);
    let feed = plant.depth_feed();
    let initial = feed.get();
    let s0 = plant.initial_state();
    let expected = {
        // The depths the output publishes, computed on this thread from a separate plant.
        let other = IbvsPlant::new(params).unwrap();
        other.output(0.5, &s0).unwrap();
        other.depth_feed().get()
    };
    let depths = std::thread::spawn(move || {
        plant.output(0.5, &s0).unwrap();
        drop(model);
        plant.depth_feed().get()
    })
    .join()
    .unwrap();
    assert_eq!(depths, expected);
    // The clone kept here shares the cell the worker wrote.
    assert_eq!(feed.get(), expected);
    assert!(expected.iter().all(|z| *z > 0.0));
    assert!(
        (expected - initial).norm() > 0.05,
        "{expected} vs {initial}"
    );
}
