//! The command lines as a user meets them: `--help`, `-h` and `--version` of every program
//! succeed and list the options; an unknown or inapplicable option exits with status 2 and
//! names the option (and the law). Runs the built `asmc` binary, and the `formation` and
//! `table1` examples when cargo has built them (`cargo test` builds the examples).

use std::path::PathBuf;
use std::process::{Command, Output};

const FORMATION_OPTIONS: &[&str] = &[
    "--law",
    "--p-form",
    "--policy",
    "--scenario",
    "--scenario-file",
    "--gains-file",
    "--mu",
    "--seed",
    "--noise",
    "--actuator",
    "--limits",
    "--gain",
    "--t-end",
    "--fs",
    "--csv",
    "--plots",
    "--format",
    "--quiet",
];

const TABLE1_OPTIONS: &[&str] = &[
    "--seeds",
    "--jobs",
    "--actuator",
    "--scenario",
    "--scenario-file",
    "--gains-file",
    "--limits",
    "--plots",
    "--format",
    "--shard",
    "--merge",
    "--quiet",
];

/// A program and the arguments that select it.
struct Program {
    exe: PathBuf,
    prefix: &'static [&'static str],
    options: &'static [&'static str],
}

impl Program {
    fn run(&self, args: &[&str]) -> Output {
        Command::new(&self.exe)
            .args(self.prefix)
            .args(args)
            .output()
            .unwrap_or_else(|e| panic!("cannot run {}: {e}", self.exe.display()))
    }
}

fn asmc() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_asmc"))
}

/// `target/<profile>/examples/NAME`, if cargo built it.
fn example(name: &str) -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let profile_dir = exe.parent()?.parent()?;
    let path = profile_dir
        .join("examples")
        .join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    path.is_file().then_some(path)
}

fn formation_programs() -> Vec<Program> {
    let mut v = vec![Program {
        exe: asmc(),
        prefix: &["run"],
        options: FORMATION_OPTIONS,
    }];
    v.extend(example("formation").map(|exe| Program {
        exe,
        prefix: &[],
        options: FORMATION_OPTIONS,
    }));
    v
}

