//! Measurements of the controller across the link (README, "Deploying a controller"): loop
//! latency and jitter at 30 Hz and 1 kHz with the real clock, and a sweep over drop rates on
//! the formation with law (9). `cargo run --release --example link_measure` (about three minutes: a dropped frame costs the 10 ms reply timeout).

use asmc_examples::designs::formation_plant;
use asmc_examples::link::{quantile, serve_design, simulate_remote};
use asmc_examples::{Design, GainOverrides, RunSpec};
use asmc_link::relay::{Faults, Relay};
use asmc_link::{Clock, ControllerConfig, PlantLinkConfig, RemoteController, SafeStop};
use asmc_plants::formation::{ActuatorMode, Scenario};
use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

fn served<R>(design: &Design, spec: &RunSpec, f: impl FnOnce(SocketAddr) -> R) -> R {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
    let addr = socket.local_addr().expect("address");
    let mut cfg = ControllerConfig::new(spec.fs).expect("rate");
    cfg.idle = Duration::from_millis(500);
    cfg.silence = Duration::from_millis(500);
    let gains = GainOverrides::default();
    std::thread::scope(|s| {
        let h = s.spawn(|| serve_design(design, &gains, spec, &socket, &cfg, None));
        let r = f(addr);
        h.join().expect("controller thread").expect("serve");
        r
    })
}

/// The link measurements of the README (see the file's documentation); takes no options.
#[derive(clap::Parser)]
#[command(version)]
struct Args {}

