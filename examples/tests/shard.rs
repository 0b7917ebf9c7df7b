//! Sharded campaigns as a cluster runs them: the shards of `asmc table1 --shard K/N` as separate
//! processes of the built binary, their JSON lines merged by `asmc table1 --merge`, equal the
//! unsharded run byte for byte (JSON; Markdown but for the summary's wall time); a missing, a
//! duplicate and a foreign shard are refused with status 2 and a message naming the problem.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn asmc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_asmc"))
        .arg("table1")
        .args(args)
        .output()
        .expect("the asmc binary runs")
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

/// A temporary directory under the target's, named by the test and the process (two test runs
/// of one build must not share it), removed when dropped.
struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn dir(name: &str) -> TempDir {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    TempDir(d)
}

/// Runs shard `k` of `n` of `table1 ARGS` into `dir/shard-k.jsonl`.
fn shard(dir: &Path, args: &[&str], k: usize, n: usize) -> PathBuf {
    let spec = format!("{k}/{n}");
    let mut all = args.to_vec();
    all.extend(["--shard", &spec]);
    let out = stdout(&asmc(&all));
    let path = dir.join(format!("shard-{k}.jsonl"));
    std::fs::write(&path, out).unwrap();
    path
}

fn merge(files: &[&Path], format: &str) -> Output {
    let mut args: Vec<&str> = vec!["--format", format, "--merge"];
    args.extend(files.iter().map(|p| p.to_str().unwrap()));
    asmc(&args)
}

const CAMPAIGN: &[&str] = &["--seeds", "2", "--actuator", "gain"];

#[test]
fn merged_shards_equal_the_single_run() {
    let d = dir("shards-equal");
    let files: Vec<PathBuf> = (0..3).map(|k| shard(&d, CAMPAIGN, k, 3)).collect();
    let lines: usize = files
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap().lines().count())
        .sum();
    assert_eq!(lines, 9 * 2 * 2, "one line per run");
    // Any file order: the lines carry their indices.
    let shuffled = [files[2].as_path(), files[0].as_path(), files[1].as_path()];

    let mut single = CAMPAIGN.to_vec();
    single.extend(["--format", "json"]);
    assert_eq!(stdout(&merge(&shuffled, "json")), stdout(&asmc(&single)));

    let md_single = stdout(&asmc(CAMPAIGN));
    let md_merged = stdout(&merge(&shuffled, "markdown"));
    let (table_s, summary_s) = md_single.trim_end().rsplit_once('\n').unwrap();
    let (table_m, summary_m) = md_merged.trim_end().rsplit_once('\n').unwrap();
    assert_eq!(table_m, table_s);
    let head = summary_s.split("; wall time").next().unwrap();
    assert_eq!(summary_m, format!("{head}; merged from 3 shards."));
}

#[test]
fn more_shards_than_runs_and_one_shard_work() {
    let d = dir("shards-many");
    let args = &["--seeds", "1", "--scenario", "constant"];
    let files: Vec<PathBuf> = (0..12).map(|k| shard(&d, args, k, 12)).collect();
    let empty = files
        .iter()
        .filter(|f| std::fs::read_to_string(f).unwrap().is_empty())
        .count();
    assert_eq!(empty, 3, "9 runs in 12 shards");
    let refs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    let mut single = args.to_vec();
    single.extend(["--format", "json"]);
    let expected = stdout(&asmc(&single));
    assert_eq!(stdout(&merge(&refs, "json")), expected);
    let one_dir = dir("shards-one");
    let one = shard(&one_dir, args, 0, 1);
    assert_eq!(stdout(&merge(&[&one], "json")), expected);
}

fn refused(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(o.stdout.is_empty());
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
}

#[test]
fn missing_duplicate_and_foreign_shards_are_refused() {
    let d = dir("shards-bad");
    let args = &["--seeds", "1"];
    let s0 = shard(&d, args, 0, 2);
    let s1 = shard(&d, args, 1, 2);
    refused(&merge(&[&s0], "json"), "missing runs: 9 of 18");
    refused(&merge(&[&s0], "json"), "of shards 1/2");
    refused(&merge(&[&s0, &s1, &s0], "json"), "duplicate run 0");

    let f = dir("shards-foreign");
    let other = shard(&f, &["--seeds", "1", "--actuator", "gain"], 1, 2);
    refused(&merge(&[&s0, &other], "json"), "foreign shard");
    let third = shard(&f, args, 2, 3);
    refused(&merge(&[&s0, &s1, &third], "json"), "split into N = 3");

    let junk = d.join("junk.jsonl");
    std::fs::write(&junk, "{\"not\": \"a shard\"}\n").unwrap();
    refused(
        &merge(&[&s0, &junk], "json"),
        "junk.jsonl:1: not a shard line",
    );
    let empty = d.join("empty.jsonl");
    std::fs::write(&empty, "").unwrap();
    refused(&merge(&[&empty], "json"), "no shard lines");
    refused(
        &merge(&[&d.join("absent.jsonl")], "json"),
        "cannot read shard file",
    );
}

#[test]
fn shard_options_are_checked() {
    refused(&asmc(&["--shard", "2/2"]), "must be < N = 2");
    refused(&asmc(&["--shard", "0/0"]), "at least one shard");
    refused(&asmc(&["--shard", "x"]), "expected K/N");
    let conflict = asmc(&["--shard", "0/2", "--format", "json"]);
    assert_eq!(conflict.status.code(), Some(2));
    let conflict = asmc(&["--merge", "a.jsonl", "--seeds", "3"]);
    assert_eq!(conflict.status.code(), Some(2));
}
