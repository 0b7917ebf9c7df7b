//! The `asmc tune` program: the formation's side of the `asmc-tune` crate. Its
//! [`FormationEvaluator`] runs one scenario and seed exactly as `table1` does
//! ([`run_design`]) and measures it ([`measure_run`]); its [`FormationAttack`] runs the cases of
//! the certification's neighbourhood (leader speeds, initial pose, noise seed, actuator lag,
//! delay and gain); [`tune`] parses the options, tunes, validates on the held-out seeds,
//! certifies, and writes the gains file and the report.

use crate::atomic::{check_output_dir, check_output_file, write_text_atomically};
use crate::cli::{TuneArgs, TuneLawArg};
use crate::designs::{formation_plant, gain_defaults, run_design};
use crate::gains::{barrier_knobs, barrier_params, leakage_knobs, leakage_params, Knob};
use crate::program::ProgramError;
use crate::progress::{Progress, StderrPolicy};
use crate::scenario::{design_key, image_box, GainsFile, ScenarioFile};
use crate::{Design, GainOverrides, RunResult, RunSpec};
use asmc_constraints::LogisticBox;
use asmc_core::controller::PreflightConfig;
use asmc_core::{barrier_law, leakage_law, BarrierPolicy, PForm, ParamError, Plant};
use asmc_plants::formation::{ActuatorMode, LeaderProfile};
use asmc_tune::report::{CertificationRecord, OptimiserRecord};
use asmc_tune::{
    assess, certify, measure_all, thread_pool, Attack, Comparison, Dimension, Evaluator, GainBound,
    GainRow, GainSpace, Neighbourhood, ObjectiveSpec, RunMeasure, SeedSplit, Status, TuneConfig,
    TuneReport, Verdict,
};
use std::collections::BTreeMap;

/// Samples of the sampling pre-flight a run must pass: the first hold, the one the
/// pre-flight guarantees (its later steps are hints; with them the paper's gains are refused in
/// the varying scenario, `examples/tests/preflight_paper.rs`).
pub const PREFLIGHT_STEPS: usize = 1;

/// The design `asmc tune --law` tunes (`mu = 1`; law (21) with the `thetadot` generator and
/// rejection at the barrier, as in Table 1).
pub fn tuned_design(law: TuneLawArg) -> Design {
    match law {
        TuneLawArg::Law9 => Design::Law9 { mu: 1.0 },
        TuneLawArg::Law21 => Design::Law21 {
            mu: 1.0,
            p_form: PForm::ThetaDot,
            policy: BarrierPolicy::Reject,
        },
    }
}

fn overrides(gains: &[(String, f64)]) -> GainOverrides {
    let mut g = GainOverrides::default();
    for (name, v) in gains {
        g.set(name, *v);
    }
    g
}

fn applied<P>(mut p: P, knobs: &[Knob<P>], gains: &GainOverrides) -> Result<P, ParamError> {
    for (name, v) in gains.entries() {
        let knob = knobs
            .iter()
            .find(|k| k.name == name)
            .ok_or_else(|| ParamError::new(name.clone(), *v, "a gain of the design being tuned"))?;
        (knob.set)(&mut p, *v);
    }
    Ok(p)
}

