//! The controller across the link: with no faults and the virtual clock, the run across the
//! link is the in-process run (every design, both scenarios, bit for bit), on two threads over
//! loopback sockets and as two processes; a restarted plant gets a fresh controller; the
//! processes stop on a signal and on the peer's loss and leave their ports free.

mod link_common;

use asmc_examples::link::simulate_remote;
use asmc_examples::Design;
use asmc_link::{LoopEnd, RemoteController, SessionEnd};
use asmc_plants::formation::Scenario;
use link_common::*;
use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn every_design_across_the_link_is_the_in_process_run() {
    for scenario in [Scenario::Constant, Scenario::Varying] {
        for design in Design::all() {
            let spec = spec(scenario, 120.0);
            let cfg = controller_cfg(&spec, 5000, 5000);
            let ((remote, report), ctrl) = with_served(&design, &spec, &cfg, |addr| {
                let remote = RemoteController::<2>::connect(addr, plant_cfg(7, 5000, 3)).unwrap();
                let r = simulate_remote(&design.label(), &spec, &remote).unwrap();
                remote.stop().unwrap();
                (r, remote.report())
            });
            let local = in_process(&design, &spec);
            assert_same_run(&remote, &local);
            assert_eq!(report.held, 0);
            assert_eq!(report.safe_stop, None);
            assert_eq!(ctrl.end, LoopEnd::StopFrame);
            assert_eq!(ctrl.sessions.len(), 1);
            let controller_stop = matches!(
                local.stop_reason.as_str(),
                "barrier_exceeded"
                    | "outside_constraint"
                    | "singular_regressor"
                    | "controller_error"
            );
            let expected_end = if controller_stop {
                matches!(ctrl.sessions[0].end, SessionEnd::ControllerError(_))
            } else {
                ctrl.sessions[0].end == SessionEnd::Stopped
            };
            assert!(expected_end, "{}: {:?}", design.label(), ctrl.sessions[0]);
        }
    }
}

#[test]
fn a_restarted_plant_gets_a_fresh_controller() {
    let design = Design::Law9 { mu: 1.0 };
    let spec = spec(Scenario::Constant, 30.0);
    let cfg = controller_cfg(&spec, 5000, 5000);
    let (second, ctrl) = with_served(&design, &spec, &cfg, |addr| {
        // The first plant runs 10 s and dies without a stop frame.
        let mut short = spec;
        short.t_end = 10.0;
        let first = RemoteController::<2>::connect(addr, plant_cfg(1, 5000, 3)).unwrap();
        simulate_remote(&design.label(), &short, &first).unwrap();
        drop(first);
        let second = RemoteController::<2>::connect(addr, plant_cfg(2, 5000, 3)).unwrap();
        let r = simulate_remote(&design.label(), &spec, &second).unwrap();
        second.stop().unwrap();
        r
    });
    assert_same_run(&second, &in_process(&design, &spec));
    let ends: Vec<_> = ctrl.sessions.iter().map(|s| (s.session, s.end)).collect();
    assert_eq!(ends, [(1, SessionEnd::Restarted), (2, SessionEnd::Stopped)]);
}

fn bin(name: &str) -> Command {
    Command::new(match name {
        "asmc-controller" => env!("CARGO_BIN_EXE_asmc-controller"),
        "asmc-plant" => env!("CARGO_BIN_EXE_asmc-plant"),
        _ => env!("CARGO_BIN_EXE_asmc"),
    })
}

/// Starts the controller process and reads its address.
fn controller(args: &[&str]) -> (Child, String) {
    let mut child = bin("asmc-controller")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.as_mut().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("{line}"))
        .to_string();
    (child, addr)
}

/// Waits for `child` at most `limit`; kills it and fails past that.
fn wait_bounded(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("process {} did not end within {limit:?}", child.id());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn stderr_of(child: &mut Child) -> String {
    let mut s = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut s).unwrap();
    s
}

#[test]
fn two_processes_reproduce_the_formation_program() {
    for run in [
        &["--law", "9", "--scenario", "varying"][..],
        &["--law", "21", "--actuator", "lag+beta", "--seed", "3"][..],
        &["--law", "api31", "--limits", "0.3,0.6"][..],
    ] {
        let (mut ctrl, addr) = controller(run);
        let plant = bin("asmc-plant")
            .args(run)
            .args(["--controller", &addr, "--format", "json"])
            .output()
            .unwrap();
        assert!(
            plant.status.success(),
            "{}",
            String::from_utf8_lossy(&plant.stderr)
        );
        let local = bin("asmc")
            .arg("run")
            .args(run)
            .args(["--format", "json"])
            .output()
            .unwrap();
        assert_eq!(
            String::from_utf8(plant.stdout).unwrap(),
            String::from_utf8(local.stdout).unwrap(),
            "{run:?}"
        );
        let status = wait_bounded(&mut ctrl, Duration::from_secs(10));
        assert!(status.success());
        let log = stderr_of(&mut ctrl);
        assert!(log.contains("end StopFrame"), "{log}");
        // The port is free again: no socket left behind.
        UdpSocket::bind(&addr).unwrap();
    }
}

#[test]
fn the_plant_safe_stops_when_the_controller_is_killed() {
    let run = ["--law", "9", "--t-end", "30"];
    let (mut ctrl, addr) = controller(&run);
    let mut plant = bin("asmc-plant")
        .args(run)
        .args(["--controller", &addr, "--format", "json", "--clock", "real"])
        .args(["--reply-timeout-ms", "30", "--hold-max", "3"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let term = Command::new("kill")
        .args(["-TERM", &ctrl.id().to_string()])
        .status()
        .unwrap();
    assert!(term.success());
    let status = wait_bounded(&mut ctrl, Duration::from_secs(5));
    assert!(!status.success(), "SIGTERM ends the controller");
    let status = wait_bounded(&mut plant, Duration::from_secs(20));
    assert!(status.success());
    let log = stderr_of(&mut plant);
    assert!(log.contains("safe stop Some(NoCommand"), "{log}");
    UdpSocket::bind(&addr).unwrap();
}

#[test]
fn the_controller_safe_stops_and_exits_when_the_plant_is_lost() {
    let run = ["--law", "9", "--t-end", "30"];
    let (mut ctrl, addr) =
        controller(&[&run[..], &["--silence-ms", "200", "--idle-ms", "300"]].concat());
    let mut plant = bin("asmc-plant")
        .args(run)
        .args(["--controller", &addr, "--clock", "real"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(400));
    plant.kill().unwrap();
    plant.wait().unwrap();
    let status = wait_bounded(&mut ctrl, Duration::from_secs(5));
    assert!(status.success());
    let log = stderr_of(&mut ctrl);
    assert!(log.contains("SafeStopSilence"), "{log}");
    assert!(log.contains("end Idle"), "{log}");
    UdpSocket::bind(&addr).unwrap();
}