fn main() {
    let Args {} = <Args as clap::Parser>::parse();
    let law9 = Design::Law9 { mu: 1.0 };
    println!("## Loop latency, real clock (law (9), constant scenario, gain actuator, noise on)\n");
    println!("| rate | samples | held (reply later than 0.9 period) | round trip p50 | p99 | max | send lateness p50 | p99 | max |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (fs, t_end) in [(30.0, 10.0), (1000.0, 5.0)] {
        // The gain actuator: the lag model's delay line admits rates below 620 Hz.
        let mut spec = RunSpec::paper(Scenario::Constant, ActuatorMode::Gain, 1);
        spec.fs = fs;
        spec.t_end = t_end;
        spec.window = 2.0;
        formation_plant::<f64>(&spec).expect("plant");
        let report = served(&law9, &spec, |addr| {
            let cfg = PlantLinkConfig {
                session: 1,
                reply_timeout: Duration::from_secs_f64(0.9 / fs),
                hold_max: 3,
                clock: Clock::Real,
            };
            let remote = RemoteController::<2>::connect(addr, cfg).expect("connect");
            simulate_remote(&law9.label(), &spec, &remote).expect("run");
            remote.stop().expect("stop");
            remote.report()
        });
        let us = |v: &[f64], p: f64| 1e6 * quantile(v, p);
        let (rt, late) = (&report.round_trips, &report.send_lateness);
        println!(
            "| {fs} Hz | {} | {} | {:.0} us | {:.0} us | {:.0} us | {:.0} us | {:.0} us | {:.0} us |",
            rt.len() as u64 + report.held,
            report.held,
            us(rt, 0.5),
            us(rt, 0.99),
            us(rt, 1.0),
            us(late, 0.5),
            us(late, 0.99),
            us(late, 1.0),
        );
    }

    println!("\n## Drop-rate sweep: law (9), 60 s at 30 Hz (metrics over the last 20 s), seed 1, both directions, virtual clock\n");
    println!("| scenario | hold at most | drop rate (each way) | dropped frames/s (until the safe stop) | held | outcome | RMSE (mm) |");
    println!("|---|---|---|---|---|---|---|");
    for scenario in [Scenario::Constant, Scenario::Varying] {
        for hold_max in [3u32, 30] {
            for p in [0.0, 0.1, 0.2, 0.3, 0.5] {
                let mut spec = RunSpec::paper(scenario, ActuatorMode::Lag, 1);
                spec.t_end = 60.0;
                let faults = Faults {
                    drop: p,
                    ..Faults::none()
                };
                let (r, plant, relay) = served(&law9, &spec, |addr| {
                    let relay = Relay::start(addr, faults, faults, 7, Duration::from_secs(300))
                        .expect("relay");
                    let cfg = PlantLinkConfig {
                        session: 1,
                        reply_timeout: Duration::from_millis(10),
                        hold_max,
                        clock: Clock::Virtual,
                    };
                    let remote =
                        RemoteController::<2>::connect(relay.plant_side, cfg).expect("connect");
                    let r = simulate_remote(&law9.label(), &spec, &remote).expect("run");
                    // The stop frame may be dropped: the controller then ends on idleness.
                    remote.stop().expect("stop");
                    std::thread::sleep(Duration::from_millis(10));
                    (r, remote.report(), relay.finish().expect("relay"))
                });
                let dropped = (relay.dropped[0] + relay.dropped[1]) as f64;
                // Frames/s while the link was in use: up to the safe stop, or the run's end.
                let end_t = match plant.safe_stop {
                    Some(SafeStop::NoCommand { seq } | SafeStop::PeerStopped { seq }) => {
                        seq as f64 / spec.fs
                    }
                    None => r.trace.last().map_or(spec.t_end, |row| row.t),
                };
                let span = end_t.max(1.0 / spec.fs);
                let outcome = match (plant.safe_stop, r.constraint_violated) {
                    (Some(s), v) => format!(
                        "safe stop {s:?}, then {}",
                        if v {
                            "constraint lost"
                        } else {
                            r.stop_reason.as_str()
                        }
                    ),
                    (None, true) => format!("constraint lost at {:?} s", r.feature_lost_at),
                    (None, false) => r.stop_reason.clone(),
                };
                println!(
                    "| {} | {hold_max} | {p} | {:.1} | {} | {outcome} | {} |",
                    scenario.name(),
                    dropped / span,
                    plant.held,
                    r.metrics
                        .map_or("-".into(), |m| format!("{:.2}", m.rmse_mm)),
                );
            }
        }
    }

    println!(
        "\n## Every design: constant scenario, 60 s at 30 Hz, hold at most 30, both directions\n"
    );
    println!("| design | drop rate (each way) | dropped frames/s | held | outcome |");
    println!("|---|---|---|---|---|");
    for design in Design::all() {
        for p in [0.0, 0.1, 0.3, 0.5] {
            let mut spec = RunSpec::paper(Scenario::Constant, ActuatorMode::Lag, 1);
            spec.t_end = 60.0;
            let faults = Faults {
                drop: p,
                ..Faults::none()
            };
            let (r, plant, relay) = served(&design, &spec, |addr| {
                let relay =
                    Relay::start(addr, faults, faults, 7, Duration::from_secs(300)).expect("relay");
                let cfg = PlantLinkConfig {
                    session: 1,
                    reply_timeout: Duration::from_millis(10),
                    hold_max: 30,
                    clock: Clock::Virtual,
                };
                let remote =
                    RemoteController::<2>::connect(relay.plant_side, cfg).expect("connect");
                let r = simulate_remote(&design.label(), &spec, &remote).expect("run");
                remote.stop().expect("stop");
                std::thread::sleep(Duration::from_millis(10));
                (r, remote.report(), relay.finish().expect("relay"))
            });
            let span = r
                .trace
                .last()
                .map_or(spec.t_end, |row| row.t)
                .max(1.0 / spec.fs);
            let dropped = (relay.dropped[0] + relay.dropped[1]) as f64;
            let outcome = match plant.safe_stop {
                Some(s) => format!("safe stop {s:?}"),
                None if r.constraint_violated => {
                    format!("constraint lost at {:?} s", r.feature_lost_at)
                }
                None => r.stop_reason.clone(),
            };
            println!(
                "| {} | {p} | {:.1} | {} | {outcome} |",
                design.label(),
                dropped / span,
                plant.held
            );
        }
    }
}