/// The sampling pre-flight ([`asmc_core::Controller::preflight`], [`PREFLIGHT_STEPS`]
/// samples) of `design` with `gains` on the plant of `spec`, from its initial state, with the
/// formation's bounds: `alpha_bar = max |b_i| / z_i` over the leader's phases and `beta_hi` the
/// actuator's largest gain (`mean + |amplitude|` of `beta(t)`, 1 for the `lag` actuator).
/// `Ok(false)`: refused; `Err`: the law refused the gains (or a design other than (9), (21)).
pub fn preflight_passes(
    design: &Design,
    gains: &GainOverrides,
    spec: &RunSpec,
) -> Result<bool, ParamError> {
    let plant = formation_plant::<f64>(spec)?;
    let p = plant.params();
    let b_max = p
        .leader
        .phases()
        .iter()
        .map(|ph| ph.1.abs())
        .fold(0.0, f64::max);
    let beta = p.actuator.beta;
    let beta_hi = match p.actuator.mode {
        ActuatorMode::Lag => 1.0,
        ActuatorMode::Gain | ActuatorMode::LagBeta => beta.mean + beta.amplitude.abs(),
    };
    let cfg = PreflightConfig::new(spec.fs, b_max / p.camera.z_i, beta_hi)?
        .with_steps(PREFLIGHT_STEPS)?;
    let x0 = plant
        .output(0.0, &plant.initial_state())
        .map_err(|_| ParamError::new("initial pose", f64::NAN, "an image point"))?;
    let boxed = LogisticBox::new(plant.box_lower(), plant.box_upper())?;
    let passed = match *design {
        Design::Law9 { mu } => {
            let params = applied(leakage_params(mu), &leakage_knobs(), gains)?;
            leakage_law(plant.model(), boxed, &params)?
                .preflight(0.0, &x0, &cfg)
                .is_ok()
        }
        Design::Law21 { mu, p_form, policy } => {
            let params = applied(barrier_params(mu, p_form, policy), &barrier_knobs(), gains)?;
            barrier_law(plant.model(), boxed, &params)?
                .preflight(0.0, &x0, &cfg)
                .is_ok()
        }
        _ => {
            return Err(ParamError::new(
                "design",
                f64::NAN,
                "law (9) or law (21) (the designs asmc tune tunes)",
            ))
        }
    };
    Ok(passed)
}

/// The smallest distance of the true image error to a wall over the run, as a fraction of the
/// box's width (negative once it left).
pub fn box_margin(run: &RunResult) -> f64 {
    let (lo, hi) = image_box(&run.spec);
    run.trace
        .iter()
        .flat_map(|r| (0..2).map(move |k| (r.x[k] - lo[k]).min(hi[k] - r.x[k]) / (hi[k] - lo[k])))
        .fold(f64::INFINITY, f64::min)
}

/// Runs `design` with `gains` as `spec` says ([`run_design`], as `table1` runs it) and
/// measures it: Table 1's metrics, the box margin, the largest commands and the pre-flight.
pub fn measure_run(design: &Design, gains: &[(String, f64)], spec: &RunSpec) -> RunMeasure {
    let g = overrides(gains);
    let preflight = match preflight_passes(design, &g, spec) {
        Ok(p) => p,
        Err(e) => return RunMeasure::refused(e.to_string()),
    };
    let run = match run_design::<f64>(design, &g, spec) {
        Ok(r) => r,
        Err(e) => return RunMeasure::refused(e.to_string()),
    };
    let max = |k: usize| run.trace.iter().map(|r| r.u[k].abs()).fold(0.0, f64::max);
    RunMeasure {
        rmse_mm: run.metrics.map(|m| m.rmse_mm),
        effort_b: run.metrics.map(|m| m.effort_b),
        effort_w: run.metrics.map(|m| m.effort_w),
        feature_kept: run.held(),
        box_margin: box_margin(&run),
        max_command: [max(0), max(1)],
        preflight_passed: preflight,
        refused: None,
    }
}

/// One tuning or validation case: a scenario (actuator applied) and a noise seed.
#[derive(Debug, Clone)]
pub struct FormationCase {
    /// The scenario.
    pub scenario: ScenarioFile,
    /// The noise seed.
    pub seed: u64,
}

/// Runs a design on the formation: the [`Evaluator`] of `asmc tune`.
#[derive(Debug, Clone, Copy)]
pub struct FormationEvaluator {
    /// The design tuned.
    pub design: Design,
}

impl Evaluator for FormationEvaluator {
    type Case = FormationCase;
    fn evaluate(&self, gains: &[(String, f64)], case: &FormationCase) -> RunMeasure {
        measure_run(&self.design, gains, &case.scenario.spec(case.seed))
    }
}

/// The cases `scenarios x seeds`, scenario-major.
pub fn cases(scenarios: &[ScenarioFile], seeds: &[u64]) -> Vec<FormationCase> {
    scenarios
        .iter()
        .flat_map(|s| {
            seeds.iter().map(|&seed| FormationCase {
                scenario: s.clone(),
                seed,
            })
        })
        .collect()
}

/// The neighbourhood's parameter names, in the cube's order.
pub const ATTACK_PARAMS: [&str; 9] = [
    "leader speed factor",
    "initial x (m)",
    "initial y (m)",
    "initial theta (rad)",
    "noise seed",
    "actuator tau (s)",
    "actuator delay (s)",
    "beta mean",
    "beta amplitude",
];

