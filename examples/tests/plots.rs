//! The run figures: a short law (9) run and a run that loses the feature are written as SVG
//! with the four panels, one polyline per data series, and the loss marker when lost.

use asmc_examples::designs::run_design;
use asmc_examples::plots::{
    run_figure_svg, write_run_figures, FigureOptions, LOSS_LABEL, PANEL_TITLES,
};
use asmc_examples::{Design, GainOverrides, RunResult, RunSpec};
use asmc_plants::formation::{ActuatorMode, Scenario};
use std::path::PathBuf;

/// The paper's box on `x = pi - pi_d`.
const LOWER: [f64; 2] = [-0.38, -0.47];
const UPPER: [f64; 2] = [0.40, 0.11];

fn temp_dir(name: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    std::env::temp_dir().join(format!("asmc-plots-{name}-{}-{nanos}", std::process::id()))
}

/// The `<polyline>` elements with at least `min_points` vertices: the data series (legend
/// samples and dashed-line pieces have two).
fn long_polylines(svg: &str, min_points: usize) -> usize {
    svg.split("<polyline")
        .skip(1)
        .filter(|el| {
            let Some(start) = el.find("points=\"") else {
                return false;
            };
            let rest = &el[start + 8..];
            let pts = &rest[..rest.find('"').unwrap_or(rest.len())];
            pts.split_whitespace().count() >= min_points
        })
        .count()
}

fn write_and_check(r: &RunResult, name: &str) -> String {
    let dir = temp_dir(name);
    let files = write_run_figures(r, LOWER, UPPER, &dir, name).unwrap();
    assert_eq!(files.len(), 1, "one SVG per run");
    let path = &files[0];
    assert!(path.exists(), "{path:?}");
    assert_eq!(path.extension().and_then(|e| e.to_str()), Some("svg"));
    let svg = std::fs::read_to_string(path).unwrap();
    let head = svg.trim_start();
    assert!(
        head.starts_with("<svg") || head.starts_with("<?xml"),
        "not an SVG: {}",
        &head[..head.len().min(80)]
    );
    assert!(svg.trim_end().ends_with("</svg>"), "unterminated SVG");
    for title in PANEL_TITLES {
        assert!(svg.contains(title), "missing panel title `{title}`");
    }
    let caption = format!(
        "Controller {} \u{2014} {} leader velocity \u{2014} actuator {}",
        r.design,
        r.spec.scenario.name(),
        r.spec.actuator.name()
    );
    assert!(svg.contains(&caption), "caption line 1: `{caption}`");
    let stop = format!("stop: {}", r.stop_reason);
    assert!(svg.contains(&stop), "caption line 2: `{stop}`");
    for label in [
        "leader", "follower", "\u{394}u", "\u{394}v", "\u{394}x", "\u{394}y",
    ] {
        assert!(svg.contains(label), "missing legend `{label}`");
    }
    assert!(svg.contains("b_cmd (m/s)"), "axis of b_cmd");
    assert!(svg.contains("\u{3C9}_cmd (rad/s)"), "axis of w_cmd");
    // Eight data series, each one polyline through (nearly) every sample: leader and follower
    // paths, Delta u, Delta v, Delta x, Delta y, b_cmd, w_cmd.
    let n = r.trace.len();
    assert!(n > 100, "{n} samples");
    assert_eq!(long_polylines(&svg, n / 2), 8, "one polyline per series");
    assert!(svg.matches("<polygon").count() >= 4, "robot snapshots");
    std::fs::remove_dir_all(&dir).ok();
    svg
}

#[test]
fn short_law9_run_has_four_panels_and_no_loss_marker() {
    let spec = RunSpec {
        t_end: 40.0,
        ..RunSpec::paper(Scenario::Varying, ActuatorMode::Lag, 1)
    };
    let r = run_design::<f64>(&Design::Law9 { mu: 1.0 }, &GainOverrides::default(), &spec).unwrap();
    assert!(r.held(), "{}", r.stop_detail);
    let svg = write_and_check(&r, "law9-varying");
    assert!(!svg.contains(LOSS_LABEL), "no loss marker for a held run");
    assert!(
        svg.contains("snapshots every 10 s"),
        "40 s run: 10 s snapshots"
    );
}

