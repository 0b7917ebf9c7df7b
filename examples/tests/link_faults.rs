//! Faults between the processes, one at a time and mixed at seeded random rates: each has its
//! typed outcome (the policies of `asmc_link`), no NaN command is ever applied, and every run
//! ends in bounded time.

mod link_common;

use asmc_examples::Design;
use asmc_link::relay::Faults;
use asmc_link::{DecodeError, SafeStop, SessionEnd};
use asmc_plants::formation::Scenario;
use link_common::*;

const LAW9: Design = Design::Law9 { mu: 1.0 };

fn short() -> asmc_examples::RunSpec {
    spec(Scenario::Constant, 20.0)
}

#[test]
fn duplicates_are_discarded_and_change_nothing() {
    let dup = Faults {
        duplicate: 0.3,
        ..Faults::none()
    };
    let spec = short();
    let r = run_through_relay(&LAW9, &spec, dup, dup, 1, plant_cfg(1, 5000, 3));
    assert!(
        r.relay.duplicated[0] > 50 && r.relay.duplicated[1] > 50,
        "{:?}",
        r.relay
    );
    // Every duplicated measurement is discarded (a duplicated stop frame is not read: the
    // controller has ended).
    let d = r.controller.discards.duplicate;
    assert!(
        d == r.relay.duplicated[0] || d + 1 == r.relay.duplicated[0],
        "{d}"
    );
    assert!(r.plant.stale > 0);
    assert_eq!(r.plant.held, 0);
    assert_same_run(&r.result, &in_process(&LAW9, &spec));
}

#[test]
fn corrupt_frames_are_discarded_and_held_over() {
    let bad = Faults {
        corrupt: 0.1,
        ..Faults::none()
    };
    // Hold up to 10 samples: at 10% each way, 4 bad samples in a row happen in 20 s.
    let r = run_through_relay(&LAW9, &short(), bad, bad, 2, plant_cfg(1, 20, 10));
    assert!(
        r.relay.corrupted[0] > 20 && r.relay.corrupted[1] > 20,
        "{:?}",
        r.relay
    );
    // Every corrupted frame is discarded as corrupt (or non-finite, if the flipped bit made a
    // value NaN before a checksum check... it cannot: the checksum is checked first).
    assert_eq!(r.controller.discards.corrupt, r.relay.corrupted[0]);
    assert_eq!(r.plant.corrupt, r.relay.corrupted[1]);
    assert!(matches!(
        r.controller.last_decode_error,
        Some(
            DecodeError::Checksum { .. }
                | DecodeError::BadMagic { .. }
                | DecodeError::BadVersion { .. }
                | DecodeError::BadLength { .. }
        )
    ));
    assert!(r.plant.held > 0);
    assert_finite_commands(&r.result);
    assert_eq!(r.result.stop_reason, "completed");
}

#[test]
fn dropped_measurements_are_bridged_and_dropped_commands_held() {
    let drop = Faults {
        drop: 0.1,
        ..Faults::none()
    };
    let r = run_through_relay(&LAW9, &short(), drop, drop, 3, plant_cfg(1, 20, 10));
    assert!(
        r.relay.dropped[0] > 20 && r.relay.dropped[1] > 20,
        "{:?}",
        r.relay
    );
    let session = &r.controller.sessions[0];
    assert!(session.held_steps > 0, "{session:?}");
    // One held sample per dropped frame (the stop frame may be the one more dropped); a
    // command later than the timeout on a loaded machine holds too, and arrives stale.
    let dropped = r.relay.dropped[0] + r.relay.dropped[1];
    assert!(r.plant.held + 1 >= dropped, "{:?}", r.plant);
    assert!(r.plant.held <= dropped + r.plant.stale, "{:?}", r.plant);
    assert_eq!(r.plant.safe_stop, None);
    assert_eq!(r.result.stop_reason, "completed");
    assert!(!r.result.constraint_violated);
}

