//! The visual-servoing application (`asmc ibvs`): a verification over random initial poses for
//! laws (9) and (21), the counterexamples outside the tested range, the figure's SVG and the
//! subcommand's JSON report.
//!
//! **Claim checked** (known depth, static target, camera noise on, 30 Hz, 10 s): from every
//! initial pose within `|dx|, |dy| <= 0.03` m, `|dz| <= 0.1` m, `|rx|, |ry| <= 0.05` rad,
//! `|rz| <= 0.2` rad of the desired one, the run completes with every feature strictly
//! inside the image box at every sample and after every integrator step (the box monitor), and
//! `max_k |s_k - s*_k| <= 0.005` from some sample at or before 9 s to the end.
//!
//! **What is not true**: on the wider range (0.05 m, 0.2 m, 0.1 rad, 0.4 rad) some poses fail
//! (see `counterexamples_outside_the_tested_range`). The camera's path in pose space passes
//! near the singular cylinder of three points, where `Phi^{-1}` is huge; Theorems 1 and 2
//! assume `Phi(x)` invertible where the controller runs, and for this plant `Phi` depends on
//! the pose, not on `x` alone, so the assumption cannot be checked on the image box. The
//! controller stops there with `SingularRegressor` (`rcond < 1e-4`) or, above that threshold,
//! the commanded twist (up to ~160 m/s at 30 Hz) throws a feature out of the box within one
//! sample: the sampled loop, not the continuous-time theorem, is what fails.

use asmc_examples::ibvs::{simulate_ibvs, DepthChoice, IbvsLaw, IbvsSpec, CONVERGENCE_BOUND};
use asmc_examples::ibvs_plots::{ibvs_figure_svg, write_ibvs_figure, IBVS_PANEL_TITLES};
use asmc_plants::ibvs::IbvsPlant;
use proptest::prelude::*;
use std::process::Command;

/// The time by which the error bound must be reached (s).
const CONVERGED_BY: f64 = 9.0;

