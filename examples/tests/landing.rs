//! `asmc landing`: PLASMC lands the quadrotor inside both funnels (the lab's configuration,
//! and over a range of starts and pad velocities), the report agrees with the CSV trace, the
//! two integrators agree, and bad options are refused.

use asmc_examples::landing::{
    csv_text, lin2022_csv_text, simulate_landing, simulate_lin2022, LandingRun, LandingStop,
    Lin2022Gains, PlasmcGains, StateUpdate, CSV_HEADER, LIN2022_CSV_HEADER,
};
use asmc_examples::landing_plots::{landing_figure_svg, LANDING_PANEL_TITLES};
use asmc_plants::landing::{BodyIntegrator, LandingParams};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::process::Command;

fn run_with(f: impl FnOnce(&mut LandingParams)) -> LandingRun {
    let mut p = LandingParams::lab();
    f(&mut p);
    simulate_landing(&p, &PlasmcGains::lab(), StateUpdate::Lab).unwrap()
}

/// The landing property: touchdown within 0.1 m, never clamped, both funnel ratios below 1.
fn assert_lands_inside(run: &LandingRun) -> Result<(), TestCaseError> {
    let r = &run.report;
    prop_assert_eq!(r.stop, LandingStop::Landed, "{:?}", r);
    prop_assert!(r.final_distance_m <= 0.1);
    prop_assert!(
        r.visibility_funnel_max < 1.0 && r.flow_funnel_max < 1.0,
        "{:?}",
        r
    );
    prop_assert_eq!((r.visibility_clamps, r.flow_clamps), (0, 0));
    prop_assert!(r.kappa_min > 0.0 && r.kappa_max.is_finite());
    Ok(())
}

#[test]
fn the_lab_configuration_lands_inside_both_funnels() {
    let run = run_with(|_| ());
    assert_lands_inside(&run).unwrap();
    let r = &run.report;
    let t = r.landing_time_s.unwrap();
    assert!(t > 1.0 && t < 40.0);
    // The touchdown is soft: under 0.5 m/s relative to the pad, descending.
    assert!(r.touchdown_relative_speed < 0.5 && r.touchdown_vertical_speed > 0.0);
}

/// The lab's own run of this configuration (its Octave simulation, NOISE = 0, ACTUAL = 0;
/// README "Second lab design: PLASMC landing"): the body's final state printed to 17 digits,
/// and its report's figures printed to 6 decimals.
const LAB_FINAL_STATE: [f64; 13] = [
    3.270023117236549,
    3.269617291358501,
    -0.09885934738671716,
    0.999997300666558,
    0.0006260097337048142,
    -0.0009270319193672385,
    0.0020365125186703557,
    0.5056453354513599,
    0.5008049553004766,
    0.12823846074895262,
    0.016164266728685484,
    0.20570922244251796,
    -0.00340038516829576,
];

