//! Validated plant parts deserialise through their constructors: a JSON value that breaks a
//! rule is refused with the constructor's message, and a valid one round-trips equal.

use asmc_plants::{FormationModel, OpenBox};
use nalgebra::Vector2;

#[test]
fn open_box_json_goes_through_its_checks() {
    let b = OpenBox::new(Vector2::new(-1.0, -0.5), Vector2::new(1.0, 2.0)).unwrap();
    let json = serde_json::to_string(&b).unwrap();
    assert_eq!(serde_json::from_str::<OpenBox<f64, 2>>(&json).unwrap(), b);
    let inverted = r#"{"lower":[1.0,0.0],"upper":[0.5,1.0]}"#;
    let err = serde_json::from_str::<OpenBox<f64, 2>>(inverted).unwrap_err();
    let want = OpenBox::new(Vector2::new(1.0, 0.0), Vector2::new(0.5, 1.0))
        .unwrap_err()
        .to_string();
    assert!(err.to_string().contains(&want), "{err} / {want}");
}

#[test]
fn formation_model_json_goes_through_its_checks() {
    let m = FormationModel::<f64>::paper();
    let json = serde_json::to_string(&m).unwrap();
    assert_eq!(
        serde_json::from_str::<FormationModel<f64>>(&json).unwrap(),
        m
    );
    let bad = r#"{"z_i":0.25,"pi_d":[-0.016,0.17],"beta_lo":0.0}"#;
    let err = serde_json::from_str::<FormationModel<f64>>(bad).unwrap_err();
    let want = FormationModel::new(0.25, Vector2::new(-0.016, 0.17), 0.0)
        .unwrap_err()
        .to_string();
    assert!(err.to_string().contains(&want), "{err} / {want}");
    let flat = r#"{"z_i":-1.0,"pi_d":[0.0,0.17],"beta_lo":0.5}"#;
    assert!(serde_json::from_str::<FormationModel<f64>>(flat).is_err());
}
