//! The README's "where it does not land" claims of PLASMC, pinned on the program's JSON: from
//! `--initial=-3,1,-6` the centroid error leaves the visibility funnel (566 clamped samples,
//! ratio 7.1) and the run ends on the acceleration bound 0.22 m from the pad (the clamp policy's
//! path in a real run); at `--fs 50` and `--fs 30`, gains unchanged, it ends on the acceleration
//! bound 0.20 m and 0.55 m from the pad; low starts far out leave the visibility funnel too.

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

/// Low starts far out are outside the landing property's range (it held 4-7 m up within 2.5 m
/// as first stated, until a draw at `(-2.37, 0, -4)` with the pad at rest failed): the
/// centroid error leaves the visibility funnel, the flow funnel still holds (ratio below 1, no
/// flow clamp) and the run ends on the acceleration bound short of the pad. A sweep of 1,125
/// starts (x, y in {0, +-1, +-1.5, +-2, +-2.5} x {0, +-1, +-2.5}, 4-7 m up, five pad velocities
/// in {-0.5, 0, 0.5}^2) found 118 such runs: 4 m up from starts 2.5 m out, or 2 m out in x with
/// the pad moving away in x; 4.5 and 5 m up only 2.5 m out in x with the pad moving away; none
/// 6 or 7 m up.
#[test]
fn low_starts_far_out_leave_the_visibility_funnel() {
    for (initial, pad, clamps, ratio, distance) in [
        (
            "--initial=-2.373267300039782,0,-4",
            "0,0,0",
            524,
            5.5045,
            0.1310,
        ),
        ("--initial=0,2.5,-4", "0.5,-0.5,0", 421, 4.4329, 0.1252),
        ("--initial=-2.5,0,-5", "0.5,0.5,0", 555, 6.6461, 0.1532),
    ] {
        let velocity = format!("--target-velocity={pad}");
        let r = landing(&[initial, &velocity]);
        assert_eq!(r["stop"], "acceleration_bound", "{initial}: {r}");
        assert_eq!(r["landing_time_s"], Value::Null);
        assert_eq!(r["visibility_clamps"], clamps, "{initial}: {r}");
        assert_eq!(r["flow_clamps"], 0);
        assert!(num(&r, "flow_funnel_max") < 1.0, "{initial}: {r}");
        assert!(
            (num(&r, "visibility_funnel_max") - ratio).abs() < 1e-3,
            "{initial}: {r}"
        );
        assert!(
            (num(&r, "final_distance_m") - distance).abs() < 1e-3,
            "{initial}: {r}"
        );
    }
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
