//! The sharded campaigns of `examples/campaign` as a cluster runs them: the shards of
//! `campaign verify` and `campaign falsify` as separate processes, merged in any file order,
//! equal the unsharded run byte for byte; the output does not depend on `--threads`; a
//! missing, duplicate, foreign or malformed line is refused with status 2, naming the file and
//! line. Tiny campaigns (a few short cases), in temporary directories removed afterwards.

use asmc_verify::check::CheckConfig;
use asmc_verify::{case::*, strategy::*};
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The example's executable, built once (a no-op when `cargo test` has built the examples).
fn campaign_exe() -> &'static Path {
    static EXE: OnceLock<PathBuf> = OnceLock::new();
    EXE.get_or_init(|| {
        // target/<profile>/deps/campaign-<hash> -> target/<profile>/examples/campaign
        let deps = std::env::current_exe().unwrap();
        let profile_dir = deps.parent().unwrap().parent().unwrap().to_path_buf();
        let exe = profile_dir
            .join("examples")
            .join(format!("campaign{}", std::env::consts::EXE_SUFFIX));
        let release = profile_dir.file_name().is_some_and(|n| n == "release");
        let status = Command::new(env!("CARGO"))
            .args([
                "build",
                "--quiet",
                "-p",
                "asmc-verify",
                "--example",
                "campaign",
            ])
            .args(["--profile", if release { "release" } else { "test" }])
            .status()
            .expect("cargo runs");
        assert!(status.success(), "building the campaign example failed");
        assert!(exe.exists(), "{} not built", exe.display());
        exe
    })
}

fn campaign(args: &[&str]) -> Output {
    Command::new(campaign_exe())
        .args(args)
        .output()
        .expect("the campaign example runs")
}