#[test]
fn reordered_and_delayed_frames_are_stale() {
    let late = Faults {
        reorder: 0.05,
        delay_rate: 0.05,
        delay: std::time::Duration::from_millis(40),
        ..Faults::none()
    };
    let r = run_through_relay(&LAW9, &short(), late, late, 4, plant_cfg(1, 20, 3));
    assert!(
        r.relay.reordered[0] > 0 && r.relay.delayed[1] > 0,
        "{:?}",
        r.relay
    );
    assert!(
        r.controller.discards.stale > 0,
        "{:?}",
        r.controller.discards
    );
    assert!(r.plant.stale > 0 && r.plant.held > 0, "{:?}", r.plant);
    assert_finite_commands(&r.result);
}

#[test]
fn nan_measurements_are_never_stepped_on() {
    let nan = Faults {
        nan: 0.1,
        ..Faults::none()
    };
    let r = run_through_relay(
        &LAW9,
        &short(),
        nan,
        Faults::none(),
        5,
        plant_cfg(1, 20, 10),
    );
    assert!(r.relay.nan[0] > 20, "{:?}", r.relay);
    assert_eq!(r.controller.discards.non_finite, r.relay.nan[0]);
    assert!(r.plant.held >= r.relay.nan[0], "{:?}", r.plant);
    assert!(
        r.plant.held <= r.relay.nan[0] + r.plant.stale,
        "{:?}",
        r.plant
    );
    assert_finite_commands(&r.result);
    assert_eq!(r.result.stop_reason, "completed");
}

#[test]
fn a_silent_sensor_ends_in_a_safe_stop_on_both_sides() {
    let silent = Faults {
        silent_after: Some(100),
        ..Faults::none()
    };
    let r = run_through_relay(
        &LAW9,
        &short(),
        silent,
        Faults::none(),
        6,
        plant_cfg(1, 20, 3),
    );
    assert_eq!(
        r.controller.sessions[0].end,
        SessionEnd::SafeStopSilence { last_seq: 99 }
    );
    // Samples 100, 101, 102 hold the last command; 103 commands zero.
    assert_eq!(r.plant.safe_stop, Some(SafeStop::NoCommand { seq: 103 }));
    assert_eq!(r.plant.held, 3);
    let zero_from = r
        .result
        .trace
        .iter()
        .position(|row| row.u == [0.0, 0.0])
        .unwrap();
    assert_eq!(zero_from, 103);
    assert!(r.result.trace[zero_from..]
        .iter()
        .all(|row| row.u == [0.0, 0.0]));
}

#[test]
fn mixed_faults_at_random_rates_end_typed_and_bounded() {
    for seed in 0..4u64 {
        let f = Faults {
            drop: 0.02 + 0.01 * seed as f64,
            duplicate: 0.03,
            reorder: 0.02,
            delay_rate: 0.02,
            delay: std::time::Duration::from_millis(30),
            corrupt: 0.03,
            nan: 0.02,
            silent_after: None,
        };
        let start = std::time::Instant::now();
        let r = run_through_relay(&LAW9, &short(), f, f, 100 + seed, plant_cfg(1, 20, 3));
        assert!(start.elapsed() < std::time::Duration::from_secs(30));
        assert_finite_commands(&r.result);
        let rel = &r.relay;
        // Each corrupted frame is discarded as corrupt, twice if it was also duplicated.
        let corrupt = r.controller.discards.corrupt;
        assert!(corrupt >= rel.corrupted[0].saturating_sub(1), "seed {seed}");
        assert!(
            corrupt <= rel.corrupted[0] + rel.duplicated[0],
            "seed {seed}"
        );
        assert!(r.controller.discards.duplicate + r.controller.discards.stale > 0);
        // A held sample per sample without a valid command, up to the safe stop.
        assert!(r.plant.held > 0);
        match r.plant.safe_stop {
            None => assert!(matches!(
                r.result.stop_reason.as_str(),
                "completed" | "constraint_violated"
            )),
            Some(SafeStop::NoCommand { .. }) => {}
            Some(other) => panic!("seed {seed}: {other:?}"),
        }
    }
}
