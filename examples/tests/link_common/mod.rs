//! Shared pieces of the link tests: a controller on a thread behind a loopback socket, and
//! the comparison of a remote run with the in-process one.
#![allow(dead_code)]

use asmc_examples::designs::run_design;
use asmc_examples::link::{serve_design, simulate_remote};
use asmc_examples::{Design, GainOverrides, RunResult, RunSpec};
use asmc_link::relay::{Faults, Relay, RelayReport};
use asmc_link::{
    Clock, ControllerConfig, ControllerReport, PlantLinkConfig, PlantLinkReport, RemoteController,
};
use asmc_plants::formation::{ActuatorMode, Scenario};
use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

/// The paper's run of `scenario`, seed 1, lag actuator, shortened to `t_end` (window 5 s).
pub fn spec(scenario: Scenario, t_end: f64) -> RunSpec {
    let mut s = RunSpec::paper(scenario, ActuatorMode::Lag, 1);
    if t_end < s.t_end {
        s.t_end = t_end;
        s.window = 5.0;
    }
    s
}

pub fn controller_cfg(spec: &RunSpec, silence_ms: u64, idle_ms: u64) -> ControllerConfig {
    let mut c = ControllerConfig::new(spec.fs).unwrap();
    c.silence = Duration::from_millis(silence_ms);
    c.idle = Duration::from_millis(idle_ms);
    c
}

pub fn plant_cfg(session: u32, reply_ms: u64, hold_max: u32) -> PlantLinkConfig {
    PlantLinkConfig {
        session,
        reply_timeout: Duration::from_millis(reply_ms),
        hold_max,
        clock: Clock::Virtual,
    }
}

/// Runs `f` with a controller of `design` serving on a thread; returns `f`'s result and the
/// controller's report (the controller ends on a stop frame or after `cfg.idle`).
pub fn with_served<R>(
    design: &Design,
    spec: &RunSpec,
    cfg: &ControllerConfig,
    f: impl FnOnce(SocketAddr) -> R,
) -> (R, ControllerReport) {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let addr = socket.local_addr().unwrap();
    let gains = GainOverrides::default();
    std::thread::scope(|s| {
        let h = s.spawn(|| serve_design(design, &gains, spec, &socket, cfg, None));
        let r = f(addr);
        (r, h.join().unwrap().unwrap())
    })
}

/// One remote run of `spec` through a relay with the given faults.
pub struct FaultRun {
    pub result: RunResult,
    pub plant: PlantLinkReport,
    pub controller: ControllerReport,
    pub relay: RelayReport,
}

pub fn run_through_relay(
    design: &Design,
    spec: &RunSpec,
    to_controller: Faults,
    to_plant: Faults,
    seed: u64,
    plant: PlantLinkConfig,
) -> FaultRun {
    let cfg = controller_cfg(spec, 300, 300);
    let ((result, plant_report, relay), controller) = with_served(design, spec, &cfg, |addr| {
        let relay =
            Relay::start(addr, to_controller, to_plant, seed, Duration::from_secs(60)).unwrap();
        let remote = RemoteController::<2>::connect(relay.plant_side, plant).unwrap();
        let r = simulate_remote(&design.label(), spec, &remote).unwrap();
        remote.stop().unwrap();
        let report = remote.report();
        // Let the stop frame through before the relay closes.
        std::thread::sleep(Duration::from_millis(20));
        (r, report, relay)
    });
    let relay = relay.finish().unwrap();
    FaultRun {
        result,
        plant: plant_report,
        controller,
        relay,
    }
}

pub fn in_process(design: &Design, spec: &RunSpec) -> RunResult {
    run_design::<f64>(design, &GainOverrides::default(), spec).unwrap()
}

/// Same metrics, same stop, and the same commands and formation errors at every sample,
/// bit for bit.
pub fn assert_same_run(remote: &RunResult, local: &RunResult) {
    assert_eq!(remote.design, local.design);
    assert_eq!(remote.metrics, local.metrics, "{}", local.design);
    assert_eq!(remote.constraint_violated, local.constraint_violated);
    assert_eq!(remote.feature_lost_at, local.feature_lost_at);
    assert_eq!(remote.stop_reason, local.stop_reason);
    assert_eq!(remote.stop_detail, local.stop_detail);
    assert_eq!(remote.trace.len(), local.trace.len());
    for (a, b) in remote.trace.iter().zip(&local.trace) {
        assert_eq!(
            (a.t, a.u, a.r_err, a.measured),
            (b.t, b.u, b.r_err, b.measured)
        );
        assert_eq!((a.leader, a.follower), (b.leader, b.follower));
    }
}

/// Every command the plant applied is finite.
pub fn assert_finite_commands(r: &RunResult) {
    for row in &r.trace {
        assert!(
            row.u.iter().all(|v| v.is_finite()),
            "t = {}: {:?}",
            row.t,
            row.u
        );
    }
}
