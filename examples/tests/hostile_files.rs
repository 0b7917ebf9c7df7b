//! The hostile-input suite of the programs' files and outputs (issue 9, items 5 and 6).
//!
//! Scenario and gains files: every number of the shipped files replaced in turn by NaN,
//! infinities, out-of-range, huge, subnormal and signed-zero values and by values of the
//! wrong type, every field dropped, duplicated and joined by an unknown one; then random
//! combinations of such mutations. Each parse runs under `catch_unwind`. Asserted: no panic;
//! an accepted file holds finite numbers only and its (shortened) run ends with finite metrics
//! or a typed stop. `ASMC_HOSTILE_CASES=N` scales the random combinations.
//!
//! Outputs: a path that cannot be written is refused before the run with the option's name,
//! and a refused or failed run leaves no file.

#[path = "../../asmc-core/tests/hostile_common/mod.rs"]
mod hostile_common;

use asmc_examples::scenario::{GainsFile, ScenarioFile};
use asmc_examples::{designs::run_design, Design, GainOverrides};
use hostile_common::{property, Tally, Verdict};
use proptest::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const CONSTANT: &str = include_str!("../scenarios/constant.json");
const VARYING: &str = include_str!("../scenarios/varying.json");
const GAINS: &str = include_str!("../gains/paper.json");

/// What a number is replaced with, as JSON text (NaN and the infinities are not JSON: the
/// parser must refuse them as syntax).
const REPLACEMENTS: &[&str] = &[
    "NaN",
    "Infinity",
    "-Infinity",
    "1e400",
    "-1e400",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "-0",
    "0",
    "-1",
    "5e-324",
    "2.2250738585072014e-308",
    "1e-300",
    "1e300",
    "\"1\"",
    "null",
    "true",
    "[]",
    "{}",
    "[1, 2, 3]",
];

const HOLE: &str = "\u{1}HOLE";
const DUP: &str = "\u{1}DUP";

/// A path into a JSON value: object keys and array indices.
#[derive(Debug, Clone)]
enum Step {
    Key(String),
    Index(usize),
}

fn paths(v: &Value, here: &mut Vec<Step>, out: &mut Vec<(Vec<Step>, bool)>) {
    match v {
        Value::Object(m) => {
            out.push((here.clone(), false));
            for (k, x) in m {
                here.push(Step::Key(k.clone()));
                paths(x, here, out);
                here.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                here.push(Step::Index(i));
                paths(x, here, out);
                here.pop();
            }
        }
        _ => out.push((here.clone(), true)),
    }
}

/// Every leaf (`true`) and object (`false`) of `v`.
fn all_paths(v: &Value) -> Vec<(Vec<Step>, bool)> {
    let mut out = Vec::new();
    paths(v, &mut Vec::new(), &mut out);
    out
}

/// The value at `path`, if an earlier mutation left it there.
fn at<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, s| match s {
        Step::Key(k) => v.get_mut(k.as_str()),
        Step::Index(i) => v.get_mut(*i),
    })
}