fn table1_programs() -> Vec<Program> {
    let mut v = vec![Program {
        exe: asmc(),
        prefix: &["table1"],
        options: TABLE1_OPTIONS,
    }];
    v.extend(example("table1").map(|exe| Program {
        exe,
        prefix: &[],
        options: TABLE1_OPTIONS,
    }));
    v
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn help_lists_every_option_and_version_succeeds() {
    for p in formation_programs().into_iter().chain(table1_programs()) {
        for flag in ["--help", "-h"] {
            let out = p.run(&[flag]);
            let help = text(&out.stdout);
            assert!(out.status.success(), "{:?} {flag}: {out:?}", p.exe);
            assert!(help.contains("Usage:"), "{help}");
            for option in p.options {
                assert!(
                    help.contains(option),
                    "{:?} {flag}: no {option} in\n{help}",
                    p.exe
                );
            }
            assert!(
                help.contains("--help") && help.contains("--version"),
                "{help}"
            );
        }
        let out = p.run(&["--version"]);
        assert!(out.status.success(), "{out:?}");
        assert!(text(&out.stdout).contains(env!("CARGO_PKG_VERSION")));
    }
    let out = Command::new(asmc()).arg("--help").output().unwrap();
    let help = text(&out.stdout);
    assert!(out.status.success());
    assert!(help.contains("run") && help.contains("table1"), "{help}");
}

#[test]
fn help_lists_the_accepted_values() {
    for p in formation_programs() {
        let help = text(&p.run(&["--help"]).stdout);
        for value in [
            "bf12", "ptpb13", "ppc1", "api31", "thetadot", "printed", "restart",
        ] {
            assert!(help.contains(value), "no `{value}` in\n{help}");
        }
        for value in ["lag+beta", "varying", "json", "text"] {
            assert!(help.contains(value), "no `{value}` in\n{help}");
        }
    }
}

/// Runs `args` and expects exit status 2 with every one of `names` on stderr.
fn refused(p: &Program, args: &[&str], names: &[&str]) {
    let out = p.run(args);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{:?} {args:?}: {err}", p.exe);
    assert!(out.stdout.is_empty(), "{args:?}: nothing is run");
    for n in names {
        assert!(err.contains(n), "{args:?}: `{n}` not in\n{err}");
    }
    assert!(err.starts_with("error: "), "{args:?}: {err}");
}

#[test]
fn unknown_options_and_missing_values_are_named() {
    for p in formation_programs() {
        refused(&p, &["--bogus"], &["--bogus"]);
        refused(&p, &["--mu", "--seed", "3"], &["--mu"]);
        refused(&p, &["--csv", ""], &["--csv"]);
        refused(&p, &["--law", "10"], &["--law", "10"]);
        refused(&p, &["--limits", "0.3"], &["--limits", "B,W"]);
        refused(&p, &["--gain", "rho"], &["--gain", "NAME=VALUE"]);
        refused(
            &p,
            &["--steps-per-hold", "0"],
            &["--steps-per-hold", "1..=4096"],
        );
        refused(&p, &["--steps-per-hold", "-1"], &["-1"]);
        refused(
            &p,
            &["--scenario", "constant", "--scenario-file", "x.json"],
            &["--scenario"],
        );
    }
    for p in table1_programs() {
        refused(&p, &["--bogus", "1"], &["--bogus"]);
        refused(&p, &["--seeds", "0"], &["--seeds", "0"]);
        refused(
            &p,
            &["--seeds", "18446744073709551615"],
            &["--seeds", "10000"],
        );
        refused(&p, &["--jobs", "0"], &["--jobs"]);
        refused(&p, &["--format", "text"], &["--format", "markdown"]);
    }
}

#[test]
fn options_the_law_does_not_have_are_refused() {
    for p in formation_programs() {
        refused(&p, &["--law", "bf12", "--mu", "5"], &["--mu", "bf12"]);
        refused(
            &p,
            &["--law", "9", "--p-form", "printed"],
            &["--p-form", "9"],
        );
        refused(
            &p,
            &["--law", "9", "--policy", "restart"],
            &["--policy", "9"],
        );
        refused(
            &p,
            &["--law", "ppc1", "--policy", "reject"],
            &["--policy", "ppc1"],
        );
    }
}

#[test]
fn bad_values_reach_the_validators_with_their_names() {
    for p in formation_programs() {
        // Negative numbers are values, and the law's own check names the parameter.
        refused(&p, &["--mu", "-0.5"], &["mu", "-0.5", "(0, 1]"]);
        refused(&p, &["--gain", "rho=-1"], &["rho", "-1", "> 0"]);
        refused(&p, &["--t-end", "-5"], &["t_end", "-5"]);
    }
}

/// The measurement programs (`instructions`, `link_measure`, `noise_sequence`) answer `--help`
/// and `-h` with their usage and exit 0, and refuse a bad argument with exit 2.
#[test]
fn measurement_programs_answer_help() {
    for name in ["instructions", "link_measure", "noise_sequence"] {
        let Some(exe) = example(name) else { continue };
        for flag in ["--help", "-h"] {
            let out = Command::new(&exe).arg(flag).output().unwrap();
            assert!(out.status.success(), "{name} {flag}: {out:?}");
            assert!(text(&out.stdout).contains("Usage:"), "{name} {flag}");
        }
        let out = Command::new(&exe).arg("--bogus").output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{name} --bogus: {out:?}");
    }
}

/// A report that cannot be written (here a full device) is an output error, exit status 1 with
/// its cause, not a panic (status 101), in every program that prints one.
#[test]
fn a_report_that_cannot_be_written_exits_1_naming_stdout() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // no /dev/full on this system
    };
    for args in [
        &["run", "--t-end", "25", "--format", "json"][..],
        &["run", "--t-end", "25", "--format", "text"][..],
        &[
            "table1",
            "--seeds",
            "1",
            "--scenario",
            "constant",
            "--quiet",
        ][..],
        &["ibvs", "--t-end", "1", "--format", "json"][..],
        &["landing", "--quiet"][..],
        &["landing", "--format", "json", "--quiet"][..],
        &[
            "landing",
            "--controller",
            "lin2022",
            "--t-end",
            "1",
            "--quiet",
        ][..],
        &[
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
        ][..],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_asmc"))
            .args(args)
            .stdout(full.try_clone().unwrap())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("cannot write the report to stdout"),
            "{args:?}: {err}"
        );
    }
}
