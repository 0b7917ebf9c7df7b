//! Scenario and gains files: the shipped files are the paper's values, every kind of bad file
//! is rejected with the field, the value and the rule, and a variant file runs.

use asmc_examples::designs::{formation_plant, gain_defaults, run_design};
use asmc_examples::scenario::{
    design_key, design_of_key, figure_stem, FileError, GainsFile, RunSettings, ScenarioFile,
    CONSTANT_JSON, DESIGN_KEYS, VARYING_JSON,
};
use asmc_examples::table::{run_table, run_table_files, write_table_figures};
use asmc_examples::{Design, GainOverrides, RunResult, RunSpec};
use asmc_plants::formation::{ActuatorMode, FormationParams, LeaderProfile, Scenario};
use std::collections::BTreeMap;
use std::path::PathBuf;

const SCENARIOS: [Scenario; 2] = [Scenario::Constant, Scenario::Varying];
const MODES: [ActuatorMode; 3] = [ActuatorMode::Lag, ActuatorMode::Gain, ActuatorMode::LagBeta];

fn shipped(s: Scenario) -> &'static str {
    match s {
        Scenario::Constant => CONSTANT_JSON,
        Scenario::Varying => VARYING_JSON,
    }
}

/// `json` with the first occurrence of `from` replaced by `to` (which must occur).
fn edit(json: &str, from: &str, to: &str) -> String {
    assert!(json.contains(from), "`{from}` is in the file");
    json.replacen(from, to, 1)
}

fn field_error(e: FileError) -> (String, String, String) {
    match e {
        FileError::Field { field, value, rule } => (field, value, rule),
        other => panic!("expected a field error, got {other:?}"),
    }
}

fn rejected(json: &str) -> (String, String, String) {
    field_error(ScenarioFile::parse(json).expect_err("the file is rejected"))
}

fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("asmc-scenario-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A short run (25 s, metrics over the last 20 s) of `design` on `spec`.
fn short(design: &Design, gains: &GainOverrides, spec: &RunSpec) -> RunResult {
    let spec = RunSpec {
        t_end: 25.0,
        ..*spec
    };
    run_design::<f64>(design, gains, &spec).unwrap()
}

#[test]
fn shipped_scenarios_are_the_papers() {
    for s in SCENARIOS {
        // The shipped file against values built independently of it (the plant's and the
        // run's constructors), not against another parse of the same text.
        let f = ScenarioFile::builtin(s);
        assert_eq!(f.name, s.name());
        assert_eq!(f.plant, FormationParams::paper(s, ActuatorMode::Lag));
        for mode in MODES {
            let g = f.clone().with_actuator(mode);
            assert_eq!(g.plant, FormationParams::paper(s, mode));
            // A file assembled from the constructors is recognised as the paper's scenario.
            let assembled = ScenarioFile {
                name: "assembled".to_string(),
                plant: FormationParams::paper(s, mode),
                run: RunSettings::of(&RunSpec::paper(s, mode, 1)),
            };
            assert_eq!(assembled.paper_scenario(), Some(s));
            for seed in [1, 7] {
                let paper = RunSpec::paper(s, mode, seed);
                assert_eq!(
                    g.spec(seed),
                    RunSpec {
                        plant: Some(FormationParams::paper(s, mode)),
                        ..paper
                    }
                );
                assert_eq!(g.run, RunSettings::of(&paper));
                assert_eq!(
                    formation_plant::<f64>(&g.spec(seed)).unwrap(),
                    formation_plant::<f64>(&paper).unwrap()
                );
                assert_eq!(
                    formation_plant::<f32>(&g.spec(seed)).unwrap(),
                    formation_plant::<f32>(&paper).unwrap()
                );
            }
        }
    }
}

#[test]
fn shipped_scenarios_round_trip() {
    for s in SCENARIOS {
        let f = ScenarioFile::builtin(s);
        let again = ScenarioFile::parse(&serde_json::to_string_pretty(&f).unwrap()).unwrap();
        assert_eq!(again, f);
        let v: serde_json::Value = serde_json::from_str(shipped(s)).unwrap();
        assert_eq!(
            serde_json::to_value(&f).unwrap(),
            v,
            "nothing in the file is dropped"
        );
    }
}

#[test]
fn a_built_in_scenario_runs_exactly_as_the_papers_spec() {
    for s in SCENARIOS {
        let d = Design::Law9 { mu: 1.0 };
        let g = GainOverrides::default();
        let a = short(&d, &g, &ScenarioFile::builtin(s).spec(2));
        let b = short(&d, &g, &RunSpec::paper(s, ActuatorMode::Lag, 2));
        assert_eq!(a.trace, b.trace);
        assert_eq!(a.metrics, b.metrics);
        assert!(a.metrics.is_some());
    }
}

#[test]
fn shipped_gains_are_the_defaults() {
    // The shipped file against the designs' own defaults (built without the file).
    let file = GainsFile::paper();
    assert_eq!(file, GainsFile::defaults());
    let keys: Vec<&str> = file.designs.keys().map(String::as_str).collect();
    let mut all = DESIGN_KEYS.to_vec();
    all.sort_unstable();
    assert_eq!(keys, all, "every design has its gains in the file");
    for key in DESIGN_KEYS {
        let d = design_of_key(key).unwrap();
        assert_eq!(design_key(&d), key);
        let defaults: BTreeMap<String, f64> = gain_defaults(&d)
            .unwrap()
            .into_iter()
            .filter(|(n, _)| n != "mu")
            .collect();
        assert_eq!(file.designs[key], defaults, "{key}");
    }
}

#[test]
fn applying_the_shipped_gains_changes_nothing() {
    let file = GainsFile::paper();
    for d in Design::all() {
        let g = file.overrides(&d);
        assert!(!g.is_empty());
        let spec = RunSpec::paper(Scenario::Varying, ActuatorMode::Lag, 3);
        let a = short(&d, &g, &spec);
        let b = short(&d, &GainOverrides::default(), &spec);
        assert_eq!(a.trace, b.trace, "{}", d.label());
        assert_eq!(a.stop_detail, b.stop_detail);
    }
    // The configuration's `mu` is not in the file, so both rows of (9) keep theirs.
    assert!(!file.designs["law9"].contains_key("mu"));
}

#[test]
fn malformed_json_reports_line_and_column() {
    let json = edit(CONSTANT_JSON, "\"tau\": 0.15,", "\"tau\": 0.15");
    let delay_line = json.lines().position(|l| l.contains("\"delay\"")).unwrap() + 1;
    match ScenarioFile::parse(&json).unwrap_err() {
        FileError::Json {
            line,
            column,
            message,
        } => {
            assert_eq!(line, delay_line);
            assert!(column > 0);
            assert!(message.contains("expected"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    let e = ScenarioFile::parse("{\"name\": \"x\",\n  \"plant\": [}").unwrap_err();
    assert!(matches!(e, FileError::Json { line: 2, .. }), "{e:?}");
    assert!(e.to_string().contains("line 2, column"), "{e}");
    // Gains files too.
    let e = GainsFile::parse("{\"law9\": {\"rho\": 100,}}").unwrap_err();
    assert!(matches!(e, FileError::Json { line: 1, .. }), "{e:?}");
}

#[test]
fn out_of_range_values_name_field_value_and_rule() {
    let cases: &[(Scenario, &str, &str, &str, &str, &str)] = &[
        (
            Scenario::Constant,
            "\"tau\": 0.15",
            "\"tau\": -0.15",
            "plant.actuator.tau",
            "-0.15",
            "> 0",
        ),
        (
            Scenario::Constant,
            "\"delay\": 0.05",
            "\"delay\": -1",
            "plant.actuator.delay",
            "-1",
            ">= 0",
        ),
        (
            Scenario::Constant,
            "\"fs\": 30.0",
            "\"fs\": 0",
            "run.fs",
            "0",
            "> 0",
        ),
        (
            Scenario::Constant,
            "\"t_end\": 120.0",
            "\"t_end\": -5",
            "run.t_end",
            "-5",
            "> 0",
        ),
        (
            Scenario::Constant,
            "\"window\": 20.0",
            "\"window\": 150",
            "run.window",
            "150",
            "< t_end",
        ),
        (
            Scenario::Constant,
            "\"noise_std\": 0.000819000819000819",
            "\"noise_std\": -0.001",
            "run.noise_std",
            "-0.001",
            ">= 0",
        ),
        (
            Scenario::Constant,
            "\"z_i\": 0.25",
            "\"z_i\": 0",
            "plant.camera.z_i",
            "0",
            "> 0",
        ),
        (
            Scenario::Constant,
            "\"delta1\": [-0.38, -0.47]",
            "\"delta1\": [0.38, -0.47]",
            "plant.camera.delta1[0]",
            "0.38",
            "< 0",
        ),
        (
            Scenario::Constant,
            "\"pi_d\": [-0.016, 0.17]",
            "\"pi_d\": [-0.016, -0.17]",
            "plant.camera.pi_d[1]",
            "-0.17",
            "> 0",
        ),
        (
            Scenario::Varying,
            "\"t_step\": 39.0",
            "\"t_step\": -39",
            "plant.leader.Step.t_step",
            "-39",
            "> 0",
        ),
        (
            Scenario::Constant,
            "\"limits\": null",
            "\"limits\": [-0.3, 1.0]",
            "plant.actuator.limits[0]",
            "-0.3",
            "> 0",
        ),
        (
            Scenario::Constant,
            "\"amplitude\": 0.25",
            "\"amplitude\": 0.8",
            "plant.actuator.beta.mean - |plant.actuator.beta.amplitude|",
            "-0.05",
            "> 0",
        ),
        (
            Scenario::Constant,
            "\"x\": 1.2",
            "\"x\": -1.2",
            "plant.initial.x",
            "-1.2",
            "> 0",
        ),
        (
            Scenario::Constant,
            "\"y\": 0.2",
            "\"y\": 1.0",
            "plant.initial (which gives x(0)[0] = pi(0)[0] - pi_d[0])",
            "0.849",
            "in the open box",
        ),
    ];
    for (s, from, to, field, value, rule) in cases {
        let (f, v, r) = rejected(&edit(shipped(*s), from, to));
        assert_eq!(f, *field, "{to}");
        assert!(v.starts_with(value), "{to}: value {v}");
        assert!(r.contains(rule), "{to}: rule {r}");
        let msg = ScenarioFile::parse(&edit(shipped(*s), from, to))
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains(field) && msg.contains(&v) && msg.contains(&r),
            "{msg}"
        );
    }
}

#[test]
fn unknown_missing_and_mistyped_fields_are_rejected() {
    let c = CONSTANT_JSON;
    let (f, v, r) = rejected(&edit(c, "\"tau\": 0.15", "\"taux\": 0.15"));
    assert_eq!((f.as_str(), v.as_str()), ("plant.actuator.taux", "0.15"));
    assert!(r.contains("tau") && r.contains("delay"), "{r}");
    let (f, _, r) = rejected(&edit(c, "\"name\"", "\"colour\": 1, \"name\""));
    assert_eq!(f, "colour");
    assert!(r.contains("top-level") && r.contains("plant"), "{r}");
    let (f, _, _) = rejected(&edit(c, "\"t_end\"", "\"t_ned\": 1, \"t_end\""));
    assert_eq!(f, "run.t_ned");
    let (f, _, r) = rejected(&edit(c, "\"Constant\"", "\"Circle\""));
    assert_eq!(f, "plant.leader.Circle");
    assert!(r.contains("Constant") && r.contains("Step"), "{r}");
    let (f, _, _) = rejected(&edit(c, "\"w\": 0.07", "\"w\": 0.07, \"w1\": 0"));
    assert_eq!(f, "plant.leader.Constant.w1");
    let (f, v, r) = rejected(&edit(c, "\"mode\": \"Lag\"", "\"mode\": \"Fast\""));
    assert_eq!(
        (f.as_str(), v.as_str()),
        ("plant.actuator.mode", "\"Fast\"")
    );
    assert!(r.contains("Gain") && r.contains("LagBeta"), "{r}");
    let (f, v, r) = rejected(&edit(c, "\"tau\": 0.15", "\"tau\": \"fast\""));
    assert_eq!(
        (f.as_str(), v.as_str(), r.as_str()),
        ("plant.actuator.tau", "\"fast\"", "a number")
    );
    let (f, v, r) = rejected(&edit(c, "\"pi_d\": [-0.016, 0.17]", "\"pi_d\": [0.17]"));
    assert_eq!((f.as_str(), v.as_str()), ("plant.camera.pi_d", "[0.17]"));
    assert!(r.contains("array of 2 numbers"), "{r}");
    let (f, v, _) = rejected(&edit(c, "\"noise\": true,", ""));
    assert_eq!((f.as_str(), v.as_str()), ("run.noise", "(missing)"));
    let (f, _, r) = rejected(&edit(c, "\"noise\": true", "\"noise\": \"on\""));
    assert_eq!((f.as_str(), r.as_str()), ("run.noise", "true or false"));
}

#[test]
fn limits_are_optional() {
    let without = edit(CONSTANT_JSON, ",\n      \"limits\": null", "");
    assert_eq!(
        ScenarioFile::parse(&without).unwrap(),
        ScenarioFile::builtin(Scenario::Constant)
    );
    let with = ScenarioFile::parse(&edit(
        CONSTANT_JSON,
        "\"limits\": null",
        "\"limits\": [0.3, 1.5]",
    ))
    .unwrap();
    let l = with.plant.actuator.limits.unwrap();
    assert_eq!((l[0], l[1]), (0.3, 1.5));
    // Velocity limits do not change which experiment this is (the robots had limits the paper
    // does not state), so Table 1's values still apply.
    assert_eq!(with.paper_scenario(), Some(Scenario::Constant));
    let mut other = with.clone();
    other.plant.initial.x = 1.0;
    assert_eq!(other.paper_scenario(), None);
}

#[test]
fn files_load_from_paths_and_report_unreadable_ones() {
    let d = tmp_dir("load");
    let p = d.join("fast.json");
    std::fs::write(&p, edit(CONSTANT_JSON, "\"b\": 0.1", "\"b\": 0.12")).unwrap();
    let f = ScenarioFile::load(&p).unwrap();
    assert_eq!(f.plant.leader, LeaderProfile::Constant { b: 0.12, w: 0.07 });
    let g = d.join("gains.json");
    std::fs::write(&g, "{\"law9\": {\"rho\": 100}}").unwrap();
    assert_eq!(GainsFile::load(&g).unwrap().designs["law9"]["rho"], 100.0);
    let missing = d.join("none.json");
    assert!(matches!(
        ScenarioFile::load(&missing),
        Err(FileError::Io { .. })
    ));
    assert!(matches!(
        GainsFile::load(&missing),
        Err(FileError::Io { .. })
    ));
    let e = ScenarioFile::named("circle").unwrap_err();
    assert!(e.to_string().contains("constant, varying"), "{e}");
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn gains_files_are_checked() {
    let (f, _, r) = field_error(GainsFile::parse("{\"law10\": {\"rho\": 1}}").unwrap_err());
    assert_eq!(f, "law10");
    assert!(r.contains("law9") && r.contains("api31"), "{r}");
    let (f, v, r) = field_error(GainsFile::parse("{\"law9\": {\"rhoo\": 100}}").unwrap_err());
    assert_eq!((f.as_str(), v.as_str()), ("law9.rhoo", "100"));
    assert!(r.contains("rho") && r.contains("Kbar0"), "{r}");
    let (f, v, r) = field_error(GainsFile::parse("{\"law9\": {\"eta\": -1}}").unwrap_err());
    assert_eq!(
        (f.as_str(), v.as_str(), r.as_str()),
        ("law9.eta", "-1", "> 0")
    );
    let (f, v, r) = field_error(GainsFile::parse("{\"ptpb13\": {\"Tc\": \"x\"}}").unwrap_err());
    assert_eq!(
        (f.as_str(), v.as_str(), r.as_str()),
        ("ptpb13.Tc", "\"x\"", "a number")
    );
    let (f, _, _) = field_error(GainsFile::parse("{\"bf12\": 3}").unwrap_err());
    assert_eq!(f, "bf12");
    assert!(GainsFile::parse("[1]").is_err());
    assert_eq!(GainsFile::parse("{}").unwrap(), GainsFile::default());
}

#[test]
fn command_line_gains_win_over_the_file() {
    let file = GainsFile::parse("{\"law9\": {\"rho\": 100, \"eta\": 0.05}}").unwrap();
    let d = Design::Law9 { mu: 1.0 };
    let mut cli = GainOverrides::default();
    cli.push_arg("rho=200").unwrap();
    let g = file.overrides_then(&d, &cli);
    let last_rho = g
        .entries()
        .iter()
        .rev()
        .find(|(n, _)| n == "rho")
        .unwrap()
        .1;
    assert_eq!(last_rho, 200.0);
    assert!(file.overrides(&Design::Ppc1).is_empty());
    // A variant gain changes the run.
    let spec = RunSpec::paper(Scenario::Constant, ActuatorMode::Lag, 1);
    let a = short(&d, &file.overrides(&d), &spec);
    let b = short(&d, &GainOverrides::default(), &spec);
    assert_ne!(a.trace, b.trace);
}

#[test]
fn a_variant_scenario_runs_and_differs() {
    let faster = ScenarioFile::parse(&edit(
        &edit(CONSTANT_JSON, "\"b\": 0.1", "\"b\": 0.12"),
        "\"name\": \"constant\"",
        "\"name\": \"faster leader\"",
    ))
    .unwrap();
    assert_eq!(faster.paper_scenario(), None);
    let d = Design::Law9 { mu: 1.0 };
    let g = GainOverrides::default();
    let a = short(&d, &g, &faster.spec(1));
    let b = short(&d, &g, &ScenarioFile::builtin(Scenario::Constant).spec(1));
    assert!(a.held() && b.held());
    assert_ne!(a.trace, b.trace);
    assert_ne!(a.metrics, b.metrics);
    let lead = |r: &RunResult| r.trace.last().unwrap().leader;
    assert!(lead(&a) != lead(&b), "the leader moves faster");
    // The settings come from the file too.
    let coarse = ScenarioFile::parse(&edit(
        &edit(CONSTANT_JSON, "\"fs\": 30.0", "\"fs\": 15.0"),
        "\"t_end\": 120.0",
        "\"t_end\": 30.0",
    ))
    .unwrap();
    let r = run_design::<f64>(&d, &g, &coarse.spec(1)).unwrap();
    assert_eq!(r.trace.len(), 451, "30 s at 15 Hz");
}

#[test]
fn run_design_rejects_a_bad_spec() {
    let spec = RunSpec {
        fs: 0.0,
        ..RunSpec::paper(Scenario::Constant, ActuatorMode::Lag, 1)
    };
    let e =
        run_design::<f64>(&Design::Law9 { mu: 1.0 }, &GainOverrides::default(), &spec).unwrap_err();
    assert_eq!((e.name.as_str(), e.value.as_str()), ("fs", "0"));
}

fn short_file(base: Scenario, name: &str) -> ScenarioFile {
    let mut f = ScenarioFile::builtin(base);
    f.name = name.into();
    f.run.t_end = 25.0;
    f
}

#[test]
fn table_of_files_is_job_count_independent_and_marks_variants() {
    let designs = [
        Design::Law9 { mu: 1.0 },
        Design::Ptpb13 {
            policy: asmc_core::BarrierPolicy::RestartReference,
        },
    ];
    let scenarios = [
        short_file(Scenario::Constant, "c25"),
        short_file(Scenario::Varying, "v25"),
    ];
    let gains = GainsFile::parse("{\"law9\": {\"rho\": 300}}").unwrap();
    let seeds = [1, 2];
    let json = |jobs| {
        serde_json::to_string(
            &run_table_files(&designs, &scenarios, &seeds, None, &gains, jobs).unwrap(),
        )
        .unwrap()
    };
    let one = json(1);
    assert_eq!(one, json(2));
    assert_eq!(one, json(3));
    let rows = run_table_files(
        &designs,
        &scenarios,
        &seeds,
        Some(ActuatorMode::Gain),
        &gains,
        2,
    )
    .unwrap();
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[1].scenario, "v25");
    assert!(rows
        .iter()
        .all(|r| r.paper == asmc_examples::designs::PaperEntry::NotReported));
    assert!(rows
        .iter()
        .all(|r| r.runs.iter().all(|x| x.spec.actuator == ActuatorMode::Gain)));
    // The built-in scenarios keep the paper's column.
    let paper = run_table(
        &[Design::Law9 { mu: 1.0 }],
        &[Scenario::Constant],
        &[1],
        ActuatorMode::Lag,
        1,
    );
    assert!(matches!(
        paper[0].paper,
        asmc_examples::designs::PaperEntry::Value(..)
    ));
}

#[test]
fn table_reports_a_bad_gain_instead_of_panicking() {
    let mut gains = GainsFile::default();
    gains
        .designs
        .insert("law9".into(), BTreeMap::from([("eta".to_string(), -1.0)]));
    let e = run_table_files(
        &[Design::Law9 { mu: 1.0 }],
        &[short_file(Scenario::Constant, "c25")],
        &[1],
        None,
        &gains,
        2,
    )
    .unwrap_err();
    assert_eq!((e.scenario.as_str(), e.error.name.as_str()), ("c25", "eta"));
    assert!(e.to_string().contains("(9) mu=1"), "{e}");
}

#[test]
fn table_figures_are_written_for_seed_one_of_every_row() {
    let d = tmp_dir("figures");
    let rows = run_table_files(
        &[Design::Law9 { mu: 1.0 }, Design::Law19 { mu: 1.0 }],
        &[
            short_file(Scenario::Constant, "c25"),
            short_file(Scenario::Varying, "v25"),
        ],
        &[1, 2],
        None,
        &GainsFile::default(),
        2,
    )
    .unwrap();
    let written = write_table_figures(&rows, 1, &d).unwrap();
    assert_eq!(written.len(), 4);
    assert!(written.contains(&d.join(format!("{}.svg", figure_stem("(9) mu=1", "c25", 1)))));
    assert!(d.join("9_mu_1_v25_seed1.svg").is_file());
    assert!(d.join("19_mu_1_c25_seed1.svg").is_file());
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn arrays_and_objects_are_read_only_in_their_own_form() {
    let c = CONSTANT_JSON;
    // Too long an array is named like too short a one.
    let (f, v, r) = rejected(&edit(
        c,
        "\"pi_d\": [-0.016, 0.17]",
        "\"pi_d\": [-0.016, 0.17, 1]",
    ));
    assert_eq!(
        (f.as_str(), v.as_str()),
        ("plant.camera.pi_d", "[-0.016,0.17,1]")
    );
    assert!(r.contains("array of 2 numbers"), "{r}");
    let (f, v, r) = rejected(&edit(c, "\"limits\": null", "\"limits\": 5"));
    assert_eq!((f.as_str(), v.as_str()), ("plant.actuator.limits", "5"));
    assert!(r.contains("array of 2 numbers"), "{r}");
    let (f, _, r) = rejected(&edit(
        c,
        "\"pi_d\": [-0.016, 0.17]",
        "\"pi_d\": [-0.016, \"a\"]",
    ));
    assert_eq!(
        (f.as_str(), r.as_str()),
        ("plant.camera.pi_d[1]", "a number")
    );
    // serde's derive would also take a struct as an array of its fields in order: refused.
    let (f, v, r) = rejected(&edit(
        c,
        "\"initial\": {\n      \"x\": 1.2,\n      \"y\": 0.2,\n      \"theta\": 0.0\n    }",
        "\"initial\": [1.2, 0.2, 0.0]",
    ));
    assert_eq!(
        (f.as_str(), v.as_str(), r.as_str()),
        ("plant.initial", "[1.2,0.2,0.0]", "an object")
    );
    let (f, _, r) = rejected("[\"constant\"]");
    assert_eq!(f, "(top level)");
    assert!(r.contains("an object") && r.contains("plant"), "{r}");
    let (f, _, r) = field_error(GainsFile::parse("[{\"rho\": 100}]").unwrap_err());
    assert_eq!(f, "(top level)");
    assert!(r.contains("law9"), "{r}");
}