/// The composed PLASMC with the lab's state update reproduces the lab's run: the same landing
/// sample, the final state within 5e-11 (the largest difference over the run is 8.1e-12, a body
/// rate), the report's figures within their printed rounding.
#[test]
fn the_lab_update_reproduces_the_labs_own_run() {
    let run = run_with(|_| ());
    let r = &run.report;
    assert_eq!(r.samples, 654);
    assert!((r.landing_time_s.unwrap() - 6.53).abs() < 1e-12);
    for (k, (a, b)) in run.final_state.iter().zip(LAB_FINAL_STATE).enumerate() {
        assert!((a - b).abs() < 5e-11, "state[{k}]: {a} vs the lab's {b}");
    }
    for (ours, lab) in [
        (r.final_distance_m, 0.099095),
        (r.touchdown_relative_speed, 0.128365),
        (r.visibility_funnel_max, 0.631310),
        (r.flow_funnel_max, 0.487313),
        (r.kappa_min, 0.073105),
        (r.kappa_max, 0.165492),
    ] {
        assert!((ours - lab).abs() <= 5e-7, "{ours} vs the lab's {lab}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Starts 6-7 m above the pad within 2.5 m horizontally, or 4-7 m above it within 1.5 m,
    /// pad velocities within 0.5 m/s per axis: PLASMC lands inside both funnels (the ratios
    /// reached 0.62 and 0.43 over 400 random starts, the flow's 0.475 at the second range's
    /// corners, 4 m up, 1.5 m out, the pad moving away). Lower and
    /// farther out it does not always: the earlier range, 4-7 m up within 2.5 m, failed at
    /// `(-2.37, 0, -4)`, and from `(-3, 1, -6)` too the visibility error leaves its funnel
    /// (`examples/tests/landing_limits.rs`; README).
    #[test]
    fn lands_inside_both_funnels_over_starts_and_pad_velocities(
        (x, y, z) in prop_oneof![
            (-2.5f64..2.5, -2.5f64..2.5, -7.0f64..-6.0),
            (-1.5f64..1.5, -1.5f64..1.5, -7.0f64..-4.0),
        ],
        vx in -0.5f64..0.5, vy in -0.5f64..0.5,
    ) {
        let run = run_with(|p| {
            p.initial_position = Vector3::new(x, y, z);
            p.target.velocity = Vector3::new(vx, vy, 0.0);
        });
        assert_lands_inside(&run)?;
    }
}

/// The report's numbers are those of the CSV trace: the last row's time is the landing time,
/// the funnel maxima and the gain's range are the columns' extremes.
#[test]
fn the_report_agrees_with_the_csv() {
    let run = run_with(|_| ());
    let text = csv_text(&run);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.join(","), CSV_HEADER);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), run.report.samples);
    let r = &run.report;
    assert_eq!(rows.last().unwrap()[col("t")], r.landing_time_s.unwrap());
    let ratio = |e: &str, p: &str| {
        rows.iter()
            .map(|row| (row[col(e)] / row[col(p)]).abs())
            .fold(0.0, f64::max)
    };
    let vis = ratio("e1x", "p1x").max(ratio("e1y", "p1y"));
    let flow = ratio("e2x", "p2x")
        .max(ratio("e2y", "p2y"))
        .max(ratio("e2z", "p2z"));
    assert_eq!(vis, r.visibility_funnel_max);
    assert_eq!(flow, r.flow_funnel_max);
    let kappa0 = PlasmcGains::lab().kappa0;
    let kappas = rows
        .iter()
        .flat_map(|row| ["kappa_x", "kappa_y", "kappa_z"].map(|k| row[col(k)]))
        .chain(kappa0.iter().copied());
    let lo = kappas.clone().fold(f64::INFINITY, f64::min);
    let hi = kappas.fold(f64::NEG_INFINITY, f64::max);
    assert_eq!((lo, hi), (r.kappa_min, r.kappa_max));
    // The pad column is the pad's motion (0.5, 0.5, 0) m/s.
    let last = rows.last().unwrap();
    assert_eq!(last[col("tx")], 0.5 * last[col("t")]);
}

/// RK4 instead of the lab's RK5 changes the landing by little: the same landing sample, every
/// state component within 5e-7 over the run (1.2e-7 measured: the two methods' truncation
/// errors at one step per 10 ms period, not rounding).
#[test]
fn the_integrators_agree() {
    let a = run_with(|_| ());
    let b = run_with(|p| p.integrator = BodyIntegrator::Rk4);
    assert_eq!(a.report.samples, b.report.samples);
    let worst = a
        .trace
        .iter()
        .zip(&b.trace)
        .flat_map(|(x, y)| x.state.iter().zip(&y.state).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max);
    assert!(worst > 1e-8 && worst < 5e-7, "{worst}");
}

