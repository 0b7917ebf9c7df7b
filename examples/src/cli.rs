//! The command lines of the programs, declared once with clap's derive API: the options of
//! `formation` ([`FormationArgs`]) and `table1` ([`Table1Args`]), shared by the two cargo
//! examples and the `asmc` binary ([`AsmcCli`]: `asmc run ...`, `asmc table1 ...`). The help
//! text (`--help`), the usage line of an error and the accepted values all come from here.

use crate::designs::Design;
use crate::shard::ShardSpec;
use asmc_core::{BarrierPolicy, PForm};
use asmc_plants::formation::ActuatorMode;
use clap::builder::NonEmptyStringValueParser;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// The controller of `--law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LawArg {
    /// Law (9): logistic box, PI surface, leakage gain.
    #[value(name = "9")]
    Law9,
    /// Law (19): law (9) without the constraint map.
    #[value(name = "19")]
    Law19,
    /// Law (21): time-base generator and barrier gain.
    #[value(name = "21")]
    Law21,
    /// Barrier-function ASMC of ref. 12.
    #[value(name = "bf12")]
    Bf12,
    /// Prescribed-time prescribed-bound ASMC of ref. 13.
    #[value(name = "ptpb13")]
    Ptpb13,
    /// Prescribed-performance control of ref. 1.
    #[value(name = "ppc1")]
    Ppc1,
    /// Adaptive PI with performance constraints of ref. 31.
    #[value(name = "api31")]
    Api31,
}

impl LawArg {
    /// The `--law` spelling, as [`Design::parse`] takes it.
    pub fn name(self) -> &'static str {
        match self {
            LawArg::Law9 => "9",
            LawArg::Law19 => "19",
            LawArg::Law21 => "21",
            LawArg::Bf12 => "bf12",
            LawArg::Ptpb13 => "ptpb13",
            LawArg::Ppc1 => "ppc1",
            LawArg::Api31 => "api31",
        }
    }
    /// Whether the law has a surface exponent `mu` (laws (9), (19), (21)).
    pub fn takes_mu(self) -> bool {
        matches!(self, LawArg::Law9 | LawArg::Law19 | LawArg::Law21)
    }
    /// Whether the law has a time-base generator `p(t)` (law (21)).
    pub fn takes_p_form(self) -> bool {
        self == LawArg::Law21
    }
    /// Whether the law has a barrier, so a barrier policy (laws (21), \[12\], \[13\]).
    pub fn takes_policy(self) -> bool {
        matches!(self, LawArg::Law21 | LawArg::Bf12 | LawArg::Ptpb13)
    }
}

/// The built-in scenarios of `--scenario`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScenarioArg {
    /// Constant leader velocity (examples/scenarios/constant.json).
    Constant,
    /// A velocity step at 39 s (examples/scenarios/varying.json).
    Varying,
}

impl ScenarioArg {
    /// The scenario's name, as [`crate::scenario::ScenarioFile::named`] takes it.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioArg::Constant => "constant",
            ScenarioArg::Varying => "varying",
        }
    }
}

/// The actuator model of `--actuator` (the spellings [`ActuatorMode`]'s `FromStr` accepts).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ActuatorArg {
    /// First-order lag behind an input delay, unit gain.
    Lag,
    /// No lag, no delay: velocity = beta(t) * command.
    #[value(alias = "beta")]
    Gain,
    /// Lag and delay, with beta(t) on the delayed command.
    #[value(name = "lag+beta", aliases = ["lagbeta", "lag-beta", "lag_beta"])]
    LagBeta,
}

impl From<ActuatorArg> for ActuatorMode {
    fn from(a: ActuatorArg) -> Self {
        match a {
            ActuatorArg::Lag => ActuatorMode::Lag,
            ActuatorArg::Gain => ActuatorMode::Gain,
            ActuatorArg::LagBeta => ActuatorMode::LagBeta,
        }
    }
}

/// The generator form of `--p-form` (law (21)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PFormArg {
    /// p = theta_dot / (1 - theta + iota) (reading 1: Lemma 2 holds).
    Thetadot,
    /// p = theta / (1 - theta + iota), as printed in (20).
    Printed,
}