/// The neighbourhood of `scenario` the options describe; a range that does not hold the
/// scenario's own value is refused, naming the option.
pub fn neighbourhood(a: &TuneArgs, scenario: &ScenarioFile) -> Result<Neighbourhood, String> {
    let p = &scenario.plant;
    let (s, d) = (a.speed_spread, a.pose_spread);
    if !(s.is_finite() && (0.0..1.0).contains(&s)) {
        return Err(format!("--speed-spread {s}: must be in [0, 1)"));
    }
    if d.iter().any(|v| *v < 0.0) {
        return Err(format!("--pose-spread {d:?}: must be >= 0"));
    }
    let seeds = a.noise_seed_range;
    if !(seeds[0] >= 0.0 && seeds[0] <= seeds[1] && seeds[1] <= 1e15) {
        return Err(format!(
            "--noise-seed-range {},{}: must be 0 <= LO <= HI <= 1e15",
            seeds[0], seeds[1]
        ));
    }
    let (i, act) = (&p.initial, &p.actuator);
    let dims = [
        ("--speed-spread", 1.0 - s, 1.0 + s, 1.0),
        ("--pose-spread", i.x - d[0], i.x + d[0], i.x),
        ("--pose-spread", i.y - d[1], i.y + d[1], i.y),
        ("--pose-spread", i.theta - d[2], i.theta + d[2], i.theta),
        ("--noise-seed-range", seeds[0], seeds[1], seeds[0]),
        ("--tau-range", a.tau_range[0], a.tau_range[1], act.tau),
        (
            "--delay-range",
            a.delay_range[0],
            a.delay_range[1],
            act.delay,
        ),
        (
            "--beta-mean-range",
            a.beta_mean_range[0],
            a.beta_mean_range[1],
            act.beta.mean,
        ),
        (
            "--beta-amplitude-range",
            a.beta_amplitude_range[0],
            a.beta_amplitude_range[1],
            act.beta.amplitude,
        ),
    ];
    let dims = dims
        .iter()
        .zip(ATTACK_PARAMS)
        .map(|(&(option, lo, hi, nominal), name)| {
            let d = Dimension::new(name, lo, hi, nominal);
            let d = if option == "--noise-seed-range" {
                d.and_then(Dimension::whole)
            } else {
                d
            };
            d.map_err(|e| format!("{option} (scenario {}): {e}", scenario.name))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Neighbourhood::new(dims).map_err(|e| e.to_string())
}

/// The run of `base` at a point of the neighbourhood (named as [`ATTACK_PARAMS`]).
pub fn attacked_spec(base: &ScenarioFile, params: &[(String, f64)]) -> RunSpec {
    let v = |k: usize| params[k].1;
    let mut s = base.clone();
    let f = v(0);
    s.plant.leader = match s.plant.leader {
        LeaderProfile::Constant { b, w } => LeaderProfile::Constant { b: b * f, w: w * f },
        LeaderProfile::Step {
            b0,
            w0,
            t_step,
            b1,
            w1,
        } => LeaderProfile::Step {
            b0: b0 * f,
            w0: w0 * f,
            t_step,
            b1: b1 * f,
            w1: w1 * f,
        },
    };
    s.plant.initial.x = v(1);
    s.plant.initial.y = v(2);
    s.plant.initial.theta = v(3);
    s.plant.actuator.tau = v(5);
    s.plant.actuator.delay = v(6);
    s.plant.actuator.beta.mean = v(7);
    s.plant.actuator.beta.amplitude = v(8);
    s.spec(v(4) as u64)
}

/// The certification's attack on the formation: each point of the neighbourhood is one run;
/// its margin is the smallest of the box margin (a fraction of the width, `< 0` once the image
/// error left the box), the command slacks `(B - max |b_cmd|) / B` and `(W - max |w_cmd|) / W`,
/// and -1 for a lost feature or a refused pre-flight. A point whose plant is invalid or whose
/// initial image point lies outside the box is not a case the design answers for: margin
/// `+inf`.
#[derive(Debug, Clone)]
pub struct FormationAttack<'a> {
    /// The design.
    pub design: Design,
    /// Its gains.
    pub gains: &'a [(String, f64)],
    /// The scenario whose neighbourhood is attacked.
    pub base: &'a ScenarioFile,
    /// The command bounds `[B, W]`.
    pub command_bound: [f64; 2],
}

impl Attack for FormationAttack<'_> {
    fn verdict(&mut self, params: &[(String, f64)]) -> Verdict {
        let spec = attacked_spec(self.base, params);
        let inadmissible = Verdict {
            margin: f64::INFINITY,
            violated: None,
        };
        let Ok(plant) = formation_plant::<f64>(&spec) else {
            return inadmissible;
        };
        let inside = plant.output(0.0, &plant.initial_state()).is_ok_and(|x0| {
            let (lo, hi) = (plant.box_lower(), plant.box_upper());
            (0..2).all(|k| lo[k] < x0[k] && x0[k] < hi[k])
        });
        if !inside {
            return inadmissible;
        }
        let m = measure_run(&self.design, self.gains, &spec);
        if let Some(why) = &m.refused {
            return Verdict {
                margin: -1.0,
                violated: Some(format!("the law refused the run: {why}")),
            };
        }
        let [bb, bw] = self.command_bound;
        let candidates = [
            (m.box_margin, "the image error left the box".to_string()),
            (
                (bb - m.max_command[0]) / bb,
                format!("|b_cmd| reached {:.4} > {bb} m/s", m.max_command[0]),
            ),
            (
                (bw - m.max_command[1]) / bw,
                format!("|w_cmd| reached {:.4} > {bw} rad/s", m.max_command[1]),
            ),
            (
                if m.feature_kept { f64::INFINITY } else { -1.0 },
                "the feature was lost (the run stopped early)".into(),
            ),
            (
                if m.preflight_passed {
                    f64::INFINITY
                } else {
                    -1.0
                },
                "the sampling pre-flight refused the rate".into(),
            ),
        ];
        let (margin, why) = candidates
            .into_iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("five candidates");
        Verdict {
            margin,
            violated: (margin < 0.0).then_some(why),
        }
    }
}