fn stdout(o: &Output) -> String {
    assert!(
        o.status.success(),
        "status {:?}: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).expect("UTF-8 output")
}

/// A temporary directory, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        // The process id too: two test runs of one build (CI and a developer) must not share it.
        let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("campaign-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs shard `k` of `n` of `campaign ARGS` into `dir/shard-k.jsonl`.
fn shard(dir: &Path, args: &[&str], k: usize, n: usize) -> PathBuf {
    let spec = format!("{k}/{n}");
    let mut all = args.to_vec();
    all.extend(["--shard", &spec, "--threads", "1"]);
    let path = dir.join(format!("shard-{k}.jsonl"));
    std::fs::write(&path, stdout(&campaign(&all))).unwrap();
    path
}

fn merge(kind: &str, files: &[&Path]) -> Output {
    let mut args: Vec<&str> = vec![kind, "--merge"];
    args.extend(files.iter().map(|p| p.to_str().unwrap()));
    campaign(&args)
}

/// 5 cases of law (9) and 4 of law (21) (20 s each), claims every 0.1 s, at the tests' rtol.
const VERIFY9: &[&str] = &[
    "verify",
    "--cases",
    "5",
    "--seed",
    "3",
    "--record-dt",
    "0.1",
];
const VERIFY21: &[&str] = &[
    "verify",
    "--law",
    "21",
    "--cases",
    "4",
    "--seed",
    "5",
    "--record-dt",
    "0.1",
];
/// 3 searches of 12 simulations on the narrow barrier.
const FALSIFY: &[&str] = &[
    "falsify",
    "--searches",
    "3",
    "--budget",
    "12",
    "--seed",
    "4",
];

fn single(args: &[&str], threads: &str) -> String {
    let mut all = args.to_vec();
    all.extend(["--threads", threads]);
    stdout(&campaign(&all))
}

#[test]
fn merged_shards_equal_the_single_run_in_any_order() {
    for (name, args, items) in [
        ("verify9", VERIFY9, 5),
        ("verify21", VERIFY21, 4),
        ("falsify", FALSIFY, 3),
    ] {
        let d = TempDir::new(name);
        let files: Vec<PathBuf> = (0..3).map(|k| shard(&d.0, args, k, 3)).collect();
        let lines: usize = files
            .iter()
            .map(|f| std::fs::read_to_string(f).unwrap().lines().count())
            .sum();
        assert_eq!(lines, items, "{name}: one line per item");
        let expected = single(args, "1");
        assert_eq!(
            expected.lines().count(),
            items + 1,
            "{name}: items and summary"
        );
        for order in [[0, 1, 2], [2, 0, 1], [1, 2, 0]] {
            let refs: Vec<&Path> = order.iter().map(|&k| files[k].as_path()).collect();
            let kind = args[0];
            assert_eq!(
                stdout(&merge(kind, &refs)),
                expected,
                "{name}: merge of {order:?}"
            );
        }
        // One shard, and more shards than items (empty shard files).
        let one = shard(&d.0, args, 0, 1);
        assert_eq!(
            stdout(&merge(args[0], &[&one])),
            expected,
            "{name}: 1 shard"
        );
        let many: Vec<PathBuf> = (0..7).map(|k| shard(&d.0, args, k, 7)).collect();
        let refs: Vec<&Path> = many.iter().map(PathBuf::as_path).collect();
        assert_eq!(stdout(&merge(args[0], &refs)), expected, "{name}: 7 shards");
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    for args in [VERIFY9, FALSIFY] {
        let one = single(args, "1");
        assert_eq!(single(args, "2"), one, "{args:?}");
        assert_eq!(single(args, "5"), one, "{args:?}");
        // A shard's lines too.
        let mut sharded = args.to_vec();
        sharded.extend(["--shard", "1/2"]);
        assert_eq!(single(&sharded, "3"), single(&sharded, "1"));
    }
    // `--restarts`, the first name of `--searches`, is the same option.
    let alias: Vec<&str> = FALSIFY
        .iter()
        .map(|a| if *a == "--searches" { "--restarts" } else { a })
        .collect();
    assert_eq!(single(&alias, "1"), single(FALSIFY, "1"));
}

fn refused(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(o.stdout.is_empty());
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
}

#[test]
fn missing_duplicate_foreign_and_malformed_lines_are_refused() {
    let d = TempDir::new("bad");
    let s0 = shard(&d.0, VERIFY9, 0, 2);
    let s1 = shard(&d.0, VERIFY9, 1, 2);
    refused(&merge("verify", &[&s0]), "missing items: 2 of 5");
    refused(&merge("verify", &[&s0]), "of shards 1/2");
    let dup = refused_text(&merge("verify", &[&s0, &s1, &s0]));
    assert!(dup.contains("duplicate item 0"), "{dup}");
    assert!(dup.contains(&format!("{}:1", s0.display())), "{dup}");

    // Another seed: another campaign.
    let f = TempDir::new("bad-foreign");
    let mut other_args = VERIFY9.to_vec();
    other_args[4] = "4";
    let other = shard(&f.0, &other_args, 1, 2);
    let foreign = refused_text(&merge("verify", &[&s0, &other]));
    assert!(foreign.contains("foreign shard"), "{foreign}");
    assert!(
        foreign.contains(&format!("{}:1", other.display())),
        "{foreign}"
    );
    let third = shard(&f.0, VERIFY9, 2, 3);
    refused(&merge("verify", &[&s0, &s1, &third]), "split into N = 3");
    // A falsification shard is not a verification line.
    let fal = shard(&f.0, FALSIFY, 0, 1);
    refused(&merge("verify", &[&fal]), "not a shard line");

    // A line edited by hand (its index moved to another shard), junk, empty, absent.
    let text = std::fs::read_to_string(&s1).unwrap();
    let edited = d.0.join("edited.jsonl");
    std::fs::write(&edited, text.replacen("\"index\":1,", "\"index\":2,", 1)).unwrap();
    refused(
        &merge("verify", &[&s0, &edited]),
        &format!("{}:1: not a shard line", edited.display()),
    );
    let junk = d.0.join("junk.jsonl");
    std::fs::write(&junk, "\n{\"not\": \"a shard\"}\n").unwrap();
    refused(
        &merge("verify", &[&s0, &junk]),
        &format!("{}:2: not a shard line", junk.display()),
    );
    let empty = d.0.join("empty.jsonl");
    std::fs::write(&empty, "").unwrap();
    refused(&merge("verify", &[&empty]), "no shard lines");
    refused(
        &merge("verify", &[&d.0.join("absent.jsonl")]),
        "cannot read shard file",
    );
}

fn refused_text(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(o.stdout.is_empty());
    err
}

#[test]
fn options_are_checked() {
    refused(&campaign(&["verify", "--shard", "2/2"]), "must be < N = 2");
    refused(
        &campaign(&["verify", "--shard", "0/0"]),
        "at least one shard",
    );
    refused(&campaign(&["verify", "--shard", "x"]), "expected K/N");
    refused(
        &campaign(&["verify", "--cases", "1", "--law", "7"]),
        "--law 7",
    );
    refused(
        &campaign(&["verify", "--cases", "1", "--rtol", "0"]),
        "--rtol 0",
    );
    refused(
        &campaign(&["falsify", "--searches", "1", "--family", "none"]),
        "--family none",
    );
    refused(
        &campaign(&["verify", "--cases", "1", "--threads", "0"]),
        "--threads",
    );
    let conflict = campaign(&["verify", "--merge", "a.jsonl", "--cases", "3"]);
    assert_eq!(conflict.status.code(), Some(2));
    let conflict = campaign(&["falsify", "--merge", "a.jsonl", "--shard", "0/2"]);
    assert_eq!(conflict.status.code(), Some(2));
}

/// `campaign verify --seed S` checks the cases a proptest of the same strategy draws with
/// `PROPTEST_RNG_SEED=S` (`tests/theorem1.rs`'s for law (9)), in its order: each line's steps,
/// points and every claim's worst margin are those of `verify_law9` on the test's case.
#[test]
fn verify_checks_the_cases_the_tests_draw_for_the_seed() {
    let strat = cases::<2, _>(
        &CaseSpace::standard(),
        leakage_gains::<2>(&LeakageGainSpace::informative()),
    );
    let mut runner = TestRunner::new(Config {
        cases: 5,
        rng_seed: RngSeed::Fixed(3),
        failure_persistence: None,
        ..Config::default()
    });
    let drawn = RefCell::new(Vec::new());
    runner
        .run(&strat, |case| {
            drawn.borrow_mut().push(case);
            Ok(())
        })
        .unwrap();
    let drawn = drawn.into_inner();
    assert_eq!(drawn.len(), 5);
    let out = single(VERIFY9, "2");
    let cfg = CheckConfig::<f64, 2>::new(20.0, 0.1);
    for (i, (line, case)) in out.lines().zip(&drawn).enumerate() {
        let got: serde_json::Value = serde_json::from_str(line).unwrap();
        let r = verify_law9(case, &cfg).unwrap().trajectory;
        assert_eq!(got["index"], i, "{line}");
        assert_eq!(got["steps"], r.steps, "case {i}");
        assert_eq!(got["points"], r.points, "case {i}");
        let claims = got["claims"].as_array().unwrap();
        assert_eq!(claims.len(), r.claims.len());
        for (c, want) in claims.iter().zip(&r.claims) {
            assert_eq!(c["name"], want.name.as_str());
            if let Some(m) = c["worst_margin"].as_f64() {
                let tol = 1e-14 * want.worst_margin.abs().max(1e-300);
                assert!(
                    (m - want.worst_margin).abs() <= tol,
                    "case {i}, {}: {m} against {}",
                    want.name,
                    want.worst_margin
                );
            } else {
                assert_eq!(want.evaluations(), 0, "case {i}, {}", want.name);
            }
        }
    }
}