impl From<PFormArg> for PForm {
    fn from(p: PFormArg) -> Self {
        match p {
            PFormArg::Thetadot => PForm::ThetaDot,
            PFormArg::Printed => PForm::Printed,
        }
    }
}

/// The barrier policy of `--policy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PolicyArg {
    /// Stop the run at the barrier.
    Reject,
    /// Restart the reference (Remark 8).
    Restart,
}

impl From<PolicyArg> for BarrierPolicy {
    fn from(p: PolicyArg) -> Self {
        match p {
            PolicyArg::Reject => BarrierPolicy::Reject,
            PolicyArg::Restart => BarrierPolicy::RestartReference,
        }
    }
}

/// How a run integrates its hold intervals (`--integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IntegratorArg {
    /// Fixed-step RK4 (`--steps-per-hold` steps per hold, 4 by default).
    Rk4,
    /// The plant's closed-form flow (the `gain` actuator only).
    Exact,
}

impl From<IntegratorArg> for crate::run::HoldIntegrator {
    fn from(a: IntegratorArg) -> Self {
        match a {
            IntegratorArg::Rk4 => crate::run::HoldIntegrator::Rk4,
            IntegratorArg::Exact => crate::run::HoldIntegrator::Exact,
        }
    }
}

/// `on` or `off` (`--noise`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OnOff {
    /// Noise on the measured image point.
    On,
    /// The exact image point.
    Off,
}

/// The output of `formation`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum FormationFormat {
    /// A few lines for a person.
    #[default]
    Text,
    /// One JSON object.
    Json,
}

/// The output of `table1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum TableFormat {
    /// The table in Markdown and a summary line.
    #[default]
    Markdown,
    /// The rows with every run, as JSON.
    Json,
}

/// Velocity limits `|b_cmd| <= B` (m/s), `|w_cmd| <= W` (rad/s), from `B,W`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// `B > 0` (m/s).
    pub b_max: f64,
    /// `W > 0` (rad/s).
    pub w_max: f64,
}

/// Parses `B,W`, the velocity limits `|b_cmd| <= B` (m/s), `|w_cmd| <= W` (rad/s), both `> 0`.
pub fn parse_limits(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("expected B,W with B, W > 0 (m/s, rad/s), got `{s}`");
    let (b, w) = s.split_once(',').ok_or_else(bad)?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    let w: f64 = w.trim().parse().map_err(|_| bad())?;
    if b > 0.0 && w > 0.0 && b.is_finite() && w.is_finite() {
        Ok((b, w))
    } else {
        Err(bad())
    }
}

fn limits_value(s: &str) -> Result<Limits, String> {
    parse_limits(s).map(|(b_max, w_max)| Limits { b_max, w_max })
}

/// A `NAME=VALUE` gain override of `--gain`.
#[derive(Debug, Clone, PartialEq)]
pub struct GainArg {
    /// The gain's name.
    pub name: String,
    /// Its value.
    pub value: f64,
}

fn gain_value(s: &str) -> Result<GainArg, String> {
    let mut g = crate::GainOverrides::default();
    g.push_arg(s)?;
    let (name, value) = g.entries()[0].clone();
    Ok(GainArg { name, value })
}

fn non_empty_path(s: &str) -> Result<PathBuf, String> {
    if s.is_empty() {
        Err("a path is required, got an empty string".into())
    } else {
        Ok(PathBuf::from(s))
    }
}