/// Parses a seed list: comma-separated `N` or `A-B` (inclusive), at most 10000 seeds.
///
/// ```
/// use asmc_examples::tune::parse_seeds;
/// assert_eq!(parse_seeds("1-3,7").unwrap(), vec![1, 2, 3, 7]);
/// assert!(parse_seeds("3-1").is_err() && parse_seeds("x").is_err());
/// ```
pub fn parse_seeds(s: &str) -> Result<Vec<u64>, String> {
    let bad = || format!("`{s}`: expected a comma-separated list of N or A-B (A <= B)");
    let mut seeds = Vec::new();
    for part in s.split(',') {
        let part = part.trim();
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (a.trim(), b.trim()),
            None => (part, part),
        };
        let a: u64 = a.parse().map_err(|_| bad())?;
        let b: u64 = b.parse().map_err(|_| bad())?;
        if a > b || b - a >= 10_000 || seeds.len() as u64 + (b - a) >= 10_000 {
            return Err(bad());
        }
        seeds.extend(a..=b);
    }
    Ok(seeds)
}

/// The scenarios of `asmc tune`: `--scenario` names, then `--scenario-file`s (with neither,
/// `constant`), with `--actuator` applied.
pub fn tune_scenarios(a: &TuneArgs) -> Result<Vec<ScenarioFile>, String> {
    let mut scenarios = Vec::new();
    for name in &a.scenario {
        scenarios.push(ScenarioFile::named(name.name()).map_err(|e| format!("--scenario: {e}"))?);
    }
    for path in &a.scenario_file {
        let p = path.display();
        scenarios.push(ScenarioFile::load(path).map_err(|e| format!("--scenario-file {p}: {e}"))?);
    }
    if scenarios.is_empty() {
        scenarios.push(ScenarioFile::named("constant").map_err(|e| e.to_string())?);
    }
    Ok(match a.actuator {
        Some(m) => scenarios
            .into_iter()
            .map(|s| s.with_actuator(m.into()))
            .collect(),
        None => scenarios,
    })
}

