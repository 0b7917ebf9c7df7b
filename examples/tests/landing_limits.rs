//! The README's "where it does not land" claims of PLASMC, pinned on the program's JSON: from
//! `--initial=-3,1,-6` the centroid error leaves the visibility funnel (566 clamped samples,
//! ratio 7.1) and the run ends on the acceleration bound 0.22 m from the pad (the clamp policy's
//! path in a real run); at `--fs 50` and `--fs 30`, gains unchanged, it ends on the acceleration
//! bound 0.20 m and 0.55 m from the pad.

use serde_json::Value;
use std::process::Command;

fn landing(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_asmc"))
        .arg("landing")
        .args(args)
        .args(["--format", "json", "--quiet"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key}: {v}"))
}

#[test]
fn a_far_start_leaves_the_visibility_funnel_and_ends_on_the_acceleration_bound() {
    let r = landing(&["--initial=-3,1,-6"]);
    assert_eq!(r["stop"], "acceleration_bound", "{r}");
    assert_eq!(r["landing_time_s"], Value::Null);
    assert_eq!(r["visibility_clamps"], 566);
    assert_eq!(r["flow_clamps"], 0);
    assert!(
        (num(&r, "visibility_funnel_max") - 7.05).abs() < 0.01,
        "{r}"
    );
    assert!((num(&r, "final_distance_m") - 0.222).abs() < 1e-3, "{r}");
}

#[test]
fn slower_rates_end_on_the_acceleration_bound_short_of_the_pad() {
    for (fs, distance) in [("50", 0.205), ("30", 0.547)] {
        let r = landing(&["--fs", fs]);
        assert_eq!(r["stop"], "acceleration_bound", "{fs} Hz: {r}");
        assert_eq!(r["landing_time_s"], Value::Null);
        assert!(
            (num(&r, "final_distance_m") - distance).abs() < 1e-3,
            "{fs} Hz: {r}"
        );
    }
    // The lab's 100 Hz lands (the comparison's run).
    assert_eq!(landing(&[])["stop"], "landed");
}