/// One formation run (Sec. V): `formation [OPTIONS]`, or `asmc run [OPTIONS]`.
#[derive(Debug, Clone, Parser)]
#[command(name = "formation", version, about = "One formation run (Sec. V)", long_about = None)]
pub struct FormationArgs {
    /// Controller.
    #[arg(long, value_enum, default_value = "9")]
    pub law: LawArg,
    /// Generator p(t) of (20) for law (21) [default: thetadot, reading 1]
    #[arg(long, value_enum)]
    pub p_form: Option<PFormArg>,
    /// At a barrier (laws 21, bf12, ptpb13) [default: reject; restart for ptpb13, Remark 8]
    #[arg(long, value_enum)]
    pub policy: Option<PolicyArg>,
    /// Built-in scenario: examples/scenarios/NAME.json [default: constant]
    #[arg(long, value_enum, conflicts_with = "scenario_file")]
    pub scenario: Option<ScenarioArg>,
    /// Scenario file (plant and run settings, see asmc_examples::scenario)
    #[arg(long, value_name = "FILE", value_parser = non_empty_path)]
    pub scenario_file: Option<PathBuf>,
    /// Gains file (e.g. examples/gains/paper.json); --gain wins over it
    #[arg(long, value_name = "FILE", value_parser = non_empty_path)]
    pub gains_file: Option<PathBuf>,
    /// Surface exponent, 0 < mu <= 1 (laws 9, 19, 21) [default: 1]
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub mu: Option<f64>,
    /// Noise seed
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
    /// Measurement noise [default: the scenario's, on]
    #[arg(long, value_enum)]
    pub noise: Option<OnOff>,
    /// Actuator model [default: the scenario's, lag]
    #[arg(long, value_enum, ignore_case = true)]
    pub actuator: Option<ActuatorArg>,
    /// Velocity limits of the follower's drive, m/s and rad/s [default: none]
    #[arg(long, value_name = "B,W", value_parser = limits_value)]
    pub limits: Option<Limits>,
    /// Override a gain (repeatable), e.g. --gain rho=100
    #[arg(long, value_name = "NAME=VALUE", value_parser = gain_value)]
    pub gain: Vec<GainArg>,
    /// Run length in s [default: the scenario's, 120]
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub t_end: Option<f64>,
    /// Controller rate in Hz [default: the scenario's, 30]
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub fs: Option<f64>,
    /// RK4 steps per hold interval, 1 to 4096 [default: 4]
    #[arg(long, value_name = "N")]
    pub steps_per_hold: Option<u32>,
    /// How each hold interval is integrated: rk4 (with --steps-per-hold) or exact (the
    /// plant's closed-form flow, `gain` actuator only) [default: rk4]
    #[arg(long, value_enum, ignore_case = true)]
    pub integrator: Option<IntegratorArg>,
    /// Write the trace as CSV
    #[arg(long, value_name = "FILE", value_parser = NonEmptyStringValueParser::new())]
    pub csv: Option<String>,
    /// Write the run's figure (SVG) into DIR
    #[arg(long, value_name = "DIR", value_parser = non_empty_path)]
    pub plots: Option<PathBuf>,
    /// Output
    #[arg(long, value_enum, default_value_t)]
    pub format: FormationFormat,
    /// Print nothing on stderr but errors (no size, progress or `wrote` lines)
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

impl FormationArgs {
    /// The configuration chosen by `--law`, `--mu`, `--p-form` and `--policy`. An option the
    /// law does not have (`--law bf12 --mu 5`) is refused, naming the option and the law.
    pub fn design(&self) -> Result<Design, String> {
        let law = self.law;
        let refuse = |option: &str, applies: &str| {
            Err(format!(
                "--{option} does not apply to --law {}: it applies to {applies}",
                law.name()
            ))
        };
        if self.mu.is_some() && !law.takes_mu() {
            return refuse("mu", "laws 9, 19 and 21");
        }
        if self.p_form.is_some() && !law.takes_p_form() {
            return refuse("p-form", "law 21");
        }
        if self.policy.is_some() && !law.takes_policy() {
            return refuse("policy", "laws 21, bf12 and ptpb13");
        }
        Design::parse(
            law.name(),
            self.mu.unwrap_or(1.0),
            self.p_form.unwrap_or(PFormArg::Thetadot).into(),
            self.policy.map(Into::into),
        )
    }
    /// The `--gain` overrides in order.
    pub fn gain_overrides(&self) -> crate::GainOverrides {
        let mut g = crate::GainOverrides::default();
        for a in &self.gain {
            g.set(&a.name, a.value);
        }
        g
    }
}

/// The most noise seeds `table1 --seeds` takes (a run is kept in memory with its trace).
pub const MAX_SEEDS: u64 = 10_000;

/// The Table 1 reproduction: `table1 [OPTIONS]`, or `asmc table1 [OPTIONS]`.
#[derive(Debug, Clone, Parser)]
#[command(name = "table1", version, about = "The Table 1 reproduction: every configuration, scenario and seed", long_about = None)]
pub struct Table1Args {
    /// Noise seeds per configuration: seeds 1..=N
    #[arg(long, value_name = "N", default_value_t = 5,
          value_parser = clap::value_parser!(u64).range(1..=MAX_SEEDS))]
    pub seeds: u64,
    /// Parallel runs; results do not depend on it [default: available cores]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub jobs: Option<u64>,
    /// Actuator model [default: each scenario's, lag]
    #[arg(long, value_enum, ignore_case = true)]
    pub actuator: Option<ActuatorArg>,
    /// A built-in scenario (repeatable); with neither this nor --scenario-file: constant, varying
    #[arg(long, value_enum)]
    pub scenario: Vec<ScenarioArg>,
    /// A scenario file (repeatable, after the built-ins)
    #[arg(long, value_name = "FILE", value_parser = non_empty_path)]
    pub scenario_file: Vec<PathBuf>,
    /// Gains file (e.g. examples/gains/paper.json)
    #[arg(long, value_name = "FILE", value_parser = non_empty_path)]
    pub gains_file: Option<PathBuf>,
    /// Velocity limits of the follower's drive (m/s, rad/s) [default: none]
    #[arg(long, value_name = "B,W", value_parser = limits_value)]
    pub limits: Option<Limits>,
    /// Write the figure (SVG) of seed 1 of every configuration and scenario into DIR
    #[arg(long, value_name = "DIR", value_parser = non_empty_path)]
    pub plots: Option<PathBuf>,
    /// Output
    #[arg(long, value_enum, default_value_t)]
    pub format: TableFormat,
    /// Run only shard K of N (0 <= K < N): the runs i with i % N == K, as JSON lines for --merge
    #[arg(long, value_name = "K/N", value_parser = shard_value,
          conflicts_with_all = ["merge", "plots", "format"])]
    pub shard: Option<ShardSpec>,
    /// Print the table from the JSON lines of all shards (--shard K/N), as the unsharded run does
    #[arg(long, value_name = "FILE", num_args = 1.., value_parser = non_empty_path,
          conflicts_with_all = ["seeds", "jobs", "actuator", "scenario", "scenario_file",
                                "gains_file", "limits", "plots"])]
    pub merge: Vec<PathBuf>,
    /// Print nothing on stderr but errors (no size, progress or `wrote` lines)
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