/// The gains of `design` that are tuned (all but `mu`, which selects the configuration),
/// each within a factor `factor` of the paper's value.
pub fn gain_space(design: &Design, factor: f64) -> Result<GainSpace, String> {
    let bounds = gain_defaults(design)
        .map_err(|e| e.to_string())?
        .into_iter()
        .filter(|(name, _)| name != "mu")
        .map(|(name, paper)| GainBound::around(name, paper, factor))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| format!("--gain-range: {e}"))?;
    GainSpace::new(bounds).map_err(|e| e.to_string())
}

/// The gains file holding `gains` for `design` (the other designs keep the paper's).
pub fn gains_file(design: &Design, gains: &[(String, f64)]) -> GainsFile {
    let mut designs = BTreeMap::new();
    designs.insert(
        design_key(design).to_string(),
        gains.iter().cloned().collect(),
    );
    GainsFile { designs }
}

fn usage(e: impl ToString) -> ProgramError {
    ProgramError::Usage(e.to_string())
}

fn output(what: &std::path::Path, e: std::io::Error) -> ProgramError {
    ProgramError::Output(format!("cannot write {}: {e}", what.display()))
}

/// The `asmc tune` program: tunes the gains on the tuning seeds, assesses the paper's gains
/// and the result on the held-out seeds, certifies the result on each scenario's
/// neighbourhood, writes the gains file (`--out`, unless the result is infeasible on the tuning
/// seeds or not certified) and the report (`--report DIR`: `report.json`, `report.md`), and
/// prints the Markdown report.
pub fn tune(a: &TuneArgs) -> Result<(), ProgramError> {
    let design = tuned_design(a.law);
    let scenarios = tune_scenarios(a).map_err(usage)?;
    let tune_seeds = parse_seeds(&a.tune_seeds).map_err(|e| usage(format!("--tune-seeds {e}")))?;
    let validation_seeds =
        parse_seeds(&a.validation_seeds).map_err(|e| usage(format!("--validation-seeds {e}")))?;
    let split = SeedSplit::new(tune_seeds, validation_seeds)
        .map_err(|e| usage(format!("--tune-seeds/--validation-seeds: {e}")))?;
    let spec = ObjectiveSpec::new(a.effort_weight, a.box_margin, a.command_bound)
        .map_err(|e| usage(format!("--effort-weight/--box-margin/--command-bound: {e}")))?
        .with_command_margin(a.command_margin)
        .map_err(|e| usage(format!("--command-margin: {e}")))?;
    let cfg = TuneConfig::new(a.iterations)
        .and_then(|c| c.with_simplex_step(a.simplex_step))
        .map_err(|e| usage(format!("--iterations/--simplex-step: {e}")))?;
    let space = gain_space(&design, a.gain_range).map_err(usage)?;
    let neighbourhoods = scenarios
        .iter()
        .map(|s| neighbourhood(a, s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(usage)?;
    if let Some(path) = &a.out {
        check_output_file("--out", path).map_err(usage)?;
    }
    if let Some(dir) = &a.report {
        check_output_dir("--report", dir).map_err(usage)?;
    }
    let available = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = a.jobs.map_or(available, |j| j as usize);
    let pool = thread_pool(jobs).map_err(|e| usage(format!("--jobs: {e}")))?;
    let evaluator = FormationEvaluator { design };
    let tuning_cases = cases(&scenarios, split.tuning());
    let validation_cases = cases(&scenarios, split.validation());
    let budget = a.certify_budget as usize;
    let policy = StderrPolicy::detect(a.quiet);
    // At most d + 2 points an iteration (a shrink), plus the start, the simplex and the check.
    let points = (a.iterations as usize + 1) * (space.dim() + 2) + 2;
    let total =
        points * tuning_cases.len() + 2 * validation_cases.len() + 2 * budget * scenarios.len();
    if policy.shows_progress() {
        eprintln!(
            "tuning {} ({} gains) on {} runs a point, at most {} iterations; then {} validation \
             runs and at most {} certification runs (the result's and the paper's), on {jobs} \
             jobs",
            design.label(),
            space.dim(),
            tuning_cases.len(),
            a.iterations,
            2 * validation_cases.len(),
            2 * budget * scenarios.len()
        );
    }
    let progress = Progress::on_stderr(total, policy);
    let done = || progress.inc();
    let outcome = asmc_tune::tune(&space, &evaluator, &tuning_cases, &spec, &cfg, &pool, &done)
        .map_err(usage)?;
    let paper = space.named(&space.paper());
    let result = space.named(&outcome.gains);
    let validate = |gains: &[(String, f64)]| {
        assess(
            &spec,
            &measure_all(&evaluator, gains, &validation_cases, &pool, &done),
        )
    };
    let validation = Comparison {
        seeds: split.validation().to_vec(),
        paper: validate(&paper),
        result: validate(&result),
    };
    let attack_all = |gains: &[(String, f64)]| -> Result<Vec<CertificationRecord>, ProgramError> {
        scenarios
            .iter()
            .zip(&neighbourhoods)
            .map(|(scenario, neighbourhood)| {
                let mut attack = FormationAttack {
                    design,
                    gains,
                    base: scenario,
                    command_bound: spec.command_bound,
                };
                let mut counted = CountRuns {
                    inner: &mut attack,
                    done: &done,
                };
                let found =
                    certify(neighbourhood, &mut counted, budget, a.certify_seed).map_err(usage)?;
                Ok(CertificationRecord {
                    scenario: scenario.name.clone(),
                    budget,
                    seed: a.certify_seed,
                    neighbourhood: neighbourhood.clone(),
                    result: found,
                })
            })
            .collect()
    };
    let certification = attack_all(&result)?;
    let paper_certification = attack_all(&paper)?;
    progress.finish();
    let status = Status::of(&outcome, &certification);
    let actuators: Vec<&str> = scenarios
        .iter()
        .map(|s| s.plant.actuator.mode.name())
        .collect();
    let names: Vec<&str> = scenarios.iter().map(|s| s.name.as_str()).collect();
    let report = TuneReport {
        design: design.label(),
        setting: format!(
            "scenario {}, actuator {}",
            names.join(" + "),
            actuators.join(" + ")
        ),
        status,
        objective: spec,
        seeds: split.clone(),
        gains: space
            .bounds()
            .iter()
            .zip(&outcome.gains)
            .map(|(b, g)| GainRow {
                name: b.name.clone(),
                paper: b.paper,
                result: *g,
                lo: b.lo,
                hi: b.hi,
            })
            .collect(),
        tuning: Comparison {
            seeds: split.tuning().to_vec(),
            paper: outcome.start.clone(),
            result: outcome.best.clone(),
        },
        validation,
        optimiser: OptimiserRecord {
            method: "argmin Nelder-Mead in ln(gain / paper gain)".into(),
            config: cfg,
            iterations: outcome.iterations,
            evaluations: outcome.evaluations,
            termination: outcome.termination.clone(),
        },
        certification,
        paper_certification,
    };
    let markdown = report.markdown();
    if let Some(dir) = &a.report {
        std::fs::create_dir_all(dir).map_err(|e| output(dir, e))?;
        let json = serde_json::to_string_pretty(&report).map_err(usage)? + "\n";
        for (name, text) in [
            ("report.json", json.as_str()),
            ("report.md", markdown.as_str()),
        ] {
            let path = dir.join(name);
            write_text_atomically(&path, text).map_err(|e| output(&path, e))?;
            if policy.shows_notes() {
                eprintln!("wrote {}", path.display());
            }
        }
    }
    if let Some(path) = &a.out {
        if !status.writes_gains() {
            if policy.shows_notes() {
                eprintln!("{}: {} not written", status.words(), path.display());
            }
        } else {
            let file = gains_file(&design, &result);
            let json = serde_json::to_string_pretty(&file).map_err(usage)? + "\n";
            write_text_atomically(path, &json).map_err(|e| output(path, e))?;
            if policy.shows_notes() {
                eprintln!("wrote {}", path.display());
            }
        }
    }
    crate::program::report(&markdown)
}

/// An attack that advances the progress bar after each case.
struct CountRuns<'a, A: Attack> {
    inner: &'a mut A,
    done: &'a (dyn Fn() + Sync),
}

impl<A: Attack> Attack for CountRuns<'_, A> {
    fn verdict(&mut self, params: &[(String, f64)]) -> Verdict {
        let v = self.inner.verdict(params);
        (self.done)();
        v
    }
}
