//! `asmc tune` and its formation side (`examples/src/tune.rs`): the objective is Table 1's
//! measures (the same numbers as `asmc table1` for the paper's gains and the same seeds), the
//! report is the same byte for byte on one and two threads, the held-out seeds are disjoint
//! from the tuning seeds, the gains file it writes is taken by `asmc run --gains-file` and
//! `asmc table1 --gains-file`, a planted too-aggressive design is not certified (and no gains
//! file is written for an uncertified result), and bad options are refused with status 2,
//! naming the option. Tiny budgets: the README's table comes from scripts/tune-table.sh.

use asmc_examples::cli::{TuneArgs, TuneLawArg};
use asmc_examples::scenario::{GainsFile, ScenarioFile};
use asmc_examples::tune::{
    cases, gain_space, measure_run, neighbourhood, tuned_design, FormationAttack,
    FormationEvaluator,
};
use asmc_plants::formation::ActuatorMode;
use asmc_tune::{assess, certify, measure_all, thread_pool, Certification, ObjectiveSpec};
use clap::Parser;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn asmc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_asmc"))
        .args(args)
        .output()
        .expect("the asmc binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("asmc-tune-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn paper_gains(law: TuneLawArg) -> Vec<(String, f64)> {
    let space = gain_space(&tuned_design(law), 10.0).unwrap();
    space.named(&space.paper())
}

/// For the paper's gains, the objective's RMSE and efforts are the means `asmc table1` reports
/// over the same seeds, for both laws and both actuators.
#[test]
fn the_objective_is_table1s_measures_for_the_papers_gains() {
    let spec = ObjectiveSpec::new(1.0, 0.05, [0.3, 0.6]).unwrap();
    let pool = thread_pool(2).unwrap();
    for actuator in ["lag", "gain"] {
        let out = asmc(&[
            "table1",
            "--seeds",
            "2",
            "--scenario",
            "constant",
            "--actuator",
            actuator,
            "--format",
            "json",
            "-q",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rows: Value = serde_json::from_slice(&out.stdout).unwrap();
        let mode: ActuatorMode = actuator.parse().unwrap();
        let scenarios = [ScenarioFile::named("constant").unwrap().with_actuator(mode)];
        for law in [TuneLawArg::Law9, TuneLawArg::Law21] {
            let design = tuned_design(law);
            let row = rows
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["design"] == design.label().as_str())
                .expect("the design's row");
            let mean = |field: &str| {
                let runs = row["runs"].as_array().unwrap();
                runs.iter()
                    .map(|r| r["metrics"][field].as_f64().unwrap())
                    .sum::<f64>()
                    / runs.len() as f64
            };
            let evaluator = FormationEvaluator { design };
            let runs = measure_all(
                &evaluator,
                &paper_gains(law),
                &cases(&scenarios, &[1, 2]),
                &pool,
                &|| (),
            );
            let a = assess(&spec, &runs);
            assert_eq!(
                a.rmse_mm,
                Some(mean("rmse_mm")),
                "{} {actuator}",
                design.label()
            );
            assert_eq!(a.effort_b, Some(mean("effort_b")));
            assert_eq!(a.effort_w, Some(mean("effort_w")));
            let j = mean("rmse_mm") + (mean("effort_b") + mean("effort_w"));
            assert!((a.objective.unwrap() - j).abs() <= 1e-12 * j);
        }
    }
}

const SMALL: &[&str] = &[
    "tune",
    "--law",
    "21",
    "--scenario",
    "constant",
    "--actuator",
    "lag",
    "--iterations",
    "3",
    "--certify-budget",
    "4",
    "--tune-seeds",
    "1-2",
    "--validation-seeds",
    "7,9",
    "-q",
];

fn small_run(dir: &Path, extra: &[&str]) -> Output {
    let report = dir.join("report");
    std::fs::create_dir_all(&report).unwrap();
    let mut args: Vec<&str> = SMALL.to_vec();
    let report = report.to_str().unwrap().to_string();
    args.extend(["--report", &report]);
    args.extend(extra);
    asmc(&args)
}

/// One and two threads: the same stdout, report.json and report.md, byte for byte; the report
/// keeps the validation seeds apart from the tuning seeds.
#[test]
fn one_and_two_threads_write_the_same_report_and_the_seeds_stay_apart() {
    let (d1, d2) = (scratch("jobs1"), scratch("jobs2"));
    let o1 = small_run(&d1, &["--jobs", "1"]);
    let o2 = small_run(&d2, &["--jobs", "2"]);
    assert!(
        o1.status.success(),
        "{}",
        String::from_utf8_lossy(&o1.stderr)
    );
    assert!(o2.status.success());
    assert_eq!(o1.stdout, o2.stdout);
    for name in ["report.json", "report.md"] {
        let a = std::fs::read(d1.join("report").join(name)).unwrap();
        let b = std::fs::read(d2.join("report").join(name)).unwrap();
        assert!(!a.is_empty());
        assert_eq!(a, b, "{name}");
    }
    let r = json(&d1.join("report/report.json"));
    let seeds = |k: &str| -> Vec<u64> {
        r["seeds"][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect()
    };
    assert_eq!(seeds("tuning"), vec![1, 2]);
    assert_eq!(seeds("validation"), vec![7, 9]);
    assert_eq!(r["validation"]["seeds"], r["seeds"]["validation"]);
    assert_eq!(r["tuning"]["seeds"], r["seeds"]["tuning"]);
    assert_eq!(r["tuning"]["paper"]["runs"], 2);
    assert_eq!(r["validation"]["result"]["runs"], 2);
    // Never worse than the start on the tuning seeds.
    let cost = |k: &str| r["tuning"][k]["cost"].as_f64().unwrap();
    assert!(cost("result") <= cost("paper"));
    let _ = std::fs::remove_dir_all(&d1);
    let _ = std::fs::remove_dir_all(&d2);
}

/// The gains file of a certified result: it holds the report's gains exactly, and `asmc run`
/// and `asmc table1` take it and run with those gains (the same RMSE as the tuning's own
/// measure of seed 1).
#[test]
fn the_gains_file_round_trips_through_run_and_table1() {
    let dir = scratch("roundtrip");
    let gains = dir.join("gains.json");
    let out = small_run(&dir, &["--out", gains.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = json(&dir.join("report/report.json"));
    assert_ne!(r["status"], "not_certified", "this small run is certified");
    let file = GainsFile::load(&gains).unwrap();
    let tuned: Vec<(String, f64)> = r["gains"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| {
            (
                g["name"].as_str().unwrap().to_string(),
                g["result"].as_f64().unwrap(),
            )
        })
        .collect();
    for (name, v) in &tuned {
        assert_eq!(file.designs["law21"][name], *v, "{name}");
    }
    let design = tuned_design(TuneLawArg::Law21);
    let spec = ScenarioFile::named("constant").unwrap().spec(1);
    let expected = measure_run(&design, &tuned, &spec).rmse_mm.unwrap();
    let g = gains.to_str().unwrap();
    let run = asmc(&[
        "run",
        "--law",
        "21",
        "--gains-file",
        g,
        "--seed",
        "1",
        "--format",
        "json",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let run: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(run["rmse_mm"].as_f64(), Some(expected));
    let table = asmc(&[
        "table1",
        "--gains-file",
        g,
        "--seeds",
        "1",
        "--scenario",
        "constant",
        "--format",
        "json",
        "-q",
    ]);
    assert!(
        table.status.success(),
        "{}",
        String::from_utf8_lossy(&table.stderr)
    );
    let rows: Value = serde_json::from_slice(&table.stdout).unwrap();
    let row = rows
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["design"] == "(21) mu=1")
        .unwrap();
    assert_eq!(
        row["runs"][0]["metrics"]["rmse_mm"].as_f64(),
        Some(expected)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn default_args(extra: &[&str]) -> TuneArgs {
    TuneArgs::try_parse_from(std::iter::once("tune").chain(extra.iter().copied())).unwrap()
}

/// Both ways on the formation: law (9) with ten times the paper's Omega and eta (a planted,
/// too aggressive design) is broken by the falsifier; law (21) with the paper's gains on the
/// `lag` actuator is not broken within the same budget.
#[test]
fn a_planted_too_aggressive_design_is_not_certified_and_a_sound_one_is() {
    let args = default_args(&[]);
    let base = ScenarioFile::named("constant").unwrap();
    let n = neighbourhood(&args, &base).unwrap();
    let mut aggressive = paper_gains(TuneLawArg::Law9);
    for (name, v) in aggressive.iter_mut() {
        if name == "Omega" || name == "eta" {
            *v *= 10.0;
        }
    }
    let mut attack = FormationAttack {
        design: tuned_design(TuneLawArg::Law9),
        gains: &aggressive,
        base: &base,
        command_bound: [0.3, 0.6],
    };
    match certify(&n, &mut attack, 12, 1).unwrap() {
        Certification::NotCertified { counterexample, .. } => {
            assert!(counterexample.margin < 0.0);
            assert_eq!(counterexample.params.len(), n.dims.len());
            assert!(!counterexample.violated.is_empty());
        }
        other => panic!("the planted design was certified: {other:?}"),
    }
    let paper = paper_gains(TuneLawArg::Law21);
    let mut attack = FormationAttack {
        design: tuned_design(TuneLawArg::Law21),
        gains: &paper,
        base: &base,
        command_bound: [0.3, 0.6],
    };
    let found = certify(&n, &mut attack, 12, 1).unwrap();
    assert!(found.is_certified(), "{found:?}");
}

/// Through the program: an uncertified result is reported as such, with its counterexample,
/// and no gains file is written.
#[test]
fn an_uncertified_result_writes_no_gains_file() {
    let dir = scratch("uncertified");
    let gains = dir.join("gains.json");
    let out = asmc(&[
        // Law (9) on the `gain` actuator with a command margin of 0.1: the search pushes the
        // first command's peak to the tuning's limit, and a slightly faster leader takes it
        // past the bound itself.
        "tune",
        "--law",
        "9",
        "--scenario",
        "constant",
        "--actuator",
        "gain",
        "--iterations",
        "20",
        "--certify-budget",
        "12",
        "--tune-seeds",
        "1",
        "--validation-seeds",
        "2",
        "-q",
        "--command-margin",
        "0.1",
        "--out",
        gains.to_str().unwrap(),
        "--report",
        dir.join("new").to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = json(&dir.join("new/report.json"));
    assert_eq!(r["status"], "not_certified");
    let c = &r["certification"][0]["result"];
    assert_eq!(c["result"], "not_certified");
    assert!(c["counterexample"]["margin"].as_f64().unwrap() < 0.0);
    assert!(!gains.exists());
    let md = std::fs::read_to_string(dir.join("new/report.md")).unwrap();
    assert!(md.contains("not certified") && md.contains("candidate (not certified)"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Through the program: a result that breaks a constraint on the tuning seeds (here every point
/// does: the command limit is 0.1 of the bound, which the paper's gains exceed at once) is
/// reported as infeasible, naming the constraint, however much the search lowered its cost, and
/// no gains file is written.
#[test]
fn an_infeasible_result_is_not_tuned_and_writes_no_gains_file() {
    let dir = scratch("infeasible");
    let gains = dir.join("gains.json");
    let out = asmc(&[
        "tune",
        "--law",
        "21",
        "--scenario",
        "constant",
        "--actuator",
        "lag",
        "--iterations",
        "3",
        "--certify-budget",
        "2",
        "--tune-seeds",
        "1",
        "--validation-seeds",
        "2",
        "-q",
        "--command-margin",
        "0.9",
        "--out",
        gains.to_str().unwrap(),
        "--report",
        dir.join("new").to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = json(&dir.join("new/report.json"));
    assert_eq!(r["tuning"]["paper"]["feasible"], false);
    assert_eq!(r["tuning"]["result"]["feasible"], false);
    assert_eq!(r["status"], "infeasible");
    assert!(!gains.exists());
    let md = std::fs::read_to_string(dir.join("new/report.md")).unwrap();
    assert!(md.contains("Status: infeasible"), "{md}");
    assert!(
        md.contains("Constraints broken on the tuning seeds: max |b_cmd|"),
        "{md}"
    );
    assert!(md.contains("candidate (infeasible)") && !md.contains("| tuned |"));
    let _ = std::fs::remove_dir_all(&dir);
}

const FILE: &str = "<a file>";
const DIR: &str = "<a directory>";

/// Bad options: status 2 and a message naming the option.
#[test]
fn bad_options_are_refused_with_status_2_naming_the_option() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["--tune-seeds", "1-3", "--validation-seeds", "3-5"],
            "--validation-seeds",
        ),
        (&["--tune-seeds", "x"], "--tune-seeds"),
        (&["--effort-weight", "-1"], "--effort-weight"),
        (&["--box-margin", "0.6"], "--box-margin"),
        (&["--command-bound", "0,1"], "--command-bound"),
        (&["--command-margin", "1"], "--command-margin"),
        (&["--gain-range", "1"], "--gain-range"),
        (&["--iterations", "0"], "--iterations"),
        (&["--simplex-step", "-1"], "--simplex-step"),
        (&["--certify-budget", "0"], "--certify-budget"),
        (&["--tau-range", "0.2,0.3"], "--tau-range"),
        (&["--speed-spread", "1.5"], "--speed-spread"),
        (&["--noise-seed-range", "5,1"], "--noise-seed-range"),
        (&["--law", "19"], "--law"),
        (&["--report", FILE], "--report"),
        (&["--out", DIR], "--out"),
        (&["--out", "/nonexistent/asmc/gains.json"], "--out"),
        (&["--jobs", "0"], "--jobs"),
    ];
    let dir = scratch("bad");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let (file, dir_s) = (file.to_str().unwrap(), dir.to_str().unwrap());
    for (extra, option) in cases {
        let extra: Vec<&str> = extra
            .iter()
            .map(|a| match *a {
                FILE => file,
                DIR => dir_s,
                other => other,
            })
            .collect();
        let mut args = vec!["tune", "-q"];
        args.extend(extra.iter());
        let out = asmc(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(option), "{extra:?}: {err}");
        assert!(out.stdout.is_empty(), "{extra:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