fn cases() -> u32 {
    std::env::var("ASMC_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24)
}

fn spec(law: IbvsLaw, offset: [f64; 6], seed: u64) -> IbvsSpec {
    IbvsSpec {
        initial_offset: offset,
        seed,
        ..IbvsSpec::standard(law)
    }
}

/// `v > 0` (false for NaN).
fn positive(v: f64) -> bool {
    v > 0.0
}

/// Runs `law` from `offset`; `None` when the plant refuses the initial pose (a feature outside
/// the image box or a singular configuration at `t = 0`: `IbvsPlant::new`'s typed error). Any
/// other error of the run is a failure, not a skipped case.
fn check(law: IbvsLaw, offset: [f64; 6], seed: u64) -> Option<Result<(), String>> {
    let spec = spec(law, offset, seed);
    IbvsPlant::new(spec.params()).ok()?;
    let run = match simulate_ibvs(&spec) {
        Ok(run) => run,
        Err(e) => return Some(Err(format!("law ({}) from {offset:?}: {e}", law.name()))),
    };
    let r = &run.report;
    let fail = |what: &str| {
        Err(format!(
            "law ({}) from {offset:?}: {what}; {r:?}",
            law.name()
        ))
    };
    if r.stop_reason != "completed" {
        return Some(fail("did not complete"));
    }
    if !positive(r.min_box_margin) || run.trace.iter().any(|row| !positive(row.margin)) {
        return Some(fail("a feature left the image box"));
    }
    match r.convergence_time_s {
        Some(t) if t <= CONVERGED_BY => {}
        _ => return Some(fail("not converged by 9 s")),
    }
    if r.final_feature_error.is_nan() || r.final_feature_error > CONVERGENCE_BOUND {
        return Some(fail("final error above the bound"));
    }
    Some(Ok(()))
}

fn offsets() -> impl Strategy<Value = [f64; 6]> {
    (
        -0.03..0.03f64,
        -0.03..0.03f64,
        -0.1..0.1f64,
        -0.05..0.05f64,
        -0.05..0.05f64,
        -0.2..0.2f64,
    )
        .prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn law9_keeps_the_box_and_converges_from_random_poses(offset in offsets(), seed in 0u64..1000) {
        if let Some(res) = check(IbvsLaw::Law9, offset, seed) {
            prop_assert!(res.is_ok(), "{}", res.unwrap_err());
        }
    }

    #[test]
    fn law21_keeps_the_box_and_converges_from_random_poses(offset in offsets(), seed in 0u64..1000) {
        if let Some(res) = check(IbvsLaw::Law21, offset, seed) {
            prop_assert!(res.is_ok(), "{}", res.unwrap_err());
        }
    }
}

#[test]
fn counterexamples_outside_the_tested_range() {
    // Law (9): the twist reaches ~160 m/s near the singular cylinder (rcond just above 1e-4)
    // and a feature leaves the image within the third sample.
    let off9 = [
        0.0419050063359806,
        -0.02226847899239607,
        0.12903053656370522,
        0.09956639841926473,
        0.0023126839959173085,
        -0.31785295219379217,
    ];
    let r = simulate_ibvs(&spec(IbvsLaw::Law9, off9, 1)).unwrap().report;
    assert_eq!(r.stop_reason, "output_lost", "{r:?}");
    assert!(r.peak_linear_speed > 10.0, "{r:?}");
    // Law (21): Phi becomes singular on the way; the controller refuses it with a typed
    // error instead of commanding an unbounded twist.
    // So close to the singular set, the outcome depends on the fourth digit of the pose: the
    // same pose rounded to four digits completes (slowly, with a 11 m/s peak).
    let off21 = [
        -0.01747461100594745,
        0.03954701032886426,
        -0.18253741108179555,
        -0.09916904259223831,
        0.03019767793631034,
        -0.3006294368716921,
    ];
    let r = simulate_ibvs(&spec(IbvsLaw::Law21, off21, 1))
        .unwrap()
        .report;
    assert_eq!(r.stop_reason, "singular_regressor", "{r:?}");
    let rounded = off21.map(|v| (v * 1e4f64).round() / 1e4);
    let r = simulate_ibvs(&spec(IbvsLaw::Law21, rounded, 1))
        .unwrap()
        .report;
    assert_eq!(r.stop_reason, "completed", "{r:?}");
    assert!(r.peak_linear_speed > 5.0, "{r:?}");
}

#[test]
fn the_standard_runs_report_what_the_readme_says() {
    for law in [IbvsLaw::Law9, IbvsLaw::Law21] {
        let r = simulate_ibvs(&IbvsSpec::standard(law)).unwrap().report;
        assert_eq!(r.stop_reason, "completed");
        assert!(r.convergence_time_s.unwrap() <= 7.0, "{r:?}");
        assert!(r.min_box_margin > 0.1, "{r:?}");
        assert!(r.peak_linear_speed < 0.5, "{r:?}");
        assert!(
            (r.min_input_gain.unwrap() - 1.0).abs() < 1e-9,
            "known depth: G = I"
        );
        // Z = Z*: the input matrix is not positive definite along the way (outside the
        // theorems), yet from this pose the run converges.
        let mut s = IbvsSpec::standard(law);
        s.depth = DepthChoice::Desired;
        let r = simulate_ibvs(&s).unwrap().report;
        assert_eq!(r.stop_reason, "completed");
        assert!(r.min_input_gain.unwrap() < 0.0, "{r:?}");
        assert!(r.convergence_time_s.is_some(), "{r:?}");
    }
}

/// A minimal well-formedness check: every element opened is closed in order, comments and
/// the XML declaration aside.
fn well_formed(svg: &str) -> Result<(), String> {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        if rest.starts_with("<!--") {
            let end = rest.find("-->").ok_or("unterminated comment")?;
            rest = &rest[end + 3..];
            continue;
        }
        let end = rest.find('>').ok_or("unterminated tag")?;
        let tag = &rest[1..end];
        rest = &rest[end + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().ok_or(format!("</{name}> closes nothing"))?;
            if open != name.trim() {
                return Err(format!("<{open}> closed by </{name}>"));
            }
        } else if !tag.ends_with('/') {
            let name = tag.split_whitespace().next().unwrap_or("").to_string();
            stack.push(name);
        }
    }
    if stack.is_empty() {
        Ok(())
    } else {
        Err(format!("unclosed: {stack:?}"))
    }
}

#[test]
fn the_figure_is_a_well_formed_svg_with_every_panel() {
    let run = simulate_ibvs(&IbvsSpec::standard(IbvsLaw::Law9)).unwrap();
    let svg = ibvs_figure_svg(&run).unwrap();
    assert!(svg.trim_start().starts_with("<svg") || svg.trim_start().starts_with("<?xml"));
    assert!(svg.trim_end().ends_with("</svg>"));
    well_formed(&svg).unwrap();
    for t in IBVS_PANEL_TITLES {
        assert!(svg.contains(t), "missing `{t}`");
    }
    // Three feature paths in the image and six series in each time panel, plus the path.
    assert!(svg.matches("<polyline").count() >= 3 + 2 + 6 + 6);
    let dir = std::env::temp_dir().join(format!("asmc-ibvs-plots-{}", std::process::id()));
    let path = write_ibvs_figure(&run, &dir).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), svg);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(well_formed("<svg><g></svg>").is_err());
}

#[test]
fn the_subcommand_prints_a_json_report_and_refuses_bad_options() {
    let bin = env!("CARGO_BIN_EXE_asmc");
    let out = Command::new(bin)
        .args(["ibvs", "--law", "21", "--t-end", "2", "--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "stop_reason",
        "convergence_time_s",
        "final_feature_error",
        "min_box_margin",
        "peak_linear_speed",
        "peak_angular_speed",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["spec"]["law"], "21");
    let out = Command::new(bin)
        .args(["ibvs", "--initial", "0,0,1.5,0,0,0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("initial pose"));
    let out = Command::new(bin)
        .args(["ibvs", "--target-velocity", "1,2"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
