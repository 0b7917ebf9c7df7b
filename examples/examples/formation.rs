//! One formation run (Sec. V): `cargo run --release --example formation -- ARGS`.
//!
//! ```text
//! --law 9|19|21|bf12|ptpb13|ppc1|api31   controller (default 9)
//! --p-form thetadot|printed   generator p(t) of (20) for law (21) (default thetadot, note 1)
//! --policy reject|restart     at a barrier (default: reject; restart for ptpb13, Remark 8)
//! --scenario constant|varying   built-in scenario: examples/scenarios/NAME.json (default constant)
//! --scenario-file FILE  scenario file (plant and run settings, see asmc_examples::scenario)
//! --gains-file FILE     gains file (e.g. examples/gains/paper.json); --gain wins over it
//! --mu X                surface exponent, 0 < mu <= 1 (default 1)
//! --seed N              noise seed (default 1)
//! --noise on|off        measurement noise (default: the scenario's, on)
//! --actuator lag|gain|lag+beta  actuator model (default: the scenario's, lag)
//! --limits B,W          velocity limits of the follower's drive, m/s and rad/s (default none)
//! --gain NAME=VALUE     override a gain (repeatable), e.g. --gain rho=100
//! --t-end S, --fs HZ    run length and controller rate (default: the scenario's, 120, 30)
//! --csv FILE            write the trace
//! --plots DIR           write the run's figure (SVG) into DIR
//! --format json|text    output (default text)
//! ```

use asmc_core::{BarrierPolicy, PForm};
use asmc_examples::cli::Args;
use asmc_examples::designs::run_design;
use asmc_examples::scenario::{figure_stem, GainsFile, ScenarioFile};
use asmc_examples::{Design, GainOverrides, RunResult, RunSpec};
use asmc_plants::formation::ActuatorMode;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage: formation [--law 9|19|21|bf12|ptpb13|ppc1|api31] [--p-form thetadot|printed] [--policy reject|restart] \
[--scenario constant|varying | --scenario-file FILE] [--gains-file FILE] [--mu X] [--seed N] [--noise on|off] \
[--actuator lag|gain|lag+beta] [--limits B,W] [--gain NAME=VALUE]... [--t-end S] [--fs HZ] [--csv FILE] [--plots DIR] [--format json|text]";

fn parse_actuator(s: &str) -> Result<ActuatorMode, String> {
    match s {
        "lag" => Ok(ActuatorMode::Lag),
        "gain" => Ok(ActuatorMode::Gain),
        "lag+beta" => Ok(ActuatorMode::LagBeta),
        _ => Err(format!(
            "--actuator: expected lag, gain or lag+beta, got `{s}`"
        )),
    }
}

struct Options {
    design: Design,
    gains: GainOverrides,
    scenario: ScenarioFile,
    spec: RunSpec,
    csv: Option<String>,
    plots: Option<PathBuf>,
    json: bool,
}

fn options() -> Result<Options, String> {
    let a = Args::parse(std::env::args().skip(1), &[])?;
    a.only(&[
        "law",
        "p-form",
        "policy",
        "scenario",
        "scenario-file",
        "gains-file",
        "limits",
        "mu",
        "seed",
        "noise",
        "actuator",
        "gain",
        "t-end",
        "fs",
        "csv",
        "plots",
        "format",
    ])?;
    let mu: f64 = a.parse_or("mu", 1.0)?;
    let p_form = match a.get("p-form").unwrap_or("thetadot") {
        "thetadot" => PForm::ThetaDot,
        "printed" => PForm::Printed,
        s => return Err(format!("--p-form: expected thetadot or printed, got `{s}`")),
    };
    let policy = match a.get("policy") {
        None => None,
        Some("reject") => Some(BarrierPolicy::Reject),
        Some("restart") => Some(BarrierPolicy::RestartReference),
        Some(s) => return Err(format!("--policy: expected reject or restart, got `{s}`")),
    };
    let design = Design::parse(a.get("law").unwrap_or("9"), mu, p_form, policy)?;
    let mut cli_gains = GainOverrides::default();
    for g in a.all("gain") {
        cli_gains.push_arg(g)?;
    }
    let file_gains = match a.get("gains-file") {
        Some(path) => GainsFile::load(path).map_err(|e| format!("--gains-file {path}: {e}"))?,
        None => GainsFile::default(),
    };
    let gains = file_gains.overrides_then(&design, &cli_gains);
    let mut scenario = match (a.get("scenario"), a.get("scenario-file")) {
        (Some(_), Some(_)) => return Err("give --scenario or --scenario-file, not both".into()),
        (None, Some(path)) => {
            ScenarioFile::load(path).map_err(|e| format!("--scenario-file {path}: {e}"))?
        }
        (name, None) => ScenarioFile::named(name.unwrap_or("constant"))
            .map_err(|e| format!("--scenario: {e}"))?,
    };
    if let Some(m) = a.get("actuator") {
        scenario = scenario.with_actuator(parse_actuator(m)?);
    }
    if let Some(l) = a.get("limits") {
        let (b, w) = asmc_examples::cli::parse_limits(l)?;
        scenario = scenario.with_limits(b, w);
    }
    let mut spec = scenario.spec(a.parse_or("seed", 1u64)?);
    spec.noise = match a.get("noise") {
        None => spec.noise,
        Some("on") => true,
        Some("off") => false,
        Some(s) => return Err(format!("--noise: expected on or off, got `{s}`")),
    };
    spec.t_end = a.parse_or("t-end", spec.t_end)?;
    spec.fs = a.parse_or("fs", spec.fs)?;
    spec.validate()
        .map_err(|e| format!("run settings (--t-end, --fs or the scenario's `run`): {e}"))?;
    let json = match a.get("format").unwrap_or("text") {
        "json" => true,
        "text" => false,
        s => return Err(format!("--format: expected json or text, got `{s}`")),
    };
    Ok(Options {
        design,
        gains,
        scenario,
        spec,
        csv: a.get("csv").map(String::from),
        plots: a.get("plots").map(PathBuf::from),
        json,
    })
}