fn shard_value(s: &str) -> Result<ShardSpec, String> {
    s.parse()
}

/// The `asmc` binary: both programs as subcommands.
#[derive(Debug, Clone, Parser)]
#[command(name = "asmc", version, about = "Adaptive sliding-mode control of a visual leader-follower formation", long_about = None)]
pub struct AsmcCli {
    /// The program to run.
    #[command(subcommand)]
    pub command: AsmcCommand,
}

/// The law of `asmc ibvs --law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IbvsLawArg {
    /// Law (9).
    #[value(name = "9")]
    Law9,
    /// Law (21).
    #[value(name = "21")]
    Law21,
}

/// The depth model of `asmc ibvs --depth`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DepthArg {
    /// The true depths at every sample (a depth sensor).
    Known,
    /// The desired depths `Z = Z*` (outside Theorems 1 and 2).
    Desired,
}

/// The output of `asmc ibvs`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum IbvsFormat {
    /// A Markdown table.
    #[default]
    Markdown,
    /// One JSON object.
    Json,
}

fn floats<const K: usize>(s: &str) -> Result<[f64; K], String> {
    let bad = || format!("expected {K} comma-separated finite numbers, got `{s}`");
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    let a: [f64; K] = v.try_into().map_err(|_| bad())?;
    if a.iter().all(|x| x.is_finite()) {
        Ok(a)
    } else {
        Err(bad())
    }
}

