//! The committed tuning reports (docs/tuning/, written by scripts/tune-table.sh) read back
//! through the checked types, and the README's prose claims about them hold: the box margin's
//! slack is 0.074 in every assessment (it never binds), and the paper's gains break the tuning
//! command limit on the tuning seeds in exactly the rows the README names.

use asmc_tune::{Status, TuneReport};
use std::path::Path;

fn reports() -> Vec<(String, TuneReport)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/tuning");
    let mut out = Vec::new();
    for law in ["9", "21"] {
        for scenario in ["constant", "varying"] {
            for actuator in ["lag", "gain"] {
                let name = format!("law{law}-{scenario}-{actuator}");
                let text = std::fs::read_to_string(dir.join(&name).join("report.json")).unwrap();
                let r: TuneReport = serde_json::from_str(&text)
                    .unwrap_or_else(|e| panic!("{name}/report.json: {e}"));
                out.push((name, r));
            }
        }
    }
    out
}

#[test]
fn the_box_margin_slack_is_0_074_everywhere() {
    for (name, r) in reports() {
        for a in [
            &r.tuning.paper,
            &r.tuning.result,
            &r.validation.paper,
            &r.validation.result,
        ] {
            assert!(
                (a.box_margin_slack - 0.074).abs() < 5e-4,
                "{name}: {}",
                a.box_margin_slack
            );
        }
    }
}

#[test]
fn the_papers_gains_break_the_tuning_command_limit_where_the_readme_says() {
    let broken: Vec<String> = reports()
        .into_iter()
        .filter(|(_, r)| !r.tuning.paper.feasible)
        .map(|(name, r)| {
            assert!(r
                .tuning
                .paper
                .violations
                .iter()
                .all(|v| v.contains("|b_cmd|")));
            name
        })
        .collect();
    assert_eq!(
        broken,
        [
            "law9-varying-gain",
            "law21-constant-gain",
            "law21-varying-gain"
        ]
    );
}

#[test]
fn no_row_is_tuned_unless_feasible_on_the_tuning_seeds_and_certified() {
    for (name, r) in reports() {
        let certified = r.certification.iter().all(|c| c.result.is_certified());
        let expected = if !r.tuning.result.feasible {
            Status::Infeasible
        } else if !certified {
            Status::NotCertified
        } else {
            Status::Tuned
        };
        assert_eq!(r.status, expected, "{name}");
    }
    let (_, r) = &reports()[7];
    assert_eq!(r.status, Status::Infeasible);
}

/// "On held-out seeds three tuned results exceed it by a hair (0.212 against 0.21)"; every
/// tuned result is certified.
#[test]
fn three_tuned_results_exceed_the_limit_on_held_out_seeds_by_a_hair() {
    let over: Vec<String> = reports()
        .into_iter()
        .filter(|(name, r)| {
            if r.status == Status::Tuned {
                assert!(
                    r.certification.iter().all(|c| c.result.is_certified()),
                    "{name}"
                );
            }
            r.status == Status::Tuned && !r.validation.result.feasible
        })
        .map(|(name, r)| {
            let slack = r.validation.result.command_slack[0];
            assert!((-0.0025..0.0).contains(&slack), "{name}: {slack}");
            name
        })
        .collect();
    assert_eq!(
        over,
        [
            "law9-constant-gain",
            "law9-varying-gain",
            "law21-constant-gain"
        ]
    );
}

/// "The paper's own gains are not certified for (9) varying and (21) constant and varying with
/// the `gain` actuator (the command bound, at a leader 10 to 20 % faster) and for (21) varying
/// with `lag` (the pre-flight, at 15 %)".
#[test]
fn the_papers_gains_fail_the_attack_where_the_readme_says() {
    let mut failed = Vec::new();
    for (name, r) in reports() {
        for c in &r.paper_certification {
            if let asmc_tune::Certification::NotCertified { counterexample, .. } = &c.result {
                let (param, speed) = &counterexample.params[0];
                assert_eq!(param, "leader speed factor");
                assert!((1.10..=1.20).contains(speed), "{name}: {speed}");
                let expected = if name.ends_with("lag") {
                    "pre-flight"
                } else {
                    "|b_cmd| reached"
                };
                assert!(counterexample.violated.contains(expected), "{name}");
                failed.push(name.clone());
            }
        }
    }
    assert_eq!(
        failed,
        [
            "law9-varying-gain",
            "law21-constant-gain",
            "law21-varying-lag",
            "law21-varying-gain"
        ]
    );
}

/// The README's figures for the peaks of `|b_cmd|` above the tuning limit 0.21: the paper's
/// gains on the tuning and the held-out seeds, and (21) varying `gain`'s infeasible result, as
/// the reports (and the table) print them.
#[test]
fn the_readme_command_peaks_are_the_reports() {
    let peak = |violations: &[String]| -> f64 {
        let v = violations.iter().find(|v| v.contains("|b_cmd|")).unwrap();
        v.split_whitespace().nth(2).unwrap().parse().unwrap()
    };
    let close = |x: f64, readme: f64| (x - readme).abs() < 1e-9;
    for (name, r) in reports() {
        let (paper_tuning, paper_held) = match name.as_str() {
            "law21-constant-gain" => (0.2281, 0.2299),
            "law9-varying-gain" => (0.2114, 0.2143),
            "law21-varying-gain" => (0.2465, 0.2675),
            _ => continue,
        };
        assert!(
            close(peak(&r.tuning.paper.violations), paper_tuning),
            "{name}"
        );
        assert!(
            close(peak(&r.validation.paper.violations), paper_held),
            "{name}"
        );
        if name == "law21-varying-gain" {
            assert!(close(peak(&r.tuning.result.violations), 0.2141), "{name}");
        }
    }
}

/// Each committed report.md is exactly what `TuneReport::markdown` makes of its report.json,
/// so the two cannot drift apart. `ASMC_BLESS_REPORTS=1` rewrites the Markdown from the JSON
/// (after a change of the rendering only; a change of the results is regenerated with
/// scripts/tune-table.sh).
#[test]
fn each_committed_markdown_report_renders_its_json() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/tuning");
    let bless = std::env::var_os("ASMC_BLESS_REPORTS").is_some();
    for (name, r) in reports() {
        let path = dir.join(&name).join("report.md");
        let expected = r.markdown();
        if bless {
            std::fs::write(&path, &expected).unwrap();
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text == expected,
            "{name}/report.md is not the rendering of its report.json"
        );
    }
}
