//! What the programs print on stderr besides errors: a campaign's size statement and progress
//! bar appear only when stderr is a terminal, so with stderr captured (as here, and in any log
//! or pipe) `asmc table1` prints none of them and its stdout is the library's table, byte for
//! byte, whatever `--jobs` and `--quiet` are; `--quiet` is accepted by every subcommand and
//! silences the notes (`wrote ...`, a shard's closing line) as well.

use asmc_examples::scenario::{GainsFile, ScenarioFile};
use asmc_examples::table::run_table_files;
use asmc_examples::Design;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn asmc(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_asmc"))
        .args(args)
        .output()
        .expect("the asmc binary runs");
    assert!(
        out.status.success(),
        "asmc {args:?}: status {:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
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

/// A progress bar, a size statement (`designs x`) or a terminal control sequence.
fn has_progress(err: &str) -> bool {
    err.contains(" x ") || err.contains("runs:") || err.contains('\u{1b}') || err.contains('\r')
}

const CAMPAIGN: &[&str] = &["table1", "--seeds", "1", "--scenario", "constant"];

#[test]
fn a_campaign_with_stderr_captured_prints_no_progress_and_the_same_stdout() {
    let rows = run_table_files(
        &Design::all(),
        &[ScenarioFile::named("constant").unwrap()],
        &[1],
        None,
        &GainsFile::default(),
        1,
    )
    .unwrap();
    let expected = format!("{}\n", serde_json::to_string_pretty(&rows).unwrap());
    for extra in [
        &["--jobs", "1"][..],
        &["--jobs", "2"],
        &["--jobs", "2", "--quiet"],
        &["-q"],
    ] {
        let mut args = CAMPAIGN.to_vec();
        args.extend(["--format", "json"]);
        args.extend(extra);
        let out = asmc(&args);
        assert_eq!(stderr(&out), "", "{args:?}: nothing on stderr");
        assert_eq!(
            String::from_utf8(out.stdout).unwrap(),
            expected,
            "{args:?}: stdout is the library's table"
        );
    }
    // Markdown: the same table with and without --quiet (the summary's wall time aside).
    let table = |o: Output| {
        assert_eq!(stderr(&o), "");
        let s = String::from_utf8(o.stdout).unwrap();
        s.split("; wall time").next().unwrap().to_string()
    };
    let mut quiet = CAMPAIGN.to_vec();
    quiet.push("--quiet");
    assert_eq!(table(asmc(CAMPAIGN)), table(asmc(&quiet)));
}

#[test]
fn a_shard_keeps_its_closing_line_unless_quiet() {
    let mut args = CAMPAIGN.to_vec();
    args.extend(["--shard", "1/2"]);
    let loud = asmc(&args);
    let err = stderr(&loud);
    assert!(!has_progress(&err), "no size statement or bar: {err}");
    assert!(err.starts_with("shard 1/2: 4 of 9 runs in "), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    args.push("--quiet");
    let quiet = asmc(&args);
    assert_eq!(stderr(&quiet), "");
    assert_eq!(quiet.stdout, loud.stdout);
    assert_eq!(String::from_utf8_lossy(&quiet.stdout).lines().count(), 4);

    // --merge takes --quiet too.
    let d = dir("progress-merge");
    let mut shards = Vec::new();
    for k in 0..2 {
        let spec = format!("{k}/2");
        let mut a = CAMPAIGN.to_vec();
        a.extend(["--shard", &spec, "--quiet"]);
        let path = d.join(format!("{k}.jsonl"));
        std::fs::write(&path, asmc(&a).stdout).unwrap();
        shards.push(path);
    }
    let mut merge = vec!["table1", "--quiet", "--format", "json", "--merge"];
    merge.extend(shards.iter().map(|p| p.to_str().unwrap()));
    let merged = asmc(&merge);
    assert_eq!(stderr(&merged), "");
    let mut single = CAMPAIGN.to_vec();
    single.extend(["--format", "json"]);
    assert_eq!(merged.stdout, asmc(&single).stdout);
}

#[test]
fn quiet_silences_the_notes_of_run_and_ibvs_and_keeps_stdout() {
    let d = dir("progress-notes");
    let plots = d.to_str().unwrap();
    for (sub, args) in [
        ("run", &["--t-end", "25", "--format", "json"][..]),
        ("ibvs", &["--t-end", "1", "--format", "json"]),
    ] {
        let mut loud = vec![sub, "--plots", plots];
        loud.extend(args);
        let loud = asmc(&loud);
        assert!(
            stderr(&loud).starts_with("wrote "),
            "{sub}: {}",
            stderr(&loud)
        );
        for q in ["--quiet", "-q"] {
            let mut quiet = vec![sub, q, "--plots", plots];
            quiet.extend(args);
            let quiet = asmc(&quiet);
            assert_eq!(stderr(&quiet), "", "{sub} {q}");
            assert_eq!(quiet.stdout, loud.stdout, "{sub} {q}: the same report");
        }
    }
}