/// A mutation of a file.
#[derive(Debug, Clone)]
enum Mutation {
    /// Leaf `i` (modulo the leaves) replaced by the raw JSON text.
    Replace(usize, &'static str),
    /// Object `i`'s (modulo the objects) first field dropped.
    Drop(usize),
    /// The object's first field written twice.
    Duplicate(usize),
    /// An unknown field added to the object.
    Unknown(usize),
}

/// `base` with the mutations applied, as JSON text (`None` if a mutation does not apply).
fn mutate(base: &Value, muts: &[Mutation]) -> Option<String> {
    let all = all_paths(base);
    let leaves: Vec<_> = all.iter().filter(|(_, leaf)| *leaf).cloned().collect();
    let objects: Vec<_> = all.iter().filter(|(_, leaf)| !*leaf).cloned().collect();
    let mut v = base.clone();
    let mut raws = Vec::new();
    let mut dup_key = None;
    for m in muts {
        match *m {
            Mutation::Replace(i, raw) => {
                let (p, _) = &leaves[i % leaves.len()];
                let slot = at(&mut v, p)?;
                if !(slot.is_number() || slot.is_boolean() || slot.is_string() || slot.is_null()) {
                    return None;
                }
                *slot = Value::String(format!("{HOLE}{}", raws.len()));
                raws.push(raw);
            }
            Mutation::Drop(i) | Mutation::Duplicate(i) | Mutation::Unknown(i) => {
                let (p, _) = &objects[i % objects.len()];
                let obj = at(&mut v, p)?.as_object_mut()?;
                let (k, x) = obj.iter().next().map(|(k, x)| (k.clone(), x.clone()))?;
                match m {
                    Mutation::Drop(_) => {
                        obj.remove(&k);
                    }
                    Mutation::Duplicate(_) => {
                        if dup_key.is_some() {
                            return None;
                        }
                        obj.insert(DUP.into(), x);
                        dup_key = Some(k);
                    }
                    _ => {
                        obj.insert("bogus_field".into(), Value::from(1.0));
                    }
                }
            }
        }
    }
    let mut text = serde_json::to_string_pretty(&v).ok()?;
    // Highest index first, so that HOLE1 is not replaced inside HOLE10.
    for (n, raw) in raws.iter().enumerate().rev() {
        text = text.replace(&format!("\"\\u0001HOLE{n}\""), raw);
    }
    if let Some(k) = dup_key {
        text = text.replace("\"\\u0001DUP\"", &format!("\"{k}\""));
    }
    Some(text)
}

/// Whether every number in `v` is finite (serde_json writes a non-finite one as `null`;
/// `null` is allowed only where the file allows it: `limits`).
fn finite_numbers(v: &Value, key: &str) -> bool {
    match v {
        Value::Null => key == "limits",
        Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        Value::Array(a) => a.iter().all(|x| finite_numbers(x, key)),
        Value::Object(m) => m.iter().all(|(k, x)| finite_numbers(x, k)),
        _ => true,
    }
}

/// The verdict on one scenario text: refused, or accepted with finite numbers and a short
/// run (law (9), at most 0.5 s) that ends with finite metrics or a typed stop.
fn judge_scenario(text: &str) -> Verdict {
    Tally::judge(ScenarioFile::parse(text), |f| {
        let v = serde_json::to_value(f).ok()?;
        if !finite_numbers(&v, "") {
            return Some(format!("accepted non-finite numbers: {v}"));
        }
        let mut spec = f.spec(1);
        spec.t_end = spec.t_end.min(0.5);
        spec.window = spec.window.min(spec.t_end);
        let design = Design::parse("9", 1.0, asmc_core::PForm::ThetaDot, None).ok()?;
        match run_design::<f64>(&design, &GainOverrides::default(), &spec) {
            Err(_) => None,
            Ok(r) => match r.metrics {
                Some(m)
                    if ![m.rmse_mm, m.mape_pct, m.effort_b, m.effort_w]
                        .iter()
                        .all(|x| x.is_finite()) =>
                {
                    Some(format!("non-finite metrics {m:?}"))
                }
                _ => None,
            },
        }
    })
}

fn judge_gains(text: &str) -> Verdict {
    Tally::judge(GainsFile::parse(text), |g| {
        g.designs
            .values()
            .flat_map(|m| m.values())
            .all(|x| x.is_finite())
            .then_some(())
            .map_or(Some(format!("accepted non-finite gains {g:?}")), |_| None)
    })
}

/// Every single mutation of `base` (each leaf by each replacement, each object's first field
/// dropped, duplicated, joined by an unknown field).
fn single_mutations(base: &Value) -> Vec<Mutation> {
    let all = all_paths(base);
    let leaves = all.iter().filter(|(_, leaf)| *leaf).count();
    let objects = all.len() - leaves;
    let mut v = Vec::new();
    for i in 0..leaves {
        for r in REPLACEMENTS {
            v.push(Mutation::Replace(i, r));
        }
    }
    for i in 0..objects {
        v.push(Mutation::Drop(i));
        v.push(Mutation::Duplicate(i));
        v.push(Mutation::Unknown(i));
    }
    v
}

fn every_single_mutation(name: &str, text: &str, judge: fn(&str) -> Verdict) {
    let base: Value = serde_json::from_str(text).unwrap();
    assert!(
        matches!(judge(text), Verdict::Ok),
        "{name}: the shipped file is accepted"
    );
    let mut t = Tally::default();
    for m in single_mutations(&base) {
        let Some(mutated) = mutate(&base, std::slice::from_ref(&m)) else {
            continue;
        };
        t.call(
            || format!("{name} with {m:?}:\n{mutated}"),
            || judge(&mutated),
        );
    }
    eprintln!(
        "hostile {name} single mutations: {} calls, {} typed errors, {} ok, {} panics, {} non-finite or invalid Ok",
        t.calls, t.errors, t.ok, t.panics, t.bad_ok
    );
    assert!(t.calls > 100, "{name}: {} mutations", t.calls);
    assert_eq!((t.panics, t.bad_ok), (0, 0), "{:?}", t.first_failure);
}

#[test]
fn every_single_mutation_of_the_scenario_files_is_refused_or_safe() {
    every_single_mutation("constant.json", CONSTANT, judge_scenario);
    every_single_mutation("varying.json", VARYING, judge_scenario);
}

#[test]
fn every_single_mutation_of_the_gains_file_is_refused_or_safe() {
    every_single_mutation("paper.json", GAINS, judge_gains);
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        6 => (0usize..200, prop::sample::select(REPLACEMENTS)).prop_map(|(i, r)| Mutation::Replace(i, r)),
        1 => (0usize..200).prop_map(Mutation::Drop),
        1 => (0usize..200).prop_map(Mutation::Duplicate),
        1 => (0usize..200).prop_map(Mutation::Unknown),
    ]
}

