//! The controller and the plant as two processes closing the loop over UDP on loopback
//! (`asmc-link`): the programs `asmc-controller` and `asmc-plant`, and the pieces the link
//! tests and the link measurements share. Both take the options of `formation` (the design,
//! the scenario, the seed, ...), so the two sides agree on the run.

use crate::cli::{FormationArgs, FormationFormat};
use crate::designs::{formation_plant, with_controller, ControllerVisitor};
use crate::output::{formation_json, formation_text};
use crate::program::{FormationRun, ProgramError};
use crate::{Design, GainOverrides, RunResult, RunSpec};
use asmc_core::{FeedbackController, ParamError};
use asmc_link::{
    serve, Clock, ControllerConfig, ControllerReport, LinkError, PlantLinkConfig, PlantLinkReport,
    RemoteController,
};
use clap::{Parser, ValueEnum};
use std::io::Write;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// The controller process: `asmc-controller [FORMATION OPTIONS] [--listen ADDR] ...`.
#[derive(Debug, Clone, Parser)]
#[command(name = "asmc-controller", version, about = "A controller process: one step per measurement frame, one command frame back (UDP, loopback)", long_about = None)]
pub struct ControllerArgs {
    /// The run (design, gains, scenario: the controller's model and box are the plant's).
    #[command(flatten)]
    pub run: FormationArgs,
    /// Address to listen on (loopback; port 0: an ephemeral port, printed on stdout)
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1:0")]
    pub listen: SocketAddr,
    /// Missed measurements bridged with the last one, at most
    #[arg(long, value_name = "K", default_value_t = 3)]
    pub hold_max: u32,
    /// Silence (ms) of a running session's sensor before a zero command and a safe stop
    #[arg(long, value_name = "MS", default_value_t = 500)]
    pub silence_ms: u64,
    /// Time (ms) without a session before the process exits (the plant is lost)
    #[arg(long, value_name = "MS", default_value_t = 5000)]
    pub idle_ms: u64,
    /// Serve sessions until idle instead of exiting at the first stop frame
    #[arg(long)]
    pub keep_serving: bool,
}

/// How the plant process paces its samples (`--clock`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum ClockArg {
    /// Lock step: one measurement, one command per period, as fast as the link allows.
    #[default]
    Virtual,
    /// Sample k leaves at wall time k / fs.
    Real,
}

/// The plant process: `asmc-plant --controller ADDR [FORMATION OPTIONS] ...`.
#[derive(Debug, Clone, Parser)]
#[command(name = "asmc-plant", version, about = "A plant process: the formation simulator, its controller in another process (UDP, loopback)", long_about = None)]
pub struct PlantArgs {
    /// The run; the report is `formation`'s.
    #[command(flatten)]
    pub run: FormationArgs,
    /// The controller's address
    #[arg(long, value_name = "ADDR")]
    pub controller: SocketAddr,
    /// Pacing
    #[arg(long, value_enum, default_value_t)]
    pub clock: ClockArg,
    /// Wait (ms) for the command of a sample before holding the last one
    #[arg(long, value_name = "MS", default_value_t = 1000)]
    pub reply_timeout_ms: u64,
    /// Samples the last command is held for at most, then zero and a safe stop
    #[arg(long, value_name = "K", default_value_t = 3)]
    pub hold_max: u32,
    /// Session identifier [default: from the process id and the time]
    #[arg(long, value_name = "N")]
    pub session: Option<u32>,
}

struct Serve<'a> {
    socket: &'a UdpSocket,
    cfg: &'a ControllerConfig,
    shutdown: Option<&'a AtomicBool>,
}

impl ControllerVisitor<f64> for Serve<'_> {
    type Output = Result<ControllerReport, LinkError>;
    fn visit<C: FeedbackController<f64, 2>>(self, ctrl: &C) -> Self::Output {
        serve(self.socket, ctrl, self.cfg, self.shutdown)
    }
}

/// Builds `design` for the plant of `spec` (its model and box) and serves it on `socket`
/// ([`asmc_link::serve`]) until a stop frame, the plant's loss or `shutdown`.
pub fn serve_design(
    design: &Design,
    gains: &GainOverrides,
    spec: &RunSpec,
    socket: &UdpSocket,
    cfg: &ControllerConfig,
    shutdown: Option<&AtomicBool>,
) -> Result<ControllerReport, String> {
    let plant = formation_plant::<f64>(spec).map_err(|e| e.to_string())?;
    with_controller(
        design,
        &plant,
        gains,
        Serve {
            socket,
            cfg,
            shutdown,
        },
    )
    .map_err(|e| e.to_string())?
    .map_err(|e| e.to_string())
}

/// The run of `spec` against a remote controller: the in-process [`crate::simulate`] with the
/// [`RemoteController`] as its controller, labelled `label`.
pub fn simulate_remote(
    label: &str,
    spec: &RunSpec,
    remote: &RemoteController<2>,
) -> Result<RunResult, ParamError> {
    spec.validate()?;
    let plant = formation_plant::<f64>(spec)?;
    crate::simulate(label, remote, &plant, spec)
}