fn write_csv(path: &str, r: &RunResult) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "t,leader_x,leader_y,leader_theta,follower_x,follower_y,follower_theta,x_u,x_v,meas_u,meas_v,err_x,err_y,b_cmd,w_cmd,sigma_u,sigma_v,e_u,e_v,gain")?;
    for s in &r.trace {
        writeln!(
            f,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.t,
            s.leader[0],
            s.leader[1],
            s.leader[2],
            s.follower[0],
            s.follower[1],
            s.follower[2],
            s.x[0],
            s.x[1],
            s.measured[0],
            s.measured[1],
            s.r_err[0],
            s.r_err[1],
            s.u[0],
            s.u[1],
            s.sigma[0],
            s.sigma[1],
            s.e[0],
            s.e[1],
            s.gain
        )?;
    }
    f.flush()
}

fn main() -> ExitCode {
    let o = match options() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let r = match run_design::<f64>(&o.design, &o.gains, &o.spec) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    if let Some(path) = &o.csv {
        if let Err(e) = write_csv(path, &r) {
            eprintln!("error: cannot write {path}: {e}");
            return ExitCode::from(1);
        }
    }
    if let Some(dir) = &o.plots {
        let (lo, hi) = o.scenario.image_box();
        let stem = figure_stem(&r.design, &o.scenario.name, o.spec.seed);
        match asmc_examples::plots::write_run_figures(&r, lo, hi, dir, &stem) {
            Ok(paths) => {
                for p in paths {
                    eprintln!("wrote {}", p.display());
                }
            }
            Err(e) => {
                eprintln!("error: cannot write figures into {}: {e}", dir.display());
                return ExitCode::from(1);
            }
        }
    }
    if o.json {
        let m = r.metrics;
        let v = serde_json::json!({
            "design": r.design,
            "scenario": o.scenario.name,
            "actuator": o.spec.actuator.name(),
            "seed": o.spec.seed,
            "noise": o.spec.noise,
            "rmse_mm": m.map(|m| m.rmse_mm),
            "mape_pct": m.map(|m| m.mape_pct),
            "effort_b": m.map(|m| m.effort_b),
            "effort_w": m.map(|m| m.effort_w),
            "constraint_violated": r.constraint_violated,
            "feature_lost_at": r.feature_lost_at,
            "stop_reason": r.stop_reason,
            "stop_detail": r.stop_detail,
            "feasibility_ratios": r.feasibility_ratios,
        });
        println!("{v}");
    } else {
        println!(
            "{} | {} leader | actuator {} | noise {} (seed {})",
            r.design,
            o.scenario.name,
            o.spec.actuator.name(),
            if o.spec.noise { "on" } else { "off" },
            o.spec.seed
        );
        println!("stop: {}", r.stop_detail);
        match r.metrics {
            Some(m) => println!(
                "last {} s: RMSE {:.2} mm, MAPE {:.2} %, ||b_cmd|| {:.3}, ||w_cmd|| {:.3} ({} samples)",
                o.spec.window, m.rmse_mm, m.mape_pct, m.effort_b, m.effort_w, m.samples
            ),
            None => println!("formation lost at t = {:.2} s: no steady-state metrics", r.feature_lost_at.unwrap_or(f64::NAN)),
        }
        let ratios: Vec<String> = r
            .feasibility_ratios
            .iter()
            .map(|x| format!("{x:.3}"))
            .collect();
        println!(
            "feasibility |w_i x_d / b_i| per leader phase: {} (a steady state needs <= 1)",
            ratios.join(", ")
        );
    }
    ExitCode::SUCCESS
}