/// asmc's own state update (forward Euler of the surface integral and of `kappa`, the
/// sample's `kappa` in its command) instead of the lab's also lands inside both funnels, and
/// its path differs from the lab-update path by less than a millimetre: the only difference
/// between the two runs is how the controller's state advances.
#[test]
fn asmc_state_update_lands_close_to_the_lab_update() {
    let lab = run_with(|_| ());
    let own = simulate_landing(
        &LandingParams::lab(),
        &PlasmcGains::lab(),
        StateUpdate::Asmc,
    )
    .unwrap();
    assert_lands_inside(&own).unwrap();
    let worst = lab
        .trace
        .iter()
        .zip(&own.trace)
        .map(|(a, b)| {
            (0..3)
                .map(|k| (a.state[k] - b.state[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max);
    assert!(worst > 1e-6 && worst < 1e-3, "{worst}");
}

#[test]
fn the_figure_has_its_panels() {
    let run = run_with(|_| ());
    let svg = landing_figure_svg(&run).unwrap();
    for title in LANDING_PANEL_TITLES {
        assert!(svg.contains(title), "missing {title}");
    }
    assert!(svg.matches("<polyline").count() >= 2 + 6 + 9 + 4);
}

fn asmc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_asmc"))
        .arg("landing")
        .args(args)
        .output()
        .unwrap()
}

/// The report's first line names the run's start and pad velocity (it once printed the lab's
/// for every run), and calls them the lab's first configuration only when they are.
#[test]
fn the_report_heading_names_the_runs_start_and_pad_velocity() {
    let first_line = |args: &[&str]| {
        let out = asmc(args);
        assert!(out.status.success(), "{args:?}");
        String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_string()
    };
    assert_eq!(
        first_line(&["--quiet"]),
        "PLASMC landing from (-2, -2, -5) m, the pad moving at (0.5, 0.5, 0) m/s (the lab's first configuration)"
    );
    assert_eq!(
        first_line(&[
            "--quiet",
            "--initial=1.5,0,-6",
            "--target-velocity=0,-0.25,0"
        ]),
        "PLASMC landing from (1.5, 0, -6) m, the pad moving at (0, -0.25, 0) m/s"
    );
    // Another setting than the start and the pad's velocity is not the lab's configuration.
    assert_eq!(
        first_line(&["--quiet", "--integrator", "rk4"]),
        "PLASMC landing from (-2, -2, -5) m, the pad moving at (0.5, 0.5, 0) m/s"
    );
    assert_eq!(
        first_line(&["--quiet", "--controller", "lin2022", "--target-velocity=0,0,0"]),
        "Lin 2022 PPC baseline (the lab's gains) from (-2, -2, -5) m, the pad moving at (0, 0, 0) m/s"
    );
}

#[test]
fn the_subcommand_reports_and_writes_its_csv() {
    let dir = std::env::temp_dir().join(format!("asmc-landing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let out = asmc(&[
        "--format",
        "json",
        "--quiet",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["stop"], "landed");
    for key in [
        "landing_time_s",
        "final_distance_m",
        "touchdown_relative_speed",
        "visibility_funnel_max",
        "flow_funnel_max",
        "kappa_min",
        "kappa_max",
    ] {
        assert!(v[key].is_number(), "missing {key}: {v}");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text, csv_text(&run_with(|_| ())));
    let md = asmc(&[]);
    assert!(String::from_utf8_lossy(&md.stdout).contains("| landing time | "));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_options_are_refused() {
    for (args, needle) in [
        (&["--fs", "0"][..], "--fs"),
        (&["--fs", "nan"][..], "--fs"),
        (&["--t-end=-1"][..], "--t-end"),
        (&["--initial=0,0,1"][..], "--initial"),
        (&["--initial=0,0"][..], "--initial"),
        (&["--target-velocity=1,x,0"][..], "--target-velocity"),
        (&["--integrator", "euler"][..], "--integrator"),
        (&["--csv", "/"][..], "--csv"),
        (&["--format", "yaml"][..], "--format"),
    ] {
        let out = asmc(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// The Lin 2022 baseline as the lab configures it does not land here, in the lab's own run
/// either: it trails the pad and stops on the acceleration bound at the sample of t = 38.79 s
/// (3879 periods run, as in the lab's Octave run), 0.47 m from the pad, never clamped.
#[test]
fn the_lin2022_baseline_stops_where_the_labs_does() {
    let run = simulate_lin2022(&LandingParams::lab(), &Lin2022Gains::lab()).unwrap();
    let r = &run.report;
    assert_eq!(r.stop, LandingStop::AccelerationBound);
    assert_eq!(r.samples, 3879);
    assert_eq!(r.landing_time_s, None);
    assert_eq!(r.clamped_samples, 0);
    assert!(
        (r.final_distance_m - 0.47).abs() < 0.005,
        "{}",
        r.final_distance_m
    );
    assert!(r.position_funnel_max < 1.0 && r.velocity_funnel_max < 1.0);
    // The lab's state at t = 38.79 s (its X_DS column 3880): position, then velocity. Within
    // 1e-6, not to rounding: the funnels' p(t) is the same function written differently
    // (asmc's convex combination with expm1), and its 1e-16 differences grow with the loop's
    // gain as the funnels narrow (2e-15 at 20 s, 2e-11 at 35 s, 2e-8 in velocity at the end).
    let lab = [
        19.063008396088524,
        19.06267988705943,
        -0.016814832655709308,
        0.2519066299139413,
        0.25056839710568934,
        -0.10277363314964774,
    ];
    let ours = [0, 1, 2, 7, 8, 9].map(|k| run.final_state[k]);
    for (k, (a, b)) in ours.iter().zip(lab).enumerate() {
        assert!((a - b).abs() < 1e-6, "{k}: {a} vs the lab's {b}");
    }
    let text = lin2022_csv_text(&run);
    assert_eq!(text.lines().next(), Some(LIN2022_CSV_HEADER));
    assert_eq!(text.lines().count(), 3880);
}

#[test]
fn lin2022_refuses_plasmc_only_options() {
    for (args, needle) in [
        (
            &["--controller", "lin2022", "--state-update", "lab"][..],
            "--state-update",
        ),
        (
            &["--controller", "lin2022", "--plots", "/tmp"][..],
            "--plots",
        ),
    ] {
        let out = asmc(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(needle));
    }
    let out = asmc(&[
        "--controller",
        "lin2022",
        "--format",
        "json",
        "--t-end",
        "2",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["stop"], "timed_out");
}