/// The `p`-quantile (nearest rank) of `v`, in the unit of `v`; NaN if `v` is empty.
pub fn quantile(v: &[f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let rank = ((p * s.len() as f64).ceil() as usize).clamp(1, s.len());
    s[rank - 1]
}

/// One line on the plant side's link: counters, safe stop and the round-trip quantiles.
pub fn plant_link_summary(r: &PlantLinkReport) -> String {
    format!(
        "link: measurements {} (not sent, non-finite: {}), commands {}, held {}, discarded corrupt {} non-finite {} stale {}, safe stop {:?}, round trip p50 {:.1} us p99 {:.1} us",
        r.measurements,
        r.non_finite_measurements,
        r.commands,
        r.held,
        r.corrupt,
        r.non_finite,
        r.stale,
        r.safe_stop,
        1e6 * quantile(&r.round_trips, 0.5),
        1e6 * quantile(&r.round_trips, 0.99),
    )
}

/// `--csv` and `--plots` need the controller's signals, which stay in the controller process:
/// refused by both link programs rather than ignored.
fn refuse_trace_options(run: &FormationArgs, program: &str) -> Result<(), ProgramError> {
    let refused = match (&run.csv, &run.plots) {
        (Some(_), _) => Some("--csv"),
        (None, Some(_)) => Some("--plots"),
        (None, None) => None,
    };
    match refused {
        Some(option) => Err(ProgramError::Usage(format!(
            "{option} does not apply to {program}: the trace is written by `asmc run`"
        ))),
        None => Ok(()),
    }
}

/// The `asmc-controller` program: binds, prints `listening on ADDR` (one line, flushed), serves
/// until a stop frame or the plant's loss, and prints its report on stderr.
pub fn controller_program(a: &ControllerArgs) -> Result<(), ProgramError> {
    refuse_trace_options(&a.run, "asmc-controller")?;
    let o = FormationRun::from_args(&a.run).map_err(ProgramError::Usage)?;
    if !a.listen.ip().is_loopback() {
        return Err(ProgramError::Usage(format!(
            "--listen {}: must be a loopback address (127.0.0.1)",
            a.listen
        )));
    }
    let mut cfg =
        ControllerConfig::new(o.spec.fs).map_err(|e| ProgramError::Usage(e.to_string()))?;
    cfg.hold_max = a.hold_max;
    cfg.silence = Duration::from_millis(a.silence_ms.max(1));
    cfg.idle = Duration::from_millis(a.idle_ms.max(1));
    cfg.exit_on_stop = !a.keep_serving;
    let socket = UdpSocket::bind(a.listen)
        .map_err(|e| ProgramError::Output(format!("cannot bind {}: {e}", a.listen)))?;
    let addr = socket
        .local_addr()
        .map_err(|e| ProgramError::Output(e.to_string()))?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "listening on {addr}")
        .and_then(|()| out.flush())
        .map_err(|e| ProgramError::Output(e.to_string()))?;
    drop(out);
    let report = serve_design(&o.design, &o.gains, &o.spec, &socket, &cfg, None)
        .map_err(ProgramError::Usage)?;
    eprintln!(
        "controller: {} frames, {} commands, discarded {:?}, sessions {:?}, end {:?}",
        report.frames, report.commands, report.discards, report.sessions, report.end
    );
    Ok(())
}

/// The `asmc-plant` program: runs the formation against the controller at `--controller`,
/// sends a stop frame at the end, prints `formation`'s report on stdout and the link's on
/// stderr.
pub fn plant_program(a: &PlantArgs) -> Result<(), ProgramError> {
    refuse_trace_options(&a.run, "asmc-plant")?;
    let o = FormationRun::from_args(&a.run).map_err(ProgramError::Usage)?;
    if !a.controller.ip().is_loopback() {
        return Err(ProgramError::Usage(format!(
            "--controller {}: must be a loopback address (127.0.0.1)",
            a.controller
        )));
    }
    let session = a.session.unwrap_or_else(|| {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        std::process::id().rotate_left(16) ^ nanos
    });
    let cfg = PlantLinkConfig {
        session,
        reply_timeout: Duration::from_millis(a.reply_timeout_ms.max(1)),
        hold_max: a.hold_max,
        clock: match a.clock {
            ClockArg::Virtual => Clock::Virtual,
            ClockArg::Real => Clock::Real,
        },
    };
    let remote = RemoteController::<2>::connect(a.controller, cfg)
        .map_err(|e| ProgramError::Output(e.to_string()))?;
    let r = simulate_remote(&o.design.label(), &o.spec, &remote)
        .map_err(|e| ProgramError::Usage(e.to_string()))?;
    remote
        .stop()
        .map_err(|e| ProgramError::Output(e.to_string()))?;
    eprintln!("{}", plant_link_summary(&remote.report()));
    match a.run.format {
        FormationFormat::Json => crate::program::report(&format!(
            "{}\n",
            formation_json(&r, &o.scenario.name, &o.spec)
        )),
        FormationFormat::Text => {
            crate::program::report(&formation_text(&r, &o.scenario.name, &o.spec))
        }
    }
}