/// Law (19) (no constraint map) with the time-varying actuator gain `beta(t)`, seed 1: after
/// the leader's velocity step at 39 s, `x` leaves the box through `delta2[0] = 0.4` in the
/// last RK4 step (1/120 s) of the hold that ends at the controller sample of 43.33 s
/// (1300 / 30 Hz), located there at 43.3254 s.
fn lost_run() -> RunResult {
    let spec = RunSpec::paper(Scenario::Varying, ActuatorMode::Gain, 1);
    let r =
        run_design::<f64>(&Design::Law19 { mu: 1.0 }, &GainOverrides::default(), &spec).unwrap();
    assert_eq!(r.stop_reason, "constraint_violated", "{}", r.stop_detail);
    assert!(r.constraint_violated);
    let tl = r.feature_lost_at.expect("the feature is lost");
    assert!(
        tl > 1300.0 / 30.0 - 1.0 / 120.0 && tl < 1300.0 / 30.0,
        "lost at {tl}"
    );
    assert!(
        r.stop_detail
            .starts_with("t = 43.325: constraint violated, x[0] = 0.4"),
        "{}",
        r.stop_detail
    );
    r
}

#[test]
fn lost_run_shows_the_loss_marker() {
    let r = lost_run();
    let tl = r.feature_lost_at.unwrap();
    assert!(!r.held());
    let svg = write_and_check(&r, "law19-lost");
    assert!(svg.contains(&format!("{LOSS_LABEL} (t = {tl:.2} s)")));
    assert!(
        svg.contains("stop: constraint_violated \u{2014} t = 43.325"),
        "the caption gives the stop"
    );
}

#[test]
fn measured_points_are_optional() {
    let spec = RunSpec {
        t_end: 25.0,
        ..RunSpec::paper(Scenario::Constant, ActuatorMode::Lag, 2)
    };
    let r =
        run_design::<f64>(&Design::Law9 { mu: 0.75 }, &GainOverrides::default(), &spec).unwrap();
    let plain = run_figure_svg(&r, LOWER, UPPER, &FigureOptions::default()).unwrap();
    assert_eq!(plain.matches("<circle").count(), 0);
    let opts = FigureOptions {
        measured_points: true,
        snapshot_every: Some(5.0),
        ..FigureOptions::default()
    };
    let with = run_figure_svg(&r, LOWER, UPPER, &opts).unwrap();
    assert_eq!(with.matches("<circle").count(), 2 * r.trace.len());
    assert!(with.contains("snapshots every 5 s"));
    // Snapshots at 0, 5, ..., 25 s: two triangles each, plus the legend's.
    assert_eq!(with.matches("<polygon").count(), 2 * 6 + 1);
}

/// Whether the tags of `svg` nest: every element opened is closed in order (`<?...?>`,
/// comments and self-closing elements aside). Names the first mismatch.
fn check_nesting(svg: &str) -> Result<(), String> {
    let mut open: Vec<&str> = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find('<') {
        let after = &rest[start + 1..];
        let end = after.find('>').ok_or("unterminated tag")?;
        let tag = &after[..end];
        rest = &after[end + 1..];
        if tag.starts_with('?') || tag.starts_with('!') || tag.ends_with('/') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            match open.pop() {
                Some(o) if o == name.trim() => {}
                other => return Err(format!("</{name}> closes {other:?}")),
            }
        } else {
            open.push(tag.split_whitespace().next().unwrap_or(tag));
        }
    }
    match open.as_slice() {
        [] => Ok(()),
        left => Err(format!("unclosed {left:?}")),
    }
}