/// Image-based visual servoing of a 6-DOF camera on three points: `asmc ibvs [OPTIONS]`.
#[derive(Debug, Clone, Parser)]
#[command(name = "ibvs", version, about = "Visual servoing of a 6-DOF camera on three points", long_about = None)]
pub struct IbvsArgs {
    /// Controller.
    #[arg(long, value_enum, default_value = "9")]
    pub law: IbvsLawArg,
    /// How the controller's interaction matrix gets the depths.
    #[arg(long, value_enum, default_value = "known")]
    pub depth: DepthArg,
    /// The target's velocity VX,VY,VZ in the world frame (m/s), unknown to the controller.
    #[arg(long, value_parser = floats::<3>, default_value = "0,0,0", allow_hyphen_values = true)]
    pub target_velocity: [f64; 3],
    /// Initial offset from the desired pose in its frame: DX,DY,DZ (m),RX,RY,RZ (rotation vector, rad).
    #[arg(long, value_parser = floats::<6>, default_value = "0.03,-0.02,-0.1,0.04,-0.03,0.2", allow_hyphen_values = true)]
    pub initial: [f64; 6],
    /// Camera noise (half a pixel at 800 px focal length).
    #[arg(long, value_enum, default_value = "on")]
    pub noise: OnOff,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run length (s).
    #[arg(long, default_value_t = 10.0)]
    pub t_end: f64,
    /// Sampling rate (Hz).
    #[arg(long, default_value_t = 30.0)]
    pub fs: f64,
    /// Write the figure (SVG) into this directory.
    #[arg(long, value_parser = non_empty_path)]
    pub plots: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: IbvsFormat,
    /// Print nothing on stderr but errors (no size, progress or `wrote` lines)
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The law of `asmc tune --law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TuneLawArg {
    /// Law (9), `mu = 1`.
    #[value(name = "9")]
    Law9,
    /// Law (21), `mu = 1`, the `thetadot` generator, reject at the barrier.
    #[value(name = "21")]
    Law21,
}

fn pair_value(s: &str) -> Result<[f64; 2], String> {
    floats::<2>(s)
}

fn triple_value(s: &str) -> Result<[f64; 3], String> {
    floats::<3>(s)
}

/// Gain tuning with certification and held-out validation: `asmc tune [OPTIONS]`
/// (`examples/src/tune.rs`, the `asmc-tune` crate).
#[derive(Debug, Clone, Parser)]
#[command(name = "tune", version, about = "Tune a design's gains, certify them with the falsifier, validate on held-out seeds", long_about = None)]
pub struct TuneArgs {
    /// Controller.
    #[arg(long, value_enum, default_value = "9")]
    pub law: TuneLawArg,
    /// A built-in scenario (repeatable); with neither this nor --scenario-file: constant
    #[arg(long, value_enum)]
    pub scenario: Vec<ScenarioArg>,
    /// A scenario file (repeatable, after the built-ins)
    #[arg(long, value_name = "FILE", value_parser = non_empty_path)]
    pub scenario_file: Vec<PathBuf>,
    /// Actuator model [default: each scenario's, lag]
    #[arg(long, value_enum, ignore_case = true)]
    pub actuator: Option<ActuatorArg>,
    /// Noise seeds the search sees: a list of N or A-B
    #[arg(long, value_name = "SEEDS", default_value = "1-3")]
    pub tune_seeds: String,
    /// Held-out noise seeds of the validation, disjoint from --tune-seeds: a list of N or A-B
    #[arg(long, value_name = "SEEDS", default_value = "101-105")]
    pub validation_seeds: String,
    /// Weight w of the effort in J = RMSE (mm) + w (‖b_cmd‖ + ‖w_cmd‖), >= 0
    #[arg(
        long,
        value_name = "W",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub effort_weight: f64,
    /// Box margin every run keeps, as a fraction of the box's width, in [0, 0.5)
    #[arg(
        long,
        value_name = "F",
        default_value_t = 0.05,
        allow_negative_numbers = true
    )]
    pub box_margin: f64,
    /// Bounds on the commands |b_cmd| (m/s), |w_cmd| (rad/s)
    #[arg(long, value_name = "B,W", default_value = "0.3,0.6", value_parser = pair_value, allow_hyphen_values = true)]
    pub command_bound: [f64; 2],
    /// Fraction of the command bounds the tuned runs keep free (the certification checks the
    /// bounds themselves), in [0, 1)
    #[arg(
        long,
        value_name = "F",
        default_value_t = 0.3,
        allow_negative_numbers = true
    )]
    pub command_margin: f64,
    /// Each gain within [paper / F, paper x F], F > 1
    #[arg(
        long,
        value_name = "F",
        default_value_t = 10.0,
        allow_negative_numbers = true
    )]
    pub gain_range: f64,
    /// Nelder-Mead iterations at most, 1 to 10000
    #[arg(long, value_name = "N", default_value_t = 40,
          value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub iterations: u64,
    /// Edge of the initial simplex, in ln units (0.5: each gain x 1.65)
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    pub simplex_step: f64,
    /// Cases the falsifier may run per scenario, 1 to 100000
    #[arg(long, value_name = "N", default_value_t = 60,
          value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub certify_budget: u64,
    /// Seed of the falsifier's restarts
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub certify_seed: u64,
    /// Leader speeds (b and w) scaled within [1 - F, 1 + F], 0 <= F < 1
    #[arg(
        long,
        value_name = "F",
        default_value_t = 0.2,
        allow_negative_numbers = true
    )]
    pub speed_spread: f64,
    /// Initial relative pose within +-DX, +-DY (m), +-DTHETA (rad) of the scenario's
    #[arg(long, value_name = "DX,DY,DTHETA", default_value = "0.05,0.02,0.02", value_parser = triple_value, allow_hyphen_values = true)]
    pub pose_spread: [f64; 3],
    /// Noise seeds of the attack, LO,HI
    #[arg(long, value_name = "LO,HI", default_value = "1000,1999", value_parser = pair_value)]
    pub noise_seed_range: [f64; 2],
    /// Actuator lag time constant tau (s), LO,HI
    #[arg(long, value_name = "LO,HI", default_value = "0.1,0.2", value_parser = pair_value, allow_hyphen_values = true)]
    pub tau_range: [f64; 2],
    /// Actuator input delay (s), LO,HI
    #[arg(long, value_name = "LO,HI", default_value = "0.03,0.07", value_parser = pair_value, allow_hyphen_values = true)]
    pub delay_range: [f64; 2],
    /// Mean of the time-varying actuator gain beta(t), LO,HI
    #[arg(long, value_name = "LO,HI", default_value = "0.7,0.8", value_parser = pair_value, allow_hyphen_values = true)]
    pub beta_mean_range: [f64; 2],
    /// Amplitude of beta(t), LO,HI
    #[arg(long, value_name = "LO,HI", default_value = "0.2,0.3", value_parser = pair_value, allow_hyphen_values = true)]
    pub beta_amplitude_range: [f64; 2],
    /// Parallel runs; results do not depend on it [default: available cores]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub jobs: Option<u64>,
    /// Write the gains file here (not written if the result is infeasible on the tuning seeds
    /// or not certified)
    #[arg(long, value_name = "FILE", value_parser = non_empty_path)]
    pub out: Option<PathBuf>,
    /// Write report.json and report.md into DIR
    #[arg(long, value_name = "DIR", value_parser = non_empty_path)]
    pub report: Option<PathBuf>,
    /// Print nothing on stderr but errors (no size, progress or `wrote` lines)
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The integrator of `asmc landing --integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LandingIntegratorArg {
    /// Butcher's fifth-order Runge-Kutta method (the lab's), one step per period.
    Rk5,
    /// The classical fourth-order Runge-Kutta method, one step per period.
    Rk4,
}

/// The controller of `asmc landing --controller`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LandingControllerArg {
    /// PLASMC (the lab's design), composed from asmc's parts.
    Plasmc,
    /// The lab's Lin 2022 prescribed-performance baseline with a geometric attitude loop.
    Lin2022,
}