#[test]
fn combined_mutations_are_refused_or_safe() {
    type Judge = fn(&str) -> Verdict;
    let files: [(&str, &str, Judge); 3] = [
        ("constant.json", CONSTANT, judge_scenario),
        ("varying.json", VARYING, judge_scenario),
        ("paper.json", GAINS, judge_gains),
    ];
    property(
        "file combinations",
        300,
        (0usize..3, prop::collection::vec(mutation(), 1..5)),
        |t, (f, muts)| {
            let (name, text, judge) = files[f];
            let base: Value = serde_json::from_str(text).unwrap();
            match mutate(&base, &muts) {
                Some(m) => t.call(|| format!("{name} with {muts:?}:\n{m}"), || judge(&m)),
                None => t.skipped += 1,
            }
        },
    );
}

// --- outputs -------------------------------------------------------------------------------

fn asmc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_asmc"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("asmc-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Runs `asmc args`, expects exit status 2 within `limit`, `names` on stderr, nothing on
/// stdout.
fn refused_fast(args: &[&str], names: &[&str], limit: Duration) {
    let started = Instant::now();
    let out = asmc().args(args).output().unwrap();
    let took = started.elapsed();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?}: refused before the run");
    for n in names {
        assert!(err.contains(n), "{args:?}: `{n}` not in {err}");
    }
    // A 600 s run takes far longer than this: the path is refused before it starts.
    assert!(took < limit, "{args:?} took {took:?}");
}

#[test]
fn unwritable_output_paths_are_refused_before_the_run() {
    let dir = scratch("paths");
    let d = dir.to_str().unwrap();
    let missing = format!("{d}/missing/run.csv");
    let long = ["run", "--law", "9", "--t-end", "600"];
    let limit = Duration::from_secs(20);
    fn with<'a>(long: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        [long, extra].concat()
    }
    refused_fast(
        &with(&long, &["--csv", &missing]),
        &["--csv", "does not exist"],
        limit,
    );
    refused_fast(
        &with(&long, &["--csv", d]),
        &["--csv", "is a directory"],
        limit,
    );
    let file = format!("{d}/plain");
    std::fs::write(&file, "x").unwrap();
    let under_file = format!("{file}/figs");
    refused_fast(
        &with(&long, &["--plots", &under_file]),
        &["--plots", "not a directory"],
        limit,
    );
    refused_fast(
        &["table1", "--seeds", "1", "--plots", &under_file],
        &["--plots", "not a directory"],
        limit,
    );
    let mut perm = std::fs::metadata(&file).unwrap().permissions();
    perm.set_readonly(true);
    std::fs::set_permissions(&file, perm).unwrap();
    refused_fast(
        &with(&long, &["--csv", &file]),
        &["--csv", "read-only"],
        limit,
    );
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "x",
        "left as it was"
    );
    assert_eq!(files_in(&dir), ["plain"], "no file and no temporary left");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_refused_or_failed_run_leaves_no_file_and_a_good_one_leaves_only_its_own() {
    let dir = scratch("runs");
    let csv = dir.join("run.csv");
    let figs = dir.join("figs");
    let (c, f) = (csv.to_str().unwrap(), figs.to_str().unwrap());
    // Refused after the paths were checked: a bad gain.
    let out = asmc()
        .args(["run", "--law", "9", "--mu", "5", "--csv", c, "--plots", f])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(files_in(&dir).is_empty(), "{:?}", files_in(&dir));
    // A short good run writes exactly its CSV and its figure, no temporary file.
    let out = asmc()
        .args([
            "run", "--law", "9", "--t-end", "21", "--format", "json", "--csv", c, "--plots", f,
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(files_in(&dir), ["figs", "run.csv"]);
    assert_eq!(files_in(&figs).len(), 1);
    assert!(files_in(&figs)[0].ends_with(".svg"));
    assert!(std::fs::read_to_string(&csv).unwrap().lines().count() > 10);
    let _ = std::fs::remove_dir_all(&dir);
}