/// The paper's cases (Figs. 3, 4 and 7, full length), the lost run and a 40 s run with the
/// measured points, written into one directory: every file is a well-formed SVG with the four
/// panels and its run's caption.
#[test]
fn paper_figures_are_written_as_well_formed_svgs() {
    let dir = temp_dir("paper");
    let mut runs = Vec::new();
    for (design, scenario, stem) in [
        (
            Design::Law9 { mu: 1.0 },
            Scenario::Constant,
            "fig3_law9_constant",
        ),
        (
            Design::Law9 { mu: 1.0 },
            Scenario::Varying,
            "fig4_law9_varying",
        ),
        (
            Design::Law19 { mu: 1.0 },
            Scenario::Constant,
            "fig7_law19_constant",
        ),
    ] {
        let spec = RunSpec::paper(scenario, ActuatorMode::Lag, 1);
        let r = run_design::<f64>(&design, &GainOverrides::default(), &spec).unwrap();
        let files = write_run_figures(&r, LOWER, UPPER, &dir, stem).unwrap();
        runs.push((r, files));
    }
    let r = lost_run();
    let files = write_run_figures(&r, LOWER, UPPER, &dir, "law19_lost").unwrap();
    runs.push((r, files));
    let spec = RunSpec {
        t_end: 40.0,
        ..RunSpec::paper(Scenario::Varying, ActuatorMode::Lag, 1)
    };
    let r = run_design::<f64>(&Design::Law9 { mu: 1.0 }, &GainOverrides::default(), &spec).unwrap();
    let opts = FigureOptions {
        measured_points: true,
        ..FigureOptions::default()
    };
    let files = asmc_examples::plots::write_run_figures_with(
        &r,
        LOWER,
        UPPER,
        &dir,
        "law9_varying_40s_measured",
        &opts,
    )
    .unwrap();
    runs.push((r, files));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "fig3_law9_constant.svg",
            "fig4_law9_varying.svg",
            "fig7_law19_constant.svg",
            "law19_lost.svg",
            "law9_varying_40s_measured.svg",
        ],
        "one SVG per figure, nothing else"
    );
    for (r, files) in &runs {
        assert_eq!(files.len(), 1, "{files:?}");
        let svg = std::fs::read_to_string(&files[0]).unwrap();
        let name = files[0].display();
        assert!(svg.trim_start().starts_with("<svg") || svg.trim_start().starts_with("<?xml"));
        assert!(svg.trim_end().ends_with("</svg>"), "{name}: unterminated");
        check_nesting(&svg).unwrap_or_else(|e| panic!("{name}: {e}"));
        for title in PANEL_TITLES {
            assert!(svg.contains(title), "{name}: missing panel `{title}`");
        }
        assert!(svg.contains(&r.design), "{name}: caption");
        assert_eq!(svg.contains(LOSS_LABEL), !r.held(), "{name}: loss marker");
    }
    // The measured points are drawn only where asked for.
    let circles = |k: usize| {
        std::fs::read_to_string(&runs[k].1[0])
            .unwrap()
            .matches("<circle")
            .count()
    };
    assert_eq!(circles(4), 2 * runs[4].0.trace.len());
    assert_eq!(circles(0), 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_moving_funnel_is_drawn_and_recorded() {
    let spec = RunSpec {
        t_end: 25.0,
        ..RunSpec::paper(Scenario::Constant, ActuatorMode::Lag, 1)
    };
    let ppc = run_design::<f64>(&Design::Ppc1, &GainOverrides::default(), &spec).unwrap();
    let b0 = ppc.trace[0].bounds.unwrap();
    let b_last = ppc.trace.last().unwrap().bounds.unwrap();
    // The funnel starts as the box and shrinks.
    assert!((b0[0][0] - LOWER[0]).abs() < 1e-12 && (b0[1][1] - UPPER[1]).abs() < 1e-12);
    assert!(b_last[1][1] < b0[1][1]);
    let svg = run_figure_svg(&ppc, LOWER, UPPER, &FigureOptions::default()).unwrap();
    assert!(svg.contains("funnel of the controller"));
    // A fixed box is recorded but not drawn twice; law (19) enforces no box at all.
    let law9 =
        run_design::<f64>(&Design::Law9 { mu: 1.0 }, &GainOverrides::default(), &spec).unwrap();
    assert!(law9.trace.iter().all(|s| s.bounds == Some([LOWER, UPPER])));
    let svg9 = run_figure_svg(&law9, LOWER, UPPER, &FigureOptions::default()).unwrap();
    assert!(!svg9.contains("funnel of the controller"));
    let law19 =
        run_design::<f64>(&Design::Law19 { mu: 1.0 }, &GainOverrides::default(), &spec).unwrap();
    assert!(law19.trace.iter().all(|s| s.bounds.is_none()));
}

/// `table1 --plots` writes seed 1's figures of every row with their data although the
/// campaign drops the other runs' traces: each figure holds long data series.
#[test]
fn table1_figures_have_their_traces() {
    let dir = temp_dir("table1");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_asmc"))
        .args([
            "table1", "--seeds", "2", "--quiet", "--format", "json", "--plots",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svgs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    // 9 designs x 2 scenarios, seed 1 only (figure_stem names the seed).
    assert!(svgs.len() >= 18, "{} figures", svgs.len());
    let mut long = 0;
    for p in &svgs {
        let name = p.file_name().unwrap().to_string_lossy();
        assert!(!name.contains("seed2"), "{name}: only seed 1 is drawn");
        let svg = std::fs::read_to_string(p).unwrap();
        // [12] stops within two samples, so its series are short; a dropped trace has none.
        assert!(long_polylines(&svg, 2) >= 1, "{name}: no data series");
        long += usize::from(long_polylines(&svg, 1000) >= 1);
    }
    assert!(long >= 14, "{long} figures with a long series");
    std::fs::remove_dir_all(&dir).unwrap();
}