/// How `asmc landing --state-update` carries PLASMC's state between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StateUpdateArg {
    /// The lab's: trapezoidal integral, kappa advanced by RK5 before the command.
    Lab,
    /// asmc's: the composed controller's own step (forward Euler).
    Asmc,
}

/// PLASMC landing a quadrotor on a moving pad (the authors' lab's design and simulation):
/// `asmc landing [OPTIONS]`.
#[derive(Debug, Clone, Parser)]
#[command(name = "landing", version, about = "PLASMC landing a quadrotor on a moving pad", long_about = None)]
pub struct LandingArgs {
    /// The pad's velocity VX,VY,VZ (m/s, north-east-down).
    #[arg(long, value_parser = floats::<3>, default_value = "0.5,0.5,0", allow_hyphen_values = true)]
    pub target_velocity: [f64; 3],
    /// The initial position X,Y,Z (m, north-east-down: Z < 0 is above the ground).
    #[arg(long, value_parser = floats::<3>, default_value = "-2,-2,-5", allow_hyphen_values = true)]
    pub initial: [f64; 3],
    /// The integrator of a control period.
    #[arg(long, value_enum, default_value = "rk5")]
    pub integrator: LandingIntegratorArg,
    /// The controller.
    #[arg(long, value_enum, default_value = "plasmc")]
    pub controller: LandingControllerArg,
    /// How PLASMC's state advances between samples [default: lab] (PLASMC only).
    #[arg(long, value_enum)]
    pub state_update: Option<StateUpdateArg>,
    /// Control rate (Hz).
    #[arg(long, default_value_t = 100.0)]
    pub fs: f64,
    /// Run length without touchdown (s).
    #[arg(long, default_value_t = 40.0)]
    pub t_end: f64,
    /// Write the trace as CSV to this file.
    #[arg(long, value_parser = non_empty_path)]
    pub csv: Option<PathBuf>,
    /// Write the figures (SVG) into this directory (PLASMC only).
    #[arg(long, value_parser = non_empty_path)]
    pub plots: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: IbvsFormat,
    /// Print nothing on stderr but errors (no `wrote` lines)
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The subcommands of `asmc`. Each one's arguments are built only when it is invoked
/// (`defer`): building all five subcommands' arguments cost more than a short run.
#[derive(Debug, Clone, Subcommand)]
#[command(defer = true)]
pub enum AsmcCommand {
    /// One formation run (the `formation` example).
    Run(FormationArgs),
    /// The Table 1 reproduction (the `table1` example).
    Table1(Table1Args),
    /// Visual servoing of a 6-DOF camera on three points (a second application).
    Ibvs(IbvsArgs),
    /// Gain tuning with certification and held-out validation.
    Tune(TuneArgs),
    /// PLASMC landing a quadrotor on a moving pad (the authors' lab's design).
    Landing(LandingArgs),
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn limits_parse_and_reject() {
        assert_eq!(parse_limits("0.3,0.6"), Ok((0.3, 0.6)));
        assert_eq!(parse_limits(" 0.3 , 0.6 "), Ok((0.3, 0.6)));
        for bad in ["0.3", "0,1", "0.3,-1", "a,b", "inf,1", "0.3,0.6,1"] {
            assert!(parse_limits(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_commands_are_well_formed() {
        FormationArgs::command().debug_assert();
        Table1Args::command().debug_assert();
        AsmcCli::command().debug_assert();
        TuneArgs::command().debug_assert();
    }

    #[test]
    fn repeated_and_inline_values_parse() {
        let a = FormationArgs::try_parse_from([
            "formation",
            "--law",
            "21",
            "--gain=rho=1",
            "--gain",
            "eta=-2",
            "--mu",
            "-0.5",
        ])
        .unwrap();
        assert_eq!(a.law, LawArg::Law21);
        let g: Vec<(String, f64)> = a.gain.iter().map(|g| (g.name.clone(), g.value)).collect();
        assert_eq!(g, vec![("rho".into(), 1.0), ("eta".into(), -2.0)]);
        assert_eq!(a.mu, Some(-0.5));
        assert!(FormationArgs::try_parse_from(["formation", "--law"]).is_err());
        assert!(FormationArgs::try_parse_from(["formation", "law"]).is_err());
        assert!(FormationArgs::try_parse_from(["formation", "--mu", "--seed", "3"]).is_err());
    }

    #[test]
    fn options_a_law_does_not_have_are_refused() {
        for (args, option) in [
            (&["--law", "bf12", "--mu", "5"][..], "--mu"),
            (&["--law", "9", "--p-form", "printed"][..], "--p-form"),
            (&["--law", "9", "--policy", "restart"][..], "--policy"),
        ] {
            let a = FormationArgs::try_parse_from(
                std::iter::once("formation").chain(args.iter().copied()),
            )
            .unwrap();
            let e = a.design().unwrap_err();
            assert!(e.contains(option) && e.contains(args[1]), "{e}");
        }
    }
}
